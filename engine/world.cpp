// The world's set-up and state, and the step as its sequence of stages (engine/world.hpp), with
// the serial ones: the checks, the threads' sums, the wall bodies and the next time step.
#include "world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "contact_law.hpp"
#include "errors.hpp"
#include "world_scratch.hpp"

namespace shearbox {

World::World(const WorldConfig& config, const Material& material)
    : config_(config), material_(material) {
  if (!(config.thickness > 0.0)) throw InvalidSetup("thickness must be > 0");
  if (!(config.domain_hi.x > config.domain_lo.x && config.domain_hi.y > config.domain_lo.y))
    throw InvalidSetup("domain_hi must exceed domain_lo in x and y");
  // Up to 2 so that studies can step past the bound on purpose (bench/timestep_heating
  // reproduces the usual 2 sqrt(m / k) step this way, MODEL.md §4.2); requests are held to a
  // stricter range by api/.
  if (!(config.time_step.safety > 0.0 && config.time_step.safety <= 2.0))
    throw InvalidSetup("time_step.safety must lie in (0, 2]");
  if (config.threads < 1 || config.threads > 64) throw InvalidSetup("threads must lie in [1, 64]");
  set_material(material);
  simd_ = usable_simd_level(config.simd);
  team_ = std::make_unique<ThreadTeam>(config.threads);
  scratch_.resize(static_cast<std::size_t>(config.threads));
}

World::~World() = default;

std::size_t World::add_particle(Vec2 position, double radius) {
  stale_ = true;
  return particles_.add(position, radius, material_.density, config_.thickness);
}

void World::set_material(const Material& material) {
  material_ = material;
  pair_coef_ = pair_coefficients(material);
  wall_coef_ = wall_coefficients(material);
  const bool rolling = material.rolling_friction > 0.0;
  if (rolling != rolling_) stale_ = true;
  rolling_ = rolling;
}

double World::stiffness_floor() const {
  return shearbox::stiffness_floor(material_, r_max_, config_.time_step.reference_overlap_ratio);
}

void World::set_time_step_safety(double safety) {
  if (!(safety > 0.0 && safety <= 2.0)) throw InvalidSetup("time_step.safety must lie in (0, 2]");
  config_.time_step.safety = safety;
  // dt_ == 0: nothing built yet, and the first build sets it.
  if (config_.time_step.fixed <= 0.0 && dt_ > 0.0) dt_ = safety * critical_time_step();
}

double World::critical_time_step() const {
  if (m_min_ == 0.0) return std::numeric_limits<double>::infinity();  // nothing built yet
  return critical_step_for(std::max(last_.k_max, stiffness_floor()));
}

double World::critical_step_for(double k) const { return critical_step(m_min_, k); }

WorldState World::save_state() const {
  if (stale_) throw InvalidSetup("save_state needs a stepped world (the lists are stale)");
  WorldState st;
  st.particles = particles_;
  st.bodies.reserve(walls_.bodies().size());
  for (const WallBody& b : walls_.bodies())
    st.bodies.push_back({b.position, b.angle, b.velocity, b.omega, b.force, b.moment,
                         b.stiffness_sum, b.damping_sum, b.contacts});
  st.pairs = pairs_;
  st.wall_pairs = wall_pairs_;
  st.x_built = x_built_;
  st.y_built = y_built_;
  st.wall_moved = wall_moved_;
  st.max_drift2 = max_drift2_;
  st.skin = skin_;
  st.dt = dt_;
  st.time = time_;
  st.steps = steps_;
  st.rolling = rolling_;
  st.last = last_;
  return st;
}

void World::restore_state(const WorldState& st) {
  const std::size_t n = st.particles.size();
  if (st.bodies.size() != walls_.bodies().size())
    throw InvalidSetup("restore_state: " + std::to_string(st.bodies.size()) +
                       " wall bodies saved, the world has " +
                       std::to_string(walls_.bodies().size()));
  if (st.rolling != rolling_)
    throw InvalidSetup("restore_state: saved with rolling resistance " +
                       std::string(st.rolling ? "on" : "off") + ", the world's material differs");
  if (st.pairs.start.size() != n + 1 || st.wall_pairs.start.size() != n + 1 ||
      st.x_built.size() != n || st.y_built.size() != n)
    throw InvalidSetup("restore_state: list layout does not match the particle count");
  for (const std::uint32_t f : st.wall_pairs.other)
    if (f >= walls_.features().size())
      throw InvalidSetup("restore_state: a wall list entry names a feature the world lacks");
  particles_ = st.particles;
  auto& bodies = walls_.bodies();
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const WallBodyState& s = st.bodies[b];
    bodies[b].position = s.position;
    bodies[b].angle = s.angle;
    bodies[b].velocity = s.velocity;
    bodies[b].omega = s.omega;
    bodies[b].force = s.force;
    bodies[b].moment = s.moment;
    bodies[b].stiffness_sum = s.stiffness_sum;
    bodies[b].damping_sum = s.damping_sum;
    bodies[b].contacts = s.contacts;
  }
  walls_.update_features();
  pairs_ = st.pairs;
  wall_pairs_ = st.wall_pairs;
  x_built_ = st.x_built;
  y_built_ = st.y_built;
  wall_moved_ = st.wall_moved;
  max_drift2_ = st.max_drift2;
  skin_ = st.skin;
  dt_ = st.dt;
  time_ = st.time;
  steps_ = st.steps;
  last_ = st.last;
  derive();  // the lists as saved, not rebuilt: the run continues exactly
}

