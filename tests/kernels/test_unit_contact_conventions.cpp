// The contact conventions odem shares with LIGGGHTS 3.8 (issue 29), each pinned against the
// LIGGGHTS update written out by hand from its source (LIGGGHTS-PUBLIC 3.8.0, src/):
//   tangential_model_history.h  TangentialModel<TANGENTIAL_HISTORY>::surfacesIntersect
//   rolling_model_epsd2.h       RollingModel<ROLLING_EPSD2>::calcRollTorque
//   rolling_model_cdt.h         RollingModel<ROLLING_CDT>::surfacesIntersect
//   pair_gran_base.h, neigh_gran.cpp  when an ended contact's history is cleared
// and against the objective variant (contact.history_update = "objective"), so that a test fails
// if the default drifts from LIGGGHTS' operations or the two variants stop differing.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "host/engine/simulation.h"
#include "kernels/contact/contact_models.h"
#include "kernels/core/particle_flags.h"
#include "tests/physics_helpers.h"

namespace odem {
namespace {

// LIGGGHTS' tangential history step, as its source writes it (double shear[3], en, vtr).
struct LiggghtsShear {
  double shear[3] = {0, 0, 0};
  // Returns Ft on particle i.
  Vec3 step(Vec3 en, Vec3 vtr, double fn, double kt, double gammat, double xmu, double dt) {
    shear[0] += vtr.x * dt;
    shear[1] += vtr.y * dt;
    shear[2] += vtr.z * dt;
    const double rsht = shear[0] * en.x + shear[1] * en.y + shear[2] * en.z;
    shear[0] -= rsht * en.x;
    shear[1] -= rsht * en.y;
    shear[2] -= rsht * en.z;
    const double shrmag = std::sqrt(shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);
    double ft[3] = {-(kt * shear[0]), -(kt * shear[1]), -(kt * shear[2])};
    const double ft_shear = kt * shrmag, ft_friction = xmu * std::fabs(fn);
    if (ft_shear > ft_friction) {
      const double ratio = ft_friction / ft_shear;
      for (int k = 0; k < 3; ++k) {
        ft[k] *= ratio;
        shear[k] = -ft[k] / kt;
      }
    } else {
      ft[0] -= gammat * vtr.x;
      ft[1] -= gammat * vtr.y;
      ft[2] -= gammat * vtr.z;
    }
    return {ft[0], ft[1], ft[2]};
  }
};

Vec3 unit(Vec3 v) { return (1.0 / norm(v)) * v; }

double relative(Vec3 a, Vec3 b) { return norm(a - b) / norm(b); }

// A contact whose normal turns by ~6 degrees a step (a pair rolling over each other) with a
// tangential velocity that changes direction: 8 steps of (n_k, v_t,k).
struct TurningContact {
  std::vector<Vec3> normals, velocities;
  TurningContact() {
    for (int k = 0; k < 8; ++k) {
      const double a = 0.1 * k;
      const Vec3 n = unit({std::sin(a), 0.2 * std::sin(0.5 * a), std::cos(a)});
      const Vec3 v{0.03 + 0.01 * k, -0.02 * std::cos(a), 0.01};
      velocities.push_back(v - dot(v, n) * n);  // tangential, as the kernels pass it
      normals.push_back(n);
    }
  }
};

// The spring follows LIGGGHTS 3.8 operation by operation while it sticks: xi += v_t dt, then
// projected (not turned) into the plane; F_t = -k_t xi - gamma_t v_t.
TEST(ContactConventions, TangentialSpringIsLiggghtsAddThenProject) {
  const TurningContact tc;
  const double kt = 2.0e4, gammat = 0.05, fn = 10.0, mu = 0.5, dt = 1e-4;
  LiggghtsShear ref;
  Vec3 shear{0, 0, 0}, objective{0, 0, 0};
  for (std::size_t k = 0; k < tc.normals.size(); ++k) {
    const Vec3 ft = tangential_history_force<LiggghtsHistory>(tc.normals[k], tc.velocities[k], fn,
                                                              kt, gammat, mu, dt, shear);
    const Vec3 ft_ref = ref.step(tc.normals[k], tc.velocities[k], fn, kt, gammat, mu, dt);
    tangential_history_force<ObjectiveHistory>(tc.normals[k], tc.velocities[k], fn, kt, gammat,
                                               mu, dt, objective);
    ASSERT_LT(kt * norm(shear), mu * fn) << "the scene must stick";
    EXPECT_LT(relative(ft, ft_ref), 1e-14) << "step " << k;
    EXPECT_LT(relative(shear, {ref.shear[0], ref.shear[1], ref.shear[2]}), 1e-14) << "step " << k;
  }
  // The objective update keeps the turned spring's length: it ends longer, by far more than
  // round-off (so the default cannot silently be the objective one).
  EXPECT_GT(norm(objective) - norm(shear), 1e-3 * norm(shear));
}

// Sliding: the limit compares the spring alone with mu |F_n| (LIGGGHTS: Ft_shear = k_t |xi|), the
// spring is cut back to mu |F_n| / k_t and no dashpot acts; a spring just under the limit whose
// dashpot would push |F_t| over it still sticks, with the dashpot.
TEST(ContactConventions, CoulombLimitComparesTheSpringAlone) {
  const Vec3 n{0, 0, 1}, v{0.2, 0.1, 0.0};
  const double kt = 1.0e4, gammat = 0.5, mu = 0.4, dt = 1e-5;
  Vec3 shear{2.0e-4, 0.0, 0.0};
  LiggghtsShear ref;
  ref.shear[0] = shear.x;
  const double fn = 1.0;  // k_t |xi + v dt| ~ 2.0 > mu fn = 0.4: slides
  Vec3 ft = tangential_history_force<LiggghtsHistory>(n, v, fn, kt, gammat, mu, dt, shear);
  const Vec3 ft_ref = ref.step(n, v, fn, kt, gammat, mu, dt);
  EXPECT_LT(relative(ft, ft_ref), 1e-14);
  EXPECT_NEAR(norm(ft), mu * fn, 1e-14);
  EXPECT_NEAR(kt * norm(shear), mu * fn, 1e-14);

  Vec3 stick{0.9 * mu * 5.0 / kt, 0.0, 0.0};  // k_t |xi| = 0.9 mu F_n
  const Vec3 slow{1e-3, 0.0, 0.0};            // gamma_t |v| = 5e-4: |F_t| stays under the limit
  const Vec3 fast{10.0, 0.0, 0.0};            // gamma_t |v| = 5: |F_t| would be 2.4x the limit
  Vec3 stick_fast = stick;
  ft = tangential_history_force<LiggghtsHistory>(n, fast, 5.0, kt, gammat, mu, 0.0, stick_fast);
  EXPECT_DOUBLE_EQ(ft.x, -kt * stick.x - gammat * fast.x) << "the dashpot is not limited";
  EXPECT_EQ(stick_fast.x, stick.x);
  ft = tangential_history_force<LiggghtsHistory>(n, slow, 5.0, kt, gammat, mu, 0.0, stick);
  EXPECT_DOUBLE_EQ(ft.x, -kt * 0.9 * mu * 5.0 / kt - gammat * slow.x);
}

// The EPSD2 spring is accumulated as it is, with no projection or rotation (LIGGGHTS:
// r_torque = c_history + k_r dt w_t; torque on i = -r_torque), k_r = k_t R*^2, cut at
// mu_r R* |F_n|; the objective variant turns it into the plane first.
TEST(ContactConventions, Epsd2SpringIsAccumulatedWithoutRotation) {
  const TurningContact tc;
  PairInputs in{};
  in.rolling_friction = 0.3;
  const PairParams pp = PairParams::make(in);
  const double r_eff = 2.5e-4, dt = 1e-4;
  const NormalForce f{10.0, 1.0e4, 2.0e4, 0.0};
  const double kr = f.k_t * r_eff * r_eff;
  double ref[3] = {0, 0, 0};  // LIGGGHTS' c_history (the spring torque on j)
  Vec3 spring{0, 0, 0}, objective{0, 0, 0};
  for (std::size_t k = 0; k < tc.normals.size(); ++k) {
    const Vec3 n = tc.normals[k];
    const Vec3 w = 50.0 * tc.velocities[k] + Vec3{0, 0, 3.0};  // a spin with a twisting part
    const RollingContact c{n, w, f.fn / f.k_n, r_eff, 1e-9, f, in.rolling_friction};
    const Vec3 m = Epsd2Rolling::torque(pp, c, dt, spring);
    Vec3 turned = ObjectiveHistory::carry_rolling(objective, n);
    Epsd2Rolling::torque(pp, c, dt, turned);
    objective = turned;
    const double wn = w.x * n.x + w.y * n.y + w.z * n.z;
    const double wt[3] = {w.x - n.x * wn, w.y - n.y * wn, w.z - n.z * wn};
    for (int a = 0; a < 3; ++a) ref[a] = ref[a] + dt * kr * wt[a];
    ASSERT_LT(std::sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]),
              std::fabs(f.fn) * r_eff * in.rolling_friction) << "the scene must not saturate";
    EXPECT_LT(relative(m, {-ref[0], -ref[1], -ref[2]}), 1e-14) << "step " << k;
  }
  EXPECT_GT(relative(objective, spring), 1e-3);
}

