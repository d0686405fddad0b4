// The bonded granular projectile ([[agglomerate]] in a case file): N equal spheres packed at
// random inside a sphere of diameter D, bonded on all (near-)contacts, moving and spinning as a
// rigid body.
//
// Packing: N centres uniform in the ball of radius D/2 - r (overlaps allowed), then iterative
// overlap removal: every sweep finds all overlapping pairs (Verlet list from a cell grid) and
// pushes each pair apart along its line of centres to 2 r (1 + 1e-6) (Gauss–Seidel, pairs in
// order of the lower index), putting a grain that left the ball back on its surface, until the
// largest overlap is below 0.5e-6 r. The packing fraction is phi = N r^3 / (D/2)^3 (1710 grains
// of 0.5 mm in 15 mm: 0.5067).
// Rattlers: a random packing below jamming leaves a few grains caged without touching anyone;
// each group of grains not bonded to the largest component is translated towards its nearest
// outside grain until it touches (centre distance 2 r (1 + 1e-6)), so the body is one piece
// (report.settled_grains counts them; 0-4 of 1710). Bonds then join every pair with centre
// distance < (r_i + r_j)(1 + bond_gap); report.components says whether the body is connected.
//
// Motion: every grain gets v_i = v + w x (x_i - x_com) and angular velocity w = w_a a (the
// rotation of a rigid body about its centre of mass), a the unit spin axis and w_a chosen so
// that K_w = 1/2 a^T I a w_a^2 = ratio K_v, K_v = 1/2 M |v|^2. I is the inertia tensor about the
// COM including the grains' own 2/5 m r^2, so K_w is exactly the kinetic energy of the grains'
// motion relative to the COM plus their spin.
//
// Deterministic for a seed (std::mt19937_64 with our own transforms: host/scene/grain_generator.h).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kernels/core/vec3.h"
#include "host/engine/config.h"

namespace odem {

struct AgglomerateSpec {
  int64_t grains = 0;
  double grain_radius = 0.0;      // r (m)
  double diameter = 0.0;          // D (m), > 2 r
  double density = 0.0;           // of the grains (kg/m^3)
  Vec3 center{0, 0, 0};           // centre of the enclosing sphere (m)
  Vec3 velocity{0, 0, 0};         // of the centre of mass (m/s)
  Vec3 spin_axis{0, 0, 1};        // normalised here; must not be zero
  double spin_energy_ratio = 0.0; // K_w / K_v, >= 0
  double bond_gap = 0.02;         // bond when distance < (r_i + r_j)(1 + bond_gap)
  uint64_t seed = 1;
};

struct Agglomerate {
  double grain_radius = 0.0;
  std::vector<Vec3> position, velocity;  // per grain (m, m/s)
  Vec3 angular_velocity{0, 0, 0};        // of every grain (rad/s)
  std::vector<std::pair<int32_t, int32_t>> bonds;  // local grain indices, i < j, sorted
  AgglomerateReport report;              // first_id = 0; the caller sets it
  std::size_t size() const { return position.size(); }
};

// Overlap tolerance of the packing, and the separation pairs are pushed to, over r.
constexpr double kAgglomerateOverlapTolerance = 1e-6;
// The densest packing fraction N r^3 / (D/2)^3 accepted: 1710 grains in D / d = 14.3 still pack
// at 0.58 (6000-12000 sweeps), at 0.59 they jam; smaller D / d jam lower (kAgglomerateMaxSweeps).
constexpr double kAgglomerateMaxPackingFraction = 0.58;
// The most overlap-removal sweeps before giving up.
constexpr int kAgglomerateMaxSweeps = 20000;

// Packs, bonds and sets the motion. Throws InputError for an inconsistent spec (zero axis,
// D <= 2 r, packing fraction above kAgglomerateMaxPackingFraction, spin without velocity) and
// when the overlaps cannot be removed within kAgglomerateMaxSweeps.
Agglomerate generate_agglomerate(const AgglomerateSpec& spec);

// Several lines for the run's log: grains, bonds, coordination number, components, packing
// fraction, mass, COM, principal moments, angular velocity and energies.
std::string describe_agglomerate(const AgglomerateReport& report);

// A grain of the agglomerate overlapping an earlier particle.
struct AgglomerateOverlap {
  int64_t particle = 0;   // global id of the earlier particle
  int64_t grain = 0;      // local index of the grain
  double distance = 0.0;  // centre distance (m)
  double contact = 0.0;   // r_particle + r_grain (m)
};

// The first overlap (lowest particle id, then lowest grain) of the agglomerate with the first
// `count` particles of `particles`; only particles near its bounding sphere are checked.
std::optional<AgglomerateOverlap> find_agglomerate_overlap(const ParticleSpec& particles,
                                                           std::size_t count,
                                                           const Agglomerate& agglomerate,
                                                           Vec3 center, double diameter);

}  // namespace odem
