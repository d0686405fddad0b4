// The MPI context (mpi_context.h).
#include "host/common/mpi_context.h"

#include <cstdio>
#include <cstdlib>
#include <initializer_list>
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

namespace {
// The first of the variables that is set, as a number; -1 if none is.
int first_number(std::initializer_list<const char*> names) {
  for (const char* name : names)
    if (const char* v = std::getenv(name)) return std::atoi(v);
  return -1;
}
}  // namespace

int MpiContext::launcher_rank() { return first_number({"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}); }
int MpiContext::launcher_size() { return first_number({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}); }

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

void MpiContext::barrier() const {
  if (running()) MPI_Barrier(MPI_COMM_WORLD);
}

void MpiContext::max(long* values, int n) const {
  if (running() && size_ > 1) MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
}

std::vector<std::string> MpiContext::gather(const std::string& text) const {
  if (!running() || size_ == 1) return {text};
  int length = static_cast<int>(text.size());
  std::vector<int> lengths(is_root() ? size_ : 0), offsets(is_root() ? size_ : 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (is_root()) {
    for (int r = 1; r < size_; ++r) offsets[r] = offsets[r - 1] + lengths[r - 1];
    all.resize(static_cast<std::size_t>(offsets.back() + lengths.back()));
  }
  MPI_Gatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
              0, MPI_COMM_WORLD);
  std::vector<std::string> texts;
  for (int r = 0; is_root() && r < size_; ++r) texts.push_back(all.substr(offsets[r], lengths[r]));
  return texts;
}

void MpiContext::broadcast(std::string& text) const {
  if (!running() || size_ == 1) return;
  long size = static_cast<long>(text.size());
  MPI_Bcast(&size, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(size));
  MPI_Bcast(text.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD);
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
void MpiContext::barrier() const {}
void MpiContext::max(long*, int) const {}
std::vector<std::string> MpiContext::gather(const std::string& text) const { return {text}; }
void MpiContext::broadcast(std::string&) const {}

#endif

}  // namespace odem
