// The contact models, registered in one place. A contact law is a normal model (its tangential
// part is the shared history spring, kernels/contact/tangential_history.h), a rolling model and
// the history update (how the stored springs follow the turning contact, tangential_history.h),
// chosen per scene by the case ([contact] normal / rolling / history_update, cases/README.md).
//
// A normal model is one header (kernels/contact/normal_*.h) with a struct of:
//   contact_time_name                       the dt check's words for its contact time
//   Params                                  its per-material-pair parameters (device table)
//   make_params(PairInputs) -> Params       built on the host (host/engine/materials.cpp)
//   stiffness(Params, d, R*, m*)            -> {k_n, k_t} at overlap d
//   force(Params, d, v_n, R*, m*)           -> {F_n, k_n, k_t, gamma_t} (NormalForce)
//   normal_energy({k_n, k_t}, d)            the normal spring's stored energy
//   contact_time(Params, m*, R*, v)         the contact duration at impact speed v (dt check,
//                                           host/engine/timestep_check.cpp)
// A rolling model is one header (kernels/contact/rolling_*.h) with a struct of:
//   has_spring                              whether it keeps a rolling torque per contact
//   Params, make_params(PairInputs)         as above
//   torque(Params, RollingContact, dt, M_r) the torque on particle i; advances its spring M_r
//   stiffness(Params, {k_n, k_t}, R*, mu_r) k_r, for the spring's energy |M_r|^2 / (2 k_r)
//
// Adding a model: its header, then here: its enum value and name (same order), its Params in
// PairParams' list, its case in with_normal_model / with_rolling_model. The kernels
// (kernels/loops/pair_forces.h, wall_forces.h), the energy guard (kernels/loops/reductions.h)
// and the dt check reach the models only through contact_law, contact_elastic_energy and
// with_contact_law below.
#pragma once
#include "kernels/contact/contact_params.h"
#include "kernels/contact/normal_hertz.h"
#include "kernels/contact/normal_hooke.h"
#include "kernels/contact/rolling_cdt.h"
#include "kernels/contact/rolling_epsd2.h"
#include "kernels/contact/rolling_epsd3.h"
#include "kernels/contact/rolling_none.h"
#include "kernels/contact/tangential_history.h"

