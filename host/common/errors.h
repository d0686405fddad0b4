// Error kinds that reach the command line, each with its exit code (cases/README.md lists them).
#pragma once
#include <stdexcept>
#include <string>

namespace odem {

// Bad input: case file syntax, unknown key, value out of range, missing file. Exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Bad input that every MPI rank finds alike (the command line, a rank count odem cannot run on):
// exit code 2 on every rank, the message printed by rank 0 only (host/cli/main.cpp,
// host/common/mpi_context.h). Without MPI, or on one rank, the same as InputError.
struct CollectiveInputError : InputError {
  using InputError::InputError;
};

// A guard stopped the run (NaN, particle left the domain, unstable time step). Exit code 3.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Output could not be written (disk full, permissions, HDF5 failure). Exit code 4.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An offload build found no device to run its kernels on (and was not told to use the host:
// --device host, ODEM_DEVICE=host). The message says which plugin the runtime looked for, where,
// and the fix. Exit code 5.
struct DeviceUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace odem
