// The flags of a particle (ParticleView::flags, ParticleSpec::flags, snapshots' /particles/flags).
#pragma once
#include <cstdint>

namespace odem {

// Flags per particle.
enum ParticleFlag : int32_t {
  kFlagNone = 0,
  kFlagProjectile = 1,  // grain came from a bonded projectile (kept through output)
  kFlagFixed = 2,       // never moves: infinite mass and inertia (clamps, fixed obstacles)
  // A copy of another MPI rank's particle (a ghost, host/engine/rank_exchange.h): its state
  // comes from its owner every step; it is never output, counted, or watched by the guards.
  kFlagGhost = 4,
};

}  // namespace odem
