// A particle's cell on the lattice of the whole domain, on the host (rank_exchange.h): cell_along
// (kernels/neighbor/cell_sort.h) on the whole lattice, the arithmetic of the device's sort, so
// that the host's choice of a particle's rank and the device's order agree.
#pragma once
#include "kernels/neighbor/cell_sort.h"
#include "host/engine/host_particles.h"

namespace odem {

inline void lattice_cell(const CellGrid& lattice, double x, double y, double z, int* cell) {
  cell[0] = cell_along(x, lattice.lo_x, lattice.inv_cell, lattice.lattice_nx, 0, lattice.lattice_nx);
  cell[1] = cell_along(y, lattice.lo_y, lattice.inv_cell, lattice.lattice_ny, 0, lattice.lattice_ny);
  cell[2] = cell_along(z, lattice.lo_z, lattice.inv_cell, lattice.lattice_nz, 0, lattice.lattice_nz);
}

inline void lattice_cell(const CellGrid& lattice, const HostParticles& h, int i, int* cell) {
  lattice_cell(lattice, h.field[kPosX][i], h.field[kPosY][i], h.field[kPosZ][i], cell);
}

}  // namespace odem