namespace odem {

enum class NormalModel { hertz = 0, hooke = 1 };
enum class RollingModel { none = 0, cdt = 1, epsd2 = 2, epsd3 = 3 };
enum class HistoryUpdate { liggghts = 0, objective = 1 };

// The case reader's words, in enum order (host/scene/case_file.cpp).
inline constexpr const char* kNormalModelNames[] = {"hertz", "hooke"};
inline constexpr const char* kRollingModelNames[] = {"none", "cdt", "epsd2", "epsd3"};
inline constexpr const char* kHistoryUpdateNames[] = {"liggghts", "objective"};

// The per-material-pair parameters of every registered model, one table entry (indexed by
// material_a * n_materials + material_b): each model reads its own Params base.
template <class... Models>
struct PairParamsOf : SharedPairParams, Models::Params... {
  static PairParamsOf make(const PairInputs& in) {
    PairParamsOf p{};
    static_cast<SharedPairParams&>(p) = SharedPairParams::make_params(in);
    ((static_cast<typename Models::Params&>(p) = Models::make_params(in)), ...);
    return p;
  }
};
using PairParams = PairParamsOf<HertzNormal, HookeNormal, NoRolling, CdtRolling, Epsd2Rolling,
                                Epsd3Rolling>;

// A normal model, a rolling model and a history update: the kernels' template parameter.
template <class Normal_, class Rolling_, class History_ = LiggghtsHistory>
struct ModelPair {
  using Normal = Normal_;
  using Rolling = Rolling_;
  using History = History_;
};

// f(ModelPair<N, R>{}) for the models chosen at run time: the one dispatch from the case's
// choice to the kernels' specialisations.
template <class F>
decltype(auto) with_normal_model(NormalModel m, F&& f) {
  switch (m) {
    case NormalModel::hooke: return f(HookeNormal{});
    case NormalModel::hertz: break;
  }
  return f(HertzNormal{});
}

template <class F>
decltype(auto) with_rolling_model(RollingModel m, F&& f) {
  switch (m) {
    case RollingModel::none: return f(NoRolling{});
    case RollingModel::cdt: return f(CdtRolling{});
    case RollingModel::epsd3: return f(Epsd3Rolling{});
    case RollingModel::epsd2: break;
  }
  return f(Epsd2Rolling{});
}

template <class F>
decltype(auto) with_history_update(HistoryUpdate h, F&& f) {
  if (h == HistoryUpdate::objective) return f(ObjectiveHistory{});
  return f(LiggghtsHistory{});
}

template <class F>
decltype(auto) with_contact_law(NormalModel normal, RollingModel rolling, HistoryUpdate history,
                                F&& f) {
  return with_normal_model(normal, [&](auto n) {
    return with_rolling_model(rolling, [&](auto r) {
      return with_history_update(history, [&](auto h) {
        return f(ModelPair<decltype(n), decltype(r), decltype(h)>{});
      });
    });
  });
}

ODEM_DEVICE_BEGIN

struct ContactForce {
  double fn;  // normal force along n (positive = repulsive)
  Vec3 ft;    // tangential force on particle i
  Vec3 m_r;   // rolling torque on particle i (j receives -m_r)
};

// The contact law of one contact, particle-particle or particle-wall (a wall has infinite
// radius and mass: R* = r_i, m* = m_i, mr2_eff = m_i r_i^2). n: unit normal from j to i;
// overlap > 0; v_rel: velocity of i's contact point relative to j's; omega_rel = w_i - w_j (at a
// wall LIGGGHTS' contact-point spin, kernels/loops/wall_forces.h). Advances the tangential
// spring (shear) and the rolling spring (roll, if the model has one) by the law's History,
// in LIGGGHTS' order: normal force, tangential force, rolling torque.
template <class Law>
ODEM_ALWAYS_INLINE ContactForce contact_law(Vec3 n, double overlap, Vec3 v_rel, Vec3 omega_rel,
                                            double r_eff, double m_eff, double mr2_eff,
                                            const PairParams& pp, SpringSteps dt, Vec3& shear,
                                            Vec3& roll) {
  using Normal = typename Law::Normal;
  using Rolling = typename Law::Rolling;
  using History = typename Law::History;
  const double v_n = dot(v_rel, n);
  // The models' parameters as copies, not as references to PairParams' bases: with a base
  // reference GCC 12 does not vectorise the CPU pair kernel's batch loop (0.56x speed, measured).
  const typename Normal::Params np = pp;
  const NormalForce f = Normal::force(np, overlap, v_n, r_eff, m_eff);
  const Vec3 v_t = v_rel - v_n * n;
  const Vec3 ft = tangential_history_force<History>(n, v_t, f.fn, f.k_t, f.gamma_t, pp.friction,
                                                    dt.tangential, shear);
  const typename Rolling::Params rp = pp;
  if constexpr (Rolling::has_spring) roll = History::carry_rolling(roll, n);
  const Vec3 m_r = Rolling::torque(rp, RollingContact{n, omega_rel, overlap, r_eff, mr2_eff, f,
                                                      pp.rolling_friction}, dt.rolling, roll);
  return {f.fn, ft, m_r};
}

// Elastic energy stored in a contact of overlap d with its tangential spring xi and rolling
// spring M_r (zero for models without one):
//   normal      the normal model's normal_energy
//   tangential  1/2 k_t |xi|^2
//   rolling     |M_r|^2 / (2 k_r)
template <class Law>
inline double contact_elastic_energy(double overlap, double r_eff, double m_eff,
                                     const PairParams& pp, Vec3 shear, Vec3 roll) {
  using Normal = typename Law::Normal;
  using Rolling = typename Law::Rolling;
  const ContactStiffness k = Normal::stiffness(pp, overlap, r_eff, m_eff);
  double rolling = 0.0;
  if constexpr (Rolling::has_spring) {
    const double m2 = dot(roll, roll);
    rolling = m2 > 0.0 ? 0.5 * m2 / Rolling::stiffness(pp, k, r_eff, pp.rolling_friction) : 0.0;
  }
  return Normal::normal_energy(k, overlap) + 0.5 * k.k_t * dot(shear, shear) + rolling;
}

ODEM_DEVICE_END

}  // namespace odem