// CDT: direction of the full relative spin (twist included), size mu_r R* k_n d (the elastic
// normal force, not |F_n|), then the twisting part removed: a twisting roll gets less than
// mu_r R* k_n d, and a normal dashpot changes nothing.
TEST(ContactConventions, CdtTorqueFollowsTheFullSpinAndTheElasticNormalForce) {
  PairInputs in{};
  in.rolling_friction = 0.2;
  const PairParams pp = PairParams::make(in);
  const double r_eff = 3e-4, overlap = 2e-6;
  const NormalForce f{0.05, 1.0e4, 2.0e4, 0.0};  // F_n = 0.05 N, k_n d = 0.02 N: damped
  const Vec3 n = unit({0.3, -0.2, 1.0});
  const Vec3 w{4.0, -1.0, 6.0};
  const RollingContact c{n, w, overlap, r_eff, 1e-9, f, in.rolling_friction};
  Vec3 unused{0, 0, 0};
  const Vec3 m = CdtRolling::torque(pp, c, 1e-6, unused);
  const double size = in.rolling_friction * f.k_n * overlap * r_eff;
  const double wmag = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
  double r[3] = {w.x * size / wmag, w.y * size / wmag, w.z * size / wmag};
  const double rn = r[0] * n.x + r[1] * n.y + r[2] * n.z;
  const Vec3 expected{-(r[0] - n.x * rn), -(r[1] - n.y * rn), -(r[2] - n.z * rn)};
  EXPECT_LT(relative(m, expected), 1e-14);
  EXPECT_LT(norm(m), 0.9 * size) << "the twisting part of the spin reduces the torque";
  EXPECT_NEAR(dot(m, n), 0.0, 1e-15 * size);
  const RollingContact still{n, {0, 0, 0}, overlap, r_eff, 1e-9, f, in.rolling_friction};
  EXPECT_EQ(norm(CdtRolling::torque(pp, still, 1e-6, unused)), 0.0);
}

