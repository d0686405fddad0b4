// A particle's cell on the lattice of the whole domain, on the host (rank_exchange.h): the
// arithmetic of cell_along's first step (kernels/neighbor/cell_sort.h), so that the host's
// choice of a particle's rank and the device's sort agree.
#pragma once
#include "kernels/neighbor/cell_sort.h"
#include "host/engine/host_particles.h"

namespace odem {

inline void lattice_cell(const CellGrid& lattice, double x, double y, double z, int* cell) {
  cell[0] = clamp_cell((x - lattice.lo_x) * lattice.inv_cell, lattice.lattice_nx);
  cell[1] = clamp_cell((y - lattice.lo_y) * lattice.inv_cell, lattice.lattice_ny);
  cell[2] = clamp_cell((z - lattice.lo_z) * lattice.inv_cell, lattice.lattice_nz);
}

inline void lattice_cell(const CellGrid& lattice, const HostParticles& h, int i, int* cell) {
  lattice_cell(lattice, h.field[kPosX][i], h.field[kPosY][i], h.field[kPosZ][i], cell);
}

}  // namespace odem