void World::step() {
  if (particles_.size() == 0) throw InvalidSetup("the world has no particles");
  broad_phase();
  bool within_limits = true;
  team_->run([&](int t) {
    contact_forces(t);
    team_->barrier();
    // Every thread reads the same totals, so all agree on whether to integrate.
    if (!forces_within_limits()) {
      if (t == 0) within_limits = false;
      gather_spills(t);  // the failed step's forces, and the spill buffers cleared
      return;
    }
    integrate(t);
  });
  reduce_step();
  check_step(within_limits);
  reduce_wall_loads();
  if (energy_on_) account_energy();
  integrate_walls();
  next_time_step();
}

bool World::forces_within_limits() const {
  double k_max = 0.0, overlap = 0.0;
  for (const ThreadScratch& s : scratch_) {
    k_max = std::max(k_max, s.k_max);
    overlap = std::max(overlap, s.overlap_max);
  }
  const bool dt_too_large =
      config_.time_step.fixed > 0.0 && k_max > 0.0 && dt_ > critical_step_for(k_max);
  return !(overlap > config_.limits.max_overlap_ratio || dt_too_large || !std::isfinite(k_max));
}

void World::reduce_step() {
  StepStats s;
  for (const ThreadScratch& ts : scratch_) {
    s.k_max = std::max(s.k_max, ts.k_max);
    s.max_overlap_ratio = std::max(s.max_overlap_ratio, ts.overlap_max);
    s.pair_contacts += ts.pair_contacts;
    s.wall_contacts += ts.wall_contacts;
    s.normal_force_sum += ts.fn_sum;
    s.kinetic_energy += ts.kinetic;
    s.max_speed = std::max(s.max_speed, ts.speed2_max);
    max_drift2_ = std::max(max_drift2_, ts.drift2_max);
  }
  s.max_speed = std::sqrt(s.max_speed);
  last_ = s;
}

void World::check_step(bool within_limits) const {
  const StepStats& s = last_;
  const auto& limits = config_.limits;
  if (!within_limits) {
    if (!std::isfinite(s.k_max))
      throw NumericalInstability("contact_stiffness", s.k_max, 0.0, steps_);
    if (s.max_overlap_ratio > limits.max_overlap_ratio)
      throw NumericalInstability("overlap_ratio", s.max_overlap_ratio, limits.max_overlap_ratio,
                                 steps_, "overlap over the smaller radius");
    throw NumericalInstability("time_step_s", dt_, critical_step_for(s.k_max), steps_,
                               "fixed step above the critical step of the stiffest mode");
  }
  if (!std::isfinite(s.kinetic_energy))
    throw NumericalInstability("kinetic_energy", s.kinetic_energy, 0.0, steps_,
                               "not a finite number");
  const double step_move = s.max_speed * dt_ / r_min_;
  if (step_move > limits.max_step_displacement_ratio)
    throw NumericalInstability("step_displacement_ratio", step_move,
                               limits.max_step_displacement_ratio, steps_,
                               "largest distance moved in one step over the smallest radius");
}

void World::reduce_wall_loads() {
  // The per-thread loads in thread order (deterministic).
  walls_.clear_loads();
  auto& bodies = walls_.bodies();
  for (const ThreadScratch& ts : scratch_) {
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      bodies[b].force.x += ts.body[b].fx;
      bodies[b].force.y += ts.body[b].fy;
      bodies[b].moment += ts.body[b].moment;
      bodies[b].stiffness_sum += ts.body[b].stiffness;
      bodies[b].damping_sum += ts.body[b].damping;
      bodies[b].contacts += ts.body[b].contacts;
    }
  }
}

void World::next_time_step() {
  time_ += dt_;
  ++steps_;
  if (config_.time_step.fixed <= 0.0) dt_ = config_.time_step.safety * critical_time_step();
}

}  // namespace shearbox
