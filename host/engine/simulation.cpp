// Simulation: the step loop and the device-resident state (see simulation.h and engine.h).
#include "host/engine/simulation.h"

#include "host/engine/engine.h"

namespace odem {

ParticleState Simulation::download(const std::vector<int64_t>& ids) const {
  Engine& s = *engine_;
  std::vector<int64_t> live;
  for (int64_t id : ids) {
    if (id < 0 || id >= static_cast<int64_t>(s.cfg.particles.size()))
      throw InputError("particle id " + std::to_string(id) + " does not exist");
    const auto gone = [id](const RemovedParticle& r) { return r.id == id; };
    if (std::none_of(s.removed.begin(), s.removed.end(), gone)) live.push_back(id);
  }
  const int count = static_cast<int>(live.size());
  ParticleState out;
  out.resize(count);
  if (count == 0) return out;
  s.tracked_ids.resize(count);
  s.tracked_ids.upload(live.data(), count);
  s.tracked_values.resize(static_cast<std::size_t>(count) * kTrackedValues);
  gather_tracked(s.particles.view(), s.index_of_gid.data(), s.tracked_ids.data(), count,
                 s.tracked_values.data());
  std::vector<double> v(static_cast<std::size_t>(count) * kTrackedValues);
  s.tracked_values.download(v.data(), v.size());
  for (int k = 0; k < count; ++k) {
    const double* o = v.data() + static_cast<std::size_t>(k) * kTrackedValues;
    out.id[k] = live[k];
    out.position[k] = {o[0], o[1], o[2]};
    out.velocity[k] = {o[3], o[4], o[5]};
    out.angular_velocity[k] = {o[6], o[7], o[8]};
    out.force[k] = {o[9], o[10], o[11]};
    out.torque[k] = {o[12], o[13], o[14]};
    out.radius[k] = o[15];
  }
  return out;
}

Simulation::Simulation(const SimulationConfig& config) : engine_(std::make_unique<Engine>(config)) {}
Simulation::~Simulation() = default;
void Simulation::advance(long steps) { engine_->advance(steps); }
long Simulation::step() const { return engine_->step; }
double Simulation::time() const { return engine_->step * engine_->cfg.dt; }
const SimulationConfig& Simulation::config() const { return engine_->cfg; }
ParticleState Simulation::download() const { return engine_->download(); }
const RunCounters& Simulation::counters() const { return engine_->counters; }
void Simulation::request_rebuild() { engine_->rebuild_requested = true; }
void Simulation::save_checkpoint(const std::string& path) const { engine_->save_checkpoint(path); }
void Simulation::load_checkpoint(const std::string& path) { engine_->load_checkpoint(path); }
void Simulation::set_run_history(const RunHistory& h) {
  engine_->history = h;
  engine_->history_known = true;
}
const RunHistory* Simulation::run_history() const {
  return engine_->history_known ? &engine_->history : nullptr;
}

EnergyReport Simulation::kinetic_energy() const {
  const KineticEnergy e = odem::kinetic_energy(engine_->particles.view());
  return {e.translational, e.rotational};
}

double Simulation::gravitational_energy() const {
  return odem::gravitational_energy(engine_->particles.view(), engine_->cfg.gravity);
}

double Simulation::total_energy() const { return engine_->total_energy(); }
double Simulation::energy_reference() const { return engine_->energy_reference; }
const std::vector<RemovedParticle>& Simulation::removed() const { return engine_->removed; }

long Simulation::contact_count() const {
  return count_nonzero(engine_->shares.touching(), engine_->neighbors.contacts());
}

long Simulation::wall_contact_count() const {
  return count_nonzero(engine_->wall_list.touching(), engine_->wall_list.entries());
}

std::vector<std::pair<std::string, std::size_t>> Simulation::device_bytes_by_part() const {
  const Engine& s = *engine_;
  return {{"particles", s.particles.bytes()},
          {"neighbour_list", s.neighbors.bytes()},
          {"partner_shares", s.shares.bytes()},
          {"wall_list", s.wall_list.bytes()},
          {"cell_sort", s.sorter.bytes() + s.permuter.bytes()},
          {"bonds", s.bonds.bytes() + s.bond_of_slot.bytes()},
          {"other", s.params.bytes() + s.walls.bytes() + s.index_of_gid.bytes() +
                        s.tracked_ids.bytes() + s.tracked_values.bytes()}};
}

std::size_t Simulation::device_bytes() const {
  std::size_t b = 0;
  for (const auto& part : device_bytes_by_part()) b += part.second;
  return b;
}

long Simulation::bond_count() const { return engine_->bonds.size(); }

BondState Simulation::download_bonds() const {
  Engine& s = *engine_;
  const long nb = s.bonds.size();
  BondState out;
  out.a.resize(nb);
  out.b.resize(nb);
  out.broken_step.resize(nb);
  for (long k = 0; k < nb; ++k) {
    out.a[k] = s.cfg.bonds[k].a;
    out.b[k] = s.cfg.bonds[k].b;
  }
  s.bonds.broken_step().download(out.broken_step.data(), nb);
  return out;
}

}  // namespace odem