// At a wall the rolling models see LIGGGHTS' contact-point spin c_i w_i / d_w (history_update
// "liggghts") or the particle's spin (objective).
TEST(ContactConventions, WallSpinIsLiggghtsContactPointSpin) {
  const Vec3 w{10.0, -4.0, 2.0};
  const double r = 5e-4, overlap = 1e-5, ci = r - 0.5 * overlap, dist = r - overlap;
  const Vec3 s = LiggghtsHistory::wall_spin(w, ci, 1.0 / dist);
  EXPECT_LT(relative(s, (ci / dist) * w), 1e-15);
  EXPECT_NEAR(norm(s) / norm(w), 1.0 + 0.5 * overlap / dist, 1e-15);
  EXPECT_EQ(norm(ObjectiveHistory::wall_spin(w, ci, 1.0 / dist) - w), 0.0);
}

// --- history_reset (kernels/neighbor/neighbor_view.h) -------------------------------------------

// A small grain bouncing twice on a fixed big one under strong gravity (oblique, spinning, EPSD2):
// its first contact ends, it flies for a hundred steps or more with no neighbour rebuild (skin
// 10 mm), and it lands again (and again: the comparisons end with the second contact).
SimulationConfig bouncing_grain(HistoryReset reset) {
  using namespace odem::test;
  SimulationConfig c = empty_scene(1e-6, {-5e-3, -5e-3, -5e-3}, {5e-3, 5e-3, 5e-3},
                                   {0, 0, -1000.0}, RollingModel::epsd2);
  const int m = add_material(c, {"sand", 1e8, 0.3, 2600.0});
  set_contact(c, m, m, {0.6, 0.5, 0.3});
  c.skin = 1e-2;
  c.history_reset = reset;
  c.particles.add(m, 1e-3, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, kFlagFixed);
  c.particles.add(m, 5e-4, {3e-4, 0, 1.47e-3}, {0.05, 0.02, -0.2}, {0, 30.0, 5.0});
  return c;
}

