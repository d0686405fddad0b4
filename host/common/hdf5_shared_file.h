// One HDF5 file written by every MPI rank together (parallel HDF5 over MPI-IO, issue 24): the
// snapshots of a run shared by several ranks (host/io/snapshot.h), never gathered into one
// rank's memory. Only in builds with ODEM_HAVE_PARALLEL_HDF5 (ODEM_MPI and an HDF5 built for
// MPI: Debian's libhdf5-openmpi-dev).
//
// Every rank makes every call, in the same order and with the same arguments but its rows and
// values (HDF5 creates files, attributes, groups and datasets collectively); each dataset is
// written with one collective H5Dwrite, each rank its own rows (a rank without rows selects
// none). An HDF5 failure on one rank throws OutputError there, which ends the job
// (host/common/mpi_context.h).
#pragma once
#if ODEM_HAVE_PARALLEL_HDF5
#include <mpi.h>

#include <vector>

#include "host/common/hdf5_file.h"

namespace odem::hdf5 {

class SharedFileWriter : public FileWriter {
 public:
  // Creates (truncates) `path` on every rank of `comm`.
  SharedFileWriter(const std::string& path, const char* kind, MPI_Comm comm) : FileWriter(path, kind) {
    Handle access(check(H5Pcreate(H5P_FILE_ACCESS), "create file access list"), H5Pclose);
    check(H5Pset_fapl_mpio(access.get(), comm, MPI_INFO_NULL), "select the MPI-IO driver");
    file_ = Handle(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()),
                         "create file"),
                   H5Fclose);
    check(H5Pset_dxpl_mpio(transfer_.get(), H5FD_MPIO_COLLECTIVE), "select collective writes");
  }

  // A dataset of `total` rows of `width` values of T (width 1: a column, 3: an N x 3 array, as
  // FileImageWriter writes them); this rank writes `values` (width per row) into `rows`.
  template <class T>
  void rows(const char* name, hsize_t total, hsize_t width, const std::vector<hsize_t>& rows,
            const T* values) {
    const std::string what = std::string("dataset ") + name;
    const int rank = width == 1 ? 1 : 2;
    const hsize_t dims[2] = {total, width};
    Handle dataset = create_dataset(name, Type<T>::file(), rank, dims);
    Handle file_space(check(H5Dget_space(dataset.get()), "get the dataspace of " + what), H5Sclose);
    std::vector<hsize_t> at;  // (row, column) of each value, row by row
    at.reserve(rows.size() * width * rank);
    for (const hsize_t row : rows)
      for (hsize_t c = 0; c < width; ++c) {
        at.push_back(row);
        if (rank == 2) at.push_back(c);
      }
    const hsize_t count = rows.size() * width;
    if (count > 0)
      check(H5Sselect_elements(file_space.get(), H5S_SELECT_SET, count, at.data()),
            "select the rows of " + what);
    else
      check(H5Sselect_none(file_space.get()), "select no rows of " + what);
    const hsize_t memory_dims[1] = {count > 0 ? count : 1};
    Handle memory_space(check(H5Screate_simple(1, memory_dims, nullptr), "create memory space"),
                        H5Sclose);
    if (count == 0) check(H5Sselect_none(memory_space.get()), "select no values of " + what);
    static const T none{};  // HDF5 wants a buffer even for no values
    check(H5Dwrite(dataset.get(), Type<T>::memory(), memory_space.get(), file_space.get(),
                   transfer_.get(), count > 0 ? values : &none),
          "write " + what);
    check(dataset.close(), "close " + what);
  }

  // Closes the file (collectively): it is complete on disk.
  void close() { check(file_.close(), "close file"); }

 private:
  Handle transfer_{H5Pcreate(H5P_DATASET_XFER), H5Pclose};
};

}  // namespace odem::hdf5
#endif
