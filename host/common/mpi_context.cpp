// The MPI context (mpi_context.h).
#include "host/common/mpi_context.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace odem {

MpiContext& mpi() {
  static MpiContext context;
  return context;
}

bool MpiContext::launched_by_mpi() {
  const char* forced = std::getenv("ODEM_MPI_INIT");
  if (forced && std::string(forced) == "always") return true;
  if (forced && std::string(forced) == "never") return false;
  // Open MPI's mpirun, PMIx (Open MPI 4 and 5, srun --mpi=pmix), PMI and PMI-2 (MPICH's and Intel
  // MPI's Hydra, srun --mpi=pmi2).
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

#if ODEM_HAVE_MPI

void MpiContext::init(int* argc, char*** argv) {
  if (initialized_ || !launched_by_mpi()) return;
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  initialized_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node_);
  MPI_Comm_rank(node_, &node_rank_);
  MPI_Comm_size(node_, &node_size_);
  if (provided < MPI_THREAD_FUNNELED && is_root())
    std::fprintf(stderr, "odem: warning: the MPI library gives thread level %d, not "
                 "MPI_THREAD_FUNNELED: a rank's OpenMP threads beside MPI are not supported by it\n",
                 provided);
}

void MpiContext::finalize() {
  if (!running()) return;
  if (node_ != MPI_COMM_NULL) MPI_Comm_free(&node_);
  MPI_Finalize();
  finalized_ = true;
}

void MpiContext::abort_all(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (running()) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

std::string MpiContext::library_version() {
  char text[MPI_MAX_LIBRARY_VERSION_STRING] = "";
  int length = 0;
  MPI_Get_library_version(text, &length);  // one of the calls allowed before MPI_Init
  std::string s(text, length > 0 ? static_cast<std::size_t>(length) : 0);
  s = s.substr(0, s.find_first_of("\r\n"));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\0')) s.pop_back();
  return s;
}

#else  // the OFF build: one rank

void MpiContext::init(int*, char***) { initialized_ = true; }

void MpiContext::finalize() {
  if (running()) finalized_ = true;
}

void MpiContext::abort_all(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::exit(code);
}

std::string MpiContext::library_version() { return "none (built with ODEM_MPI=OFF)"; }

#endif

}  // namespace odem
