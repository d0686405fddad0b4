// This process's place among the MPI ranks of a run (issue 24), the same interface whether MPI is
// built in (ODEM_MPI=ON, ODEM_HAVE_MPI=1) or not: the OFF build, and an ON build whose main has
// not called init (the tests, the tools), are one rank (rank 0 of 1). A thin wrapper, not a
// communication layer: the engine communicates through MPI itself on world() (or node()), under
// `#if ODEM_HAVE_MPI`; the few collective calls of the run driver (host/run: agree on a
// decision, wait for rank 0's files, gather a report) are here, so that it needs no `#if`.
//
// When MPI starts: only in a process an MPI launcher started (mpirun, mpiexec, srun), which it
// tells by the variables a launcher sets (launched_by_mpi); a plain `odem run` stays one rank
// without MPI_Init (a singleton MPI_Init forks Open MPI's orted: +0.5 s for every command).
// ODEM_MPI_INIT=always starts MPI in any process, ODEM_MPI_INIT=never in none.
//
// Lifetime: main runs odem::MpiSession (below) right after choose_passive_waiting (which may run
// odem again, host/common/wait_policy.h: before MPI_Init, so the re-executed process is the one
// that joins MPI; the PID and environment stay), and the session finalizes MPI on every way out
// of main on one rank: a normal end, and every error that main turns into an exit code (bad input
// 2, a guard 3, output 4, no device 5, interrupted 130, internal 1).
//
// Errors on several ranks. An error that every rank meets alike (the command line, the rank
// count: CollectiveInputError, host/common/errors.h) ends through main on every rank, which
// finalizes; only rank 0 prints it. Any other error that reaches main on several ranks is taken
// for one that this rank meets alone: the rank prints it, naming itself, and abort_all(code) ends
// every rank with that exit code (host/cli/main.cpp), since MPI_Finalize on this rank would wait
// for ever for ranks that wait for it in a collective call. Code that knows an error is local to
// its rank may call abort_all itself. A rank that crashes, or exits without finalizing, leaves no
// rank waiting either: mpirun then ends the whole job.
#pragma once
#include <string>
#include <vector>

#if ODEM_HAVE_MPI
#include <mpi.h>
#endif

namespace odem {

class MpiContext {
 public:
  // MPI_Init_thread with MPI_THREAD_FUNNELED (OpenMP threads never call MPI; only the thread
  // that called init does), then the node-local communicator (MPI_Comm_split_type,
  // MPI_COMM_TYPE_SHARED), in a process an MPI launcher started (above). Once per process; a
  // second call does nothing. Nothing in the OFF build.
  void init(int* argc, char*** argv);
  // Whether this process was started by an MPI launcher, or ODEM_MPI_INIT says to start MPI.
  static bool launched_by_mpi();
  // This process's rank and the job's size as the launcher's variables say (OMPI_COMM_WORLD_*,
  // PMIX_RANK, PMI_RANK / PMI_SIZE), -1 where none says: what an odem built without MPI knows
  // of a job it was started in.
  static int launcher_rank();
  static int launcher_size();
  // Frees the node communicator and calls MPI_Finalize; does nothing if init was not called or
  // finalize was (safe to call twice).
  void finalize();
  // Ends every rank of the job at once with `code` (MPI_Abort on MPI_COMM_WORLD) after flushing
  // stdout and stderr: for an error that this rank meets alone (see above). Without MPI running
  // (the OFF build, before init, after finalize) it is std::exit(code).
  [[noreturn]] void abort_all(int code);

  int rank() const { return rank_; }            // in world(); 0 without MPI
  int size() const { return size_; }            // ranks in world(); 1 without MPI
  int node_rank() const { return node_rank_; }  // rank among the ranks on this node
  int node_size() const { return node_size_; }  // ranks on this node
  bool is_root() const { return rank_ == 0; }   // rank 0: prints, writes the shared files
  bool running() const { return initialized_ && !finalized_; }  // between init and finalize

  // The MPI library, first line of MPI_Get_library_version ("Open MPI v4.1.4, package: Debian
  // OpenMPI, ident: 4.1.4, repo rev: v4.1.4, May 26, 2022"); callable before init.
  // "none (built with ODEM_MPI=OFF)" in the OFF build.
  static std::string library_version();

  // Collective calls over world(), each a no-op on one rank (every rank must call them, in the
  // same order). barrier: waits for every rank (e.g. for rank 0's files). max: element by element,
  // in place (a decision any rank may take: a signal caught; or rank 0's alone, the others
  // passing 0). gather: each rank's text, on rank 0 in rank order (empty elsewhere).
// broadcast: rank 0's text, in place on every rank.
  void barrier() const;
  void max(long* values, int n) const;
  std::vector<std::string> gather(const std::string& text) const;
  void broadcast(std::string& text) const;  // rank 0's text on every rank

#if ODEM_HAVE_MPI
  MPI_Comm world() const { return MPI_COMM_WORLD; }
  MPI_Comm node() const { return node_; }  // MPI_COMM_NULL unless running()
#endif

 private:
  bool initialized_ = false, finalized_ = false;
  int rank_ = 0, size_ = 1, node_rank_ = 0, node_size_ = 1;
#if ODEM_HAVE_MPI
  MPI_Comm node_ = MPI_COMM_NULL;
#endif
};

// This process's context.
MpiContext& mpi();

// MPI from main's start to its end: init in the constructor, finalize in the destructor.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) { mpi().init(&argc, &argv); }
  ~MpiSession() { mpi().finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

}  // namespace odem