bool touching(const ParticleState& s) {
  return norm(s.position[1] - s.position[0]) < s.radius[0] + s.radius[1];
}

// The steps where the first contact ends, the second begins and ends.
struct Bounces {
  long first_end = -1, second_start = -1, second_end = -1;
};

Bounces find_bounces(const SimulationConfig& c) {
  Simulation sim(c);
  Bounces b;
  bool was = touching(sim.download());
  for (long k = 1; k <= 4000 && b.second_end < 0; ++k) {
    sim.advance(1);
    const bool now = touching(sim.download());
    if (was && !now) (b.first_end < 0 ? b.first_end : b.second_end) = k;
    if (!was && now && b.first_end >= 0) b.second_start = k;
    was = now;
  }
  return b;
}

// at_separation clears the springs when the contact ends; at_rebuild keeps them until the next
// neighbour build (LIGGGHTS 3.8), so the second landing starts from the old springs and ends
// elsewhere; a rebuild during the flight clears them: at_rebuild then gives at_separation's
// result bitwise (both rebuilt at the same step; a rebuild alone changes round-off, the pair
// then being a far one whose contact starts in start_far_contacts).
TEST(ContactConventions, HistoryResetAtRebuildKeepsEndedSpringsUntilTheNextBuild) {
  const Bounces b = find_bounces(bouncing_grain(HistoryReset::at_separation));
  ASSERT_GT(b.first_end, 0);
  ASSERT_GT(b.second_start, b.first_end + 20);
  ASSERT_GT(b.second_end, b.second_start + 10);
  const long mid = (b.first_end + b.second_start) / 2, end = b.second_end;
  std::printf("[ bounces ] first contact ends at step %ld, second %ld..%ld\n", b.first_end,
              b.second_start, b.second_end);
  std::vector<std::unique_ptr<Simulation>> runs;
  for (HistoryReset r : {HistoryReset::at_separation, HistoryReset::at_rebuild,
                         HistoryReset::at_separation, HistoryReset::at_rebuild})
    runs.push_back(std::make_unique<Simulation>(bouncing_grain(r)));
  for (auto& s : runs) s->advance(mid);
  EXPECT_TRUE(test::bitwise_equal(runs[0]->download(), runs[1]->download())) << "same until it lands";
  runs[2]->request_rebuild();
  runs[3]->request_rebuild();
  for (auto& s : runs) s->advance(end - mid);
  EXPECT_EQ(runs[1]->counters().rebuilds, 1) << "no rebuild may clear the springs in flight";
  const ParticleState cleared = runs[0]->download(), kept = runs[1]->download();
  EXPECT_GT(relative(kept.angular_velocity[1], cleared.angular_velocity[1]), 1e-6);
  EXPECT_GT(relative(kept.velocity[1], cleared.velocity[1]), 1e-9);
  const ParticleState cleared_rebuilt = runs[2]->download();
  EXPECT_TRUE(test::bitwise_equal(cleared_rebuilt, runs[3]->download()));
  EXPECT_LT(relative(cleared_rebuilt.angular_velocity[1], cleared.angular_velocity[1]), 1e-12);
}

}  // namespace
}  // namespace odem
