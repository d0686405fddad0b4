// The stepping time of this process and of a run's earlier ones (RunHistory, kept by
// checkpoints): what a checkpoint records, and the throughput summary.json reports.
#pragma once
#include <nlohmann/json.hpp>

#include "host/engine/simulation.h"

namespace odem {

class SegmentClock {
 public:
  explicit SegmentClock(const Simulation& sim)
      : first_step_(sim.step()), known_(sim.run_history() != nullptr) {
    if (known_) before_ = *sim.run_history();
  }
  void add(double wall_seconds, double cpu_seconds) {
    wall_ += wall_seconds;
    cpu_ += cpu_seconds;
  }
  double wall_seconds() const { return wall_; }
  double cpu_seconds() const { return cpu_; }
  long first_step() const { return first_step_; }
  // Records the earlier processes and this one in the next checkpoint of `sim` (nothing when a
  // checkpoint without the record was resumed: its earlier time is unknown).
  void record(Simulation& sim) const {
    if (known_) sim.set_run_history({before_.wall_seconds + wall_, before_.cpu_seconds + cpu_,
                                     before_.segments + 1});
  }
  // summary.json: this process's steps and rate, and those of all segments (null if unknown).
  void summarise(nlohmann::json& summary, long step, double particles) const {
    const long made = step - first_step_;
    summary["resumed_from_step"] = first_step_ > 0 ? nlohmann::json(first_step_) : nlohmann::json(nullptr);
    summary["steps_this_process"] = made;
    summary["wall_seconds"] = wall_;
    summary["cpu_seconds"] = cpu_;
    summary["particle_steps_per_second"] = wall_ > 0 ? particles * made / wall_ : 0.0;
    if (!known_) {
      summary["all_segments"] = nullptr;
      return;
    }
    const double wall = before_.wall_seconds + wall_;
    summary["all_segments"] = {{"segments", before_.segments + 1},
                               {"steps", step},
                               {"wall_seconds", wall},
                               {"cpu_seconds", before_.cpu_seconds + cpu_},
                               {"particle_steps_per_second", wall > 0 ? particles * step / wall : 0.0}};
  }

 private:
  long first_step_;
  bool known_;
  RunHistory before_;
  double wall_ = 0.0, cpu_ = 0.0;
};

}  // namespace odem
