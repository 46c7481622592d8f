#include "world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "contact_law.hpp"
#include "errors.hpp"
#include "pair_block.hpp"
#include "simd_dispatch.hpp"
#include "wall_block.hpp"
#include "wall_contact.hpp"

namespace shearbox {

namespace {

// Pass 2 of the pair pass over the touching entries of a block. In: inv_d the squared
// distance, a the radius sum, damp m*, r_star R*. Out: inv_d becomes 1 / distance, delta the
// overlap, a the contact half-width sqrt(R* delta), damp the damping scale sqrt(m* a). Three
// dependent roots and a division per contact; over contiguous arrays with independent iterations
// the loop is vectorised, so their latencies overlap. Roots and quotients are correctly rounded in
// every lane width, so results do not depend on the SIMD level it runs at.
[[gnu::always_inline]] inline void contact_roots(std::uint32_t n, pair_block::Buffer& o) {
  for (std::uint32_t q = 0; q < n; ++q) {
    const double dist = std::sqrt(o.inv_d[q]);
    const double overlap = o.a[q] - dist;
    const double half_width = std::sqrt(o.r_star[q] * overlap);
    o.inv_d[q] = 1.0 / dist;
    o.delta[q] = overlap;
    o.a[q] = half_width;
    o.damp[q] = std::sqrt(o.damp[q] * half_width);
  }
}
// The integration pass over rows [begin, end) (World::integrate_rows).
namespace integrate {
struct Arrays {
  double *x, *y, *theta, *vx, *vy, *omega;
  const double *fx, *fy, *torque, *applied_fx, *applied_fy, *applied_torque;
  const double *mass, *inv_mass, *inv_inertia, *radius, *x_built, *y_built;
};
struct Sums {
  double kinetic = 0.0, speed2_max = 0.0, drift2_max = 0.0;
};

template <bool Applied, bool Damped>
[[gnu::always_inline]] inline Sums rows(const Arrays& a, std::uint32_t begin, std::uint32_t end,
                                        double dt, double alpha, Vec2 g) {
  // The pointers as locals: read through `a` inside the loop they would be reloaded after every
  // store, and the loop would not vectorise.
  double* __restrict const x = a.x;
  double* __restrict const y = a.y;
  double* __restrict const theta = a.theta;
  double* __restrict const vx = a.vx;
  double* __restrict const vy = a.vy;
  double* __restrict const omega = a.omega;
  const double* __restrict const fx = a.fx;
  const double* __restrict const fy = a.fy;
  const double* __restrict const torque = a.torque;
  const double* __restrict const applied_fx = a.applied_fx;
  const double* __restrict const applied_fy = a.applied_fy;
  const double* __restrict const applied_torque = a.applied_torque;
  const double* __restrict const mass = a.mass;
  const double* __restrict const inv_mass = a.inv_mass;
  const double* __restrict const inv_inertia = a.inv_inertia;
  const double* __restrict const radius = a.radius;
  const double* __restrict const x_built = a.x_built;
  const double* __restrict const y_built = a.y_built;
  double kinetic = 0.0, speed2_max = 0.0, drift2_max = 0.0;
  // Each row is independent; only the three sums combine them. As a SIMD reduction the kinetic
  // energy's sum is taken in another order (a diagnostic: the motion is the same bit for bit).
  // A 64-bit index: with a 32-bit one the compiler cannot rule out its wrapping around, and
  // the forced SIMD loop then addresses the arrays by gather and scatter instead of as runs.
#pragma omp simd reduction(+ : kinetic) reduction(max : speed2_max, drift2_max)
  for (std::size_t i = begin; i < end; ++i) {
    double fxi = fx[i], fyi = fy[i], tqi = torque[i];
    if constexpr (Applied) {
      fxi += applied_fx[i];
      fyi += applied_fy[i];
      tqi += applied_torque[i];
    }
    const double mi = mass[i];
    fxi += mi * g.x;
    fyi += mi * g.y;
    const double vx0 = vx[i], vy0 = vy[i], w0 = omega[i];
    if constexpr (Damped) {  // PFC local damping: F -= alpha |F| sign(v), per component
      fxi -= alpha * std::abs(fxi) * (vx0 > 0.0 ? 1.0 : (vx0 < 0.0 ? -1.0 : 0.0));
      fyi -= alpha * std::abs(fyi) * (vy0 > 0.0 ? 1.0 : (vy0 < 0.0 ? -1.0 : 0.0));
      tqi -= alpha * std::abs(tqi) * (w0 > 0.0 ? 1.0 : (w0 < 0.0 ? -1.0 : 0.0));
    }
    // Semi-implicit Euler (MODEL.md §4.1): velocities first, then positions with them.
    const double vxi = vx0 + fxi * inv_mass[i] * dt;
    const double vyi = vy0 + fyi * inv_mass[i] * dt;
    const double wi = w0 + tqi * inv_inertia[i] * dt;
    vx[i] = vxi;
    vy[i] = vyi;
    omega[i] = wi;
    const double xi = x[i] + vxi * dt, yi = y[i] + vyi * dt;
    x[i] = xi;
    y[i] = yi;
    theta[i] += wi * dt;
    const double v2 = vxi * vxi + vyi * vyi, ri = radius[i], s2 = wi * wi * ri * ri;
    kinetic += 0.5 * mi * (v2 + 0.5 * s2);  // I = m r^2 / 2
    // Surface speed of the spin counts too: a rotational blow-up shows there first.
    speed2_max = std::max(speed2_max, std::max(v2, s2));
    const double ex = xi - x_built[i], ey = yi - y_built[i];
    drift2_max = std::max(drift2_max, ex * ex + ey * ey);
  }
  return {kinetic, speed2_max, drift2_max};
}
}  // namespace integrate

}  // namespace

// Per-thread output of the force pass and the integration pass. Threads never share a line.
struct alignas(64) World::ThreadScratch {
  // Spill buffer: partners' shares in later threads' rows (World::forces), up to row
  // spill_end; empty if the thread's entries have no such partner (one thread).
  std::vector<double> fx, fy, torque;
  std::uint32_t spill_end = 0;
  struct BodyLoad {
    double fx = 0.0, fy = 0.0, moment = 0.0, stiffness = 0.0, damping = 0.0;
    std::int32_t contacts = 0;
  };
  std::vector<BodyLoad> body;
  std::vector<FeatureContact> geometry;  // wall entries of one particle row
  wall_block::Buffer wall_touch;         // the owned wall contacts of its rows (wall_forces)
  // The touching pair entries of one block (pair_forces).
  std::unique_ptr<pair_block::Buffer> touch = std::make_unique<pair_block::Buffer>();
  double k_max = 0.0, overlap_max = 0.0, fn_sum = 0.0;
  std::int64_t pair_contacts = 0, wall_contacts = 0;
  double kinetic = 0.0, speed2_max = 0.0, drift2_max = 0.0;
  double d_normal = 0.0, d_tangential = 0.0, d_rolling = 0.0;  // this step, when tracking
};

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

double World::critical_step_for(double k) const {
  return damped_critical_step(material_, m_min_, k);
}

void World::prepare() {
  Particles& p = particles_;
  if (skin_ == 0.0) {
    double r_sum = 0.0;
    for (const double r : p.radius) r_sum += r;
    skin_ = config_.skin > 0.0 ? config_.skin : 0.2 * r_sum / static_cast<double>(p.size());
  }
  walls_.update_features();
  search_.build(p, walls_, skin_, config_.domain_lo, config_.domain_hi, rolling_, steps_, pairs_,
                wall_pairs_);
  x_built_ = p.x;
  y_built_ = p.y;
  max_drift2_ = 0.0;
  wall_moved_ = 0.0;
  derive();
}

void World::derive() {
  Particles& p = particles_;
  const std::size_t n = p.size();
  r_min_ = std::numeric_limits<double>::infinity();
  r_max_ = 0.0;
  m_min_ = std::numeric_limits<double>::infinity();
  double m_min_all = m_min_;
  for (std::size_t i = 0; i < n; ++i) {
    r_min_ = std::min(r_min_, p.radius[i]);
    r_max_ = std::max(r_max_, p.radius[i]);
    m_min_all = std::min(m_min_all, p.mass[i]);
    if (p.inv_mass[i] > 0.0) m_min_ = std::min(m_min_, p.mass[i]);
  }
  if (!std::isfinite(m_min_)) m_min_ = m_min_all;
  // Per-entry constants of the pair law, fixed between builds (radii and masses change only
  // through invalidate()): they take three divisions per contact out of the force pass, whose
  // divider unit (shared by sqrt and div) is its bottleneck (docs/NUMERICS.md §9).
  const std::size_t entries = pairs_.entries();
  pair_r_star_.resize(entries);
  pair_m_star_.resize(entries);
  pair_inv_r_min_.resize(entries);
  pair_roll_damp_.resize(rolling_ ? entries : 0);
  pair_inv_r_star2_.resize(rolling_ ? entries : 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
      const std::uint32_t j = pairs_.other[k];
      const double ri = p.radius[i], rj = p.radius[j], mi = p.mass[i], mj = p.mass[j];
      pair_r_star_[k] = ri * rj / (ri + rj);
      pair_m_star_[k] = mi * mj / (mi + mj);
      pair_inv_r_min_[k] = 1.0 / std::min(ri, rj);
      // I_r: disks rolling about their contact point, I + m r^2 = 1.5 m r^2 (Ai et al. 2011).
      if (rolling_) {
        const double i_roll = 1.0 / (1.0 / (1.5 * mi * ri * ri) + 1.0 / (1.5 * mj * rj * rj));
        const double r_star = pair_r_star_[k], m_star = pair_m_star_[k];
        // c_r = 2 eta_r sqrt(I_r k_r), k_r = kt_coef sqrt(R* delta) R*^2, in terms of the pass's
        // damping scale sqrt(m* sqrt(R* delta)): c_r = this * that.
        pair_roll_damp_[k] = pair_coef_.rolling_damping_coef * r_star *
                             std::sqrt(i_roll * pair_coef_.kt_coef / m_star);
        pair_inv_r_star2_[k] = 1.0 / (r_star * r_star);
      }
    }

  // Split rows so each thread gets about the same number of list entries.
  const int threads = team_->size();
  row_begin_.assign(static_cast<std::size_t>(threads) + 1, static_cast<std::uint32_t>(n));
  row_begin_[0] = 0;
  const double total = static_cast<double>(pairs_.entries() + wall_pairs_.entries() + n);
  for (int t = 1, i = 0; t < threads; ++t) {
    const double target = total * t / threads;
    while (static_cast<std::size_t>(i) < n &&
           static_cast<double>(pairs_.start[static_cast<std::size_t>(i)] +
                               wall_pairs_.start[static_cast<std::size_t>(i)] +
                               static_cast<std::uint32_t>(i)) < target)
      ++i;
    row_begin_[static_cast<std::size_t>(t)] = static_cast<std::uint32_t>(i);
  }
  wall_rows_.clear();
  for (std::uint32_t i = 0; i < n; ++i)
    if (wall_pairs_.start[i + 1] > wall_pairs_.start[i]) wall_rows_.push_back(i);
  wall_row_begin_.resize(row_begin_.size());
  for (std::size_t t = 0; t < row_begin_.size(); ++t)
    wall_row_begin_[t] = static_cast<std::uint32_t>(
        std::lower_bound(wall_rows_.begin(), wall_rows_.end(), row_begin_[t]) - wall_rows_.begin());
  for (std::size_t t = 0; t < scratch_.size(); ++t) {
    ThreadScratch& s = scratch_[t];
    // The spill buffer (World::forces) and how far into later threads' rows it reaches.
    const std::uint32_t own_end = row_begin_[t + 1];
    s.spill_end = own_end;
    for (std::uint32_t k = pairs_.start[row_begin_[t]]; k < pairs_.start[own_end]; ++k)
      s.spill_end = std::max(s.spill_end, pairs_.other[k] + 1);
    const bool spills = s.spill_end > own_end;
    s.fx.assign(spills ? n : 0, 0.0);
    s.fy.assign(spills ? n : 0, 0.0);
    s.torque.assign(spills ? n : 0, 0.0);
    s.body.assign(walls_.bodies().size(), {});
    s.wall_touch.resize(wall_pairs_.start[own_end] - wall_pairs_.start[row_begin_[t]]);
  }
  if (dt_ == 0.0)
    dt_ = config_.time_step.fixed > 0.0 ? config_.time_step.fixed
                                        : config_.time_step.safety * critical_time_step();
  stale_ = false;
}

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
  if (stale_ || 4.0 * max_drift2_ > skin_ * skin_ || std::sqrt(max_drift2_) + wall_moved_ > skin_)
    prepare();
  walls_.update_features();

  bool unstable = false;
  const auto& limits = config_.limits;
  team_->run([&](int t) {
    forces(t);
    team_->barrier();
    // Every thread reads the same totals, so all agree on whether to integrate.
    double k_max = 0.0, overlap = 0.0;
    for (const ThreadScratch& s : scratch_) {
      k_max = std::max(k_max, s.k_max);
      overlap = std::max(overlap, s.overlap_max);
    }
    const bool dt_too_large =
        config_.time_step.fixed > 0.0 && k_max > 0.0 && dt_ > critical_step_for(k_max);
    if (overlap > limits.max_overlap_ratio || dt_too_large || !std::isfinite(k_max)) {
      if (t == 0) unstable = true;
      gather_spills(t);  // the failed step's forces, and the spill buffers cleared
      return;
    }
    integrate(t);
  });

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
  if (unstable) {
    if (!std::isfinite(s.k_max))
      throw NumericalInstability("contact_stiffness", s.k_max, 0.0, steps_);
    if (s.max_overlap_ratio > limits.max_overlap_ratio)
      throw NumericalInstability("overlap_ratio", s.max_overlap_ratio, limits.max_overlap_ratio,
                                 steps_, "overlap over the smaller radius");
    throw NumericalInstability("time_step_s", dt_, critical_step_for(s.k_max), steps_,
                               "fixed step above the critical step of the stiffest damped mode");
  }
  if (!std::isfinite(s.kinetic_energy))
    throw NumericalInstability("kinetic_energy", s.kinetic_energy, 0.0, steps_,
                               "not a finite number");
  const double step_move = s.max_speed * dt_ / r_min_;
  if (step_move > limits.max_step_displacement_ratio)
    throw NumericalInstability("step_displacement_ratio", step_move,
                               limits.max_step_displacement_ratio, steps_,
                               "largest distance moved in one step over the smallest radius");

  // Wall bodies: sum the per-thread loads (fixed order), then move them.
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
  if (energy_on_) {
    // Work the walls do on the particles this step: minus the particles' load on each body
    // times the body's motion over the step (velocity, spin about its reference point).
    for (const WallBody& body : bodies)
      energy_.boundary_work -= (body.force.x * body.velocity.x + body.force.y * body.velocity.y +
                                body.moment * body.omega) *
                               dt_;
    for (const ThreadScratch& ts : scratch_) {
      energy_.normal_dissipation += ts.d_normal;
      energy_.tangential_dissipation += ts.d_tangential;
      energy_.rolling_dissipation += ts.d_rolling;
    }
  }
  wall_moved_ += walls_.advance(dt_);

  time_ += dt_;
  ++steps_;
  if (config_.time_step.fixed <= 0.0) dt_ = config_.time_step.safety * critical_time_step();
}

void World::forces(int t) {
  ThreadScratch& s = scratch_[static_cast<std::size_t>(t)];
  s.k_max = s.overlap_max = s.fn_sum = 0.0;
  s.pair_contacts = s.wall_contacts = 0;
  for (auto& b : s.body) b = {};
  // Each thread adds the forces of its rows' contacts into the particles' arrays: all of its
  // own rows' shares, and the partners' shares where the partner is one of its rows too. A
  // partner beyond its rows (an entry's partner has the higher index, so only rows of later
  // threads, near the split) gets its share in the thread's spill buffer instead, which
  // gather_spills adds after the force passes. So each row of the particles' arrays is written
  // by its own thread only, and it clears them here without waiting for the others; no cache
  // line of them moves between cores in a step but those of the few spilled rows.
  Particles& p = particles_;
  const std::uint32_t begin = row_begin_[static_cast<std::size_t>(t)],
                      end = row_begin_[static_cast<std::size_t>(t) + 1];
  std::fill(p.fx.begin() + begin, p.fx.begin() + end, 0.0);
  std::fill(p.fy.begin() + begin, p.fy.begin() + end, 0.0);
  std::fill(p.torque.begin() + begin, p.torque.begin() + end, 0.0);
  s.d_normal = s.d_tangential = s.d_rolling = 0.0;
  // Rolling, energy tracking and friction are compile-time switches of the contact loops: off
  // means the code is not there (MODEL.md §3.4: no cost when rolling is off; no tangential
  // history without friction).
  if (rolling_) {
    if (energy_on_)
      contact_passes<true, true>(t);
    else
      contact_passes<true, false>(t);
  } else if (energy_on_) {
    contact_passes<false, true>(t);
  } else {
    contact_passes<false, false>(t);
  }
}

template <bool Rolling, bool Energy>
void World::contact_passes(int t) {
  if (pair_coef_.friction > 0.0)
    pair_forces<Rolling, Energy, true>(t);
  else
    pair_forces<Rolling, Energy, false>(t);
  if (wall_coef_.friction > 0.0)
    wall_forces<Rolling, Energy, true>(t);
  else
    wall_forces<Rolling, Energy, false>(t);
}

template <bool Rolling, bool Energy, bool Frictional>
void World::pair_forces(int t) {
  ThreadScratch& s = scratch_[static_cast<std::size_t>(t)];
  Particles& p = particles_;
  double* const fx = p.fx.data();
  double* const fy = p.fy.data();
  double* const tq = p.torque.data();
  // Partners beyond the thread's rows: their shares go to the spill buffer (World::forces).
  const std::uint32_t own_end = row_begin_[static_cast<std::size_t>(t) + 1];
  double* const spill_fx = s.fx.data();
  double* const spill_fy = s.fy.data();
  double* const spill_tq = s.torque.data();
  const double* const x = p.x.data();
  const double* const y = p.y.data();
  const double* const r = p.radius.data();
  const DiskArrays bodies = p.arrays();
  const std::uint32_t* const start = pairs_.start.data();
  const std::uint32_t* const other = pairs_.other.data();
  const double* const r_star = pair_r_star_.data();
  const double* const m_star = pair_m_star_.data();
  const double* const inv_r_min = pair_inv_r_min_.data();
  const double* const roll_damp = pair_roll_damp_.data();
  const double* const inv_r_star2 = pair_inv_r_star2_.data();
  double* const ft = pairs_.ft.data();
  double* const mr = pairs_.mr.data();
  // Restrict: the buffer never overlaps the particles' or the list's arrays.
  pair_block::Buffer& __restrict o = *s.touch;
  const ContactCoefficients c = pair_coef_;
  const double dt = dt_;
  double k_max = 0.0, overlap_max = 0.0, fn_sum = 0.0;
  double d_normal = 0.0, d_tangential = 0.0, d_rolling = 0.0;
  std::int64_t contacts = 0;

  // The entries go in blocks of passes over the block buffer. The law needs three dependent
  // square roots and a division per contact, and in one long scalar loop their latencies
  // serialise the contacts; split into passes whose iterations are independent, the roots
  // (pass 2) and the law (pass 3a) are vectorised, and only the sums stay scalar (3b). A block
  // is kBlock entries whatever rows they belong to: a row may continue in the next block, and
  // the sums' running row (i, fxi, fyi, tqi) carries over, so the results do not depend on it.
  const std::uint32_t row_end = row_begin_[static_cast<std::size_t>(t) + 1];
  if (row_begin_[static_cast<std::size_t>(t)] == row_end) return;  // a thread may have no rows
  // Pass 1's row: the entries [start[row], row_next) are its, xi, yi, ri its centre and radius.
  std::uint32_t row = row_begin_[static_cast<std::size_t>(t)];
  std::uint32_t row_next = start[row + 1];
  double xi = x[row], yi = y[row], ri = r[row];
  std::uint32_t i = row;  // the sums' running row
  double fxi = 0.0, fyi = 0.0, tqi = 0.0;
  const std::uint32_t e_end = start[row_end];
  for (std::uint32_t e0 = start[row]; e0 < e_end;) {
    const std::uint32_t e1 = std::min(e_end, e0 + pair_block::kBlock);
    // Pass 1: which entries of [e0, e1) touch.
    std::uint32_t n = 0;
    for (std::uint32_t k = e0; k < e1; ++k) {
      while (k == row_next) {  // on to the next row with entries
        ++row;
        row_next = start[row + 1];
        xi = x[row];
        yi = y[row];
        ri = r[row];
      }
      const std::uint32_t j = other[k];
      const double dx = x[j] - xi, dy = y[j] - yi, rs = ri + r[j];
      const double d2 = dx * dx + dy * dy;
      if (d2 >= rs * rs) {  // apart: the history ends with the contact (MODEL.md §3.6)
        ft[k] = 0.0;
        if constexpr (Rolling) mr[k] = 0.0;
        continue;
      }
      o.entry[n] = k;
      o.row[n] = row;
      o.other[n] = j;
      o.inv_d[n] = d2;
      o.a[n] = rs;
      ++n;
    }
    // The touching entries' constants and springs, in a loop of their own: inside pass 1 the
    // extra arrays would not fit in the registers.
    for (std::uint32_t q = 0; q < n; ++q) {
      const std::uint32_t k = o.entry[q];
      o.r_star[q] = r_star[k];
      o.damp[q] = m_star[k];
      o.ft_spring[q] = ft[k];
      if constexpr (Rolling) {
        o.roll_damp[q] = roll_damp[k];
        o.mr_spring[q] = mr[k];
        if constexpr (Energy) o.inv_r_star2[q] = inv_r_star2[k];
      }
    }
    // Pass 2: 1 / distance, overlap, contact half-width a, damping scale. Pass 3a: the law,
    // contact by contact (engine/pair_block.hpp). Both vectorised, at the world's SIMD level.
    simd::at_simd_level(simd_, [&] {
      contact_roots(n, o);
      pair_block::contact_law<Rolling, Energy, Frictional>(c, dt, n, bodies, o);
    });
    // Pass 3b: the sums, in row order as one loop would give them, and the springs back to
    // the list.
    for (std::uint32_t q = 0; q < n; ++q) {
      if (o.row[q] != i) {
        fx[i] += fxi;
        fy[i] += fyi;
        tq[i] += tqi;
        fxi = fyi = tqi = 0.0;
        i = o.row[q];
      }
      const std::uint32_t j = o.other[q], k = o.entry[q];
      const double fxk = o.fx[q], fyk = o.fy[q];
      const bool own = j < own_end;  // always with one thread
      fxi += fxk;
      fyi += fyk;
      (own ? fx : spill_fx)[j] -= fxk;
      (own ? fy : spill_fy)[j] -= fyk;
      tqi += o.torque_i[q];
      (own ? tq : spill_tq)[j] += o.torque_j[q];
      ft[k] = o.ft_spring[q];
      if constexpr (Energy) {
        d_normal += o.d_normal[q];
        d_tangential += o.d_tangential[q];
      }
      if constexpr (Rolling) {
        mr[k] = o.mr_spring[q];
        if constexpr (Energy) d_rolling += o.d_rolling[q];
      }
      k_max = std::max(k_max, o.k_max[q]);
      overlap_max = std::max(overlap_max, o.delta[q] * inv_r_min[k]);
      fn_sum += o.fn[q];
    }
    contacts += n;
    e0 = e1;
  }
  fx[i] += fxi;
  fy[i] += fyi;
  tq[i] += tqi;
  s.k_max = std::max(s.k_max, k_max);
  s.overlap_max = std::max(s.overlap_max, overlap_max);
  s.pair_contacts += contacts;
  s.fn_sum += fn_sum;
  if constexpr (Energy) {
    s.d_normal += d_normal;
    s.d_tangential += d_tangential;
    s.d_rolling += d_rolling;
  }
}

template <bool Rolling, bool Energy, bool Frictional>
void World::wall_forces(int t) {
  ThreadScratch& s = scratch_[static_cast<std::size_t>(t)];
  Particles& p = particles_;
  double* const fx = p.fx.data();  // wall contacts load the thread's own rows only
  double* const fy = p.fy.data();
  double* const tq = p.torque.data();
  const std::vector<WallFeature>& features = walls_.features();
  const std::vector<WallBody>& bodies = walls_.bodies();
  ContactList& list = wall_pairs_;
  const ContactCoefficients c = wall_coef_;
  const double dt = dt_;
  wall_block::Buffer& o = s.wall_touch;
  o.px.resize(bodies.size());
  o.py.resize(bodies.size());
  o.vx.resize(bodies.size());
  o.vy.resize(bodies.size());
  o.omega.resize(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    o.px[b] = bodies[b].position.x;
    o.py[b] = bodies[b].position.y;
    o.vx[b] = bodies[b].velocity.x;
    o.vy[b] = bodies[b].velocity.y;
    o.omega[b] = bodies[b].omega;
  }
  std::uint32_t n = 0;  // owned contacts so far

  const std::uint32_t w_end = wall_row_begin_[static_cast<std::size_t>(t) + 1];
  for (std::uint32_t w = wall_row_begin_[static_cast<std::size_t>(t)]; w < w_end; ++w) {
    const std::uint32_t i = wall_rows_[w];
    const std::uint32_t k0 = list.start[i], k1 = list.start[i + 1];
    const double xi = p.x[i], yi = p.y[i], ri = p.radius[i];
    // Pass 1: which features own a contact with this disk now.
    s.geometry.resize(k1 - k0);
    for (std::uint32_t k = k0; k < k1; ++k) {
      const FeatureContact g =
          closest_on_feature(features, static_cast<std::int32_t>(list.other[k]), xi, yi);
      s.geometry[k - k0] = {g.owns && g.dx * g.dx + g.dy * g.dy < ri * ri, g.dx, g.dy};
    }
    // Pass 2: a disk rolling over a tooth tip passes its contact from a face to the vertex and on
    // to the next face within one step: carry the spring over instead of starting from zero.
    for (std::uint32_t k = k0; k < k1; ++k) {
      if (!s.geometry[k - k0].owns || list.touching[k]) continue;
      const WallFeature& f = features[list.other[k]];
      for (std::uint32_t q = k0; q < k1; ++q) {
        if (q == k || s.geometry[q - k0].owns || !list.touching[q]) continue;
        const auto fq = static_cast<std::int32_t>(list.other[q]);
        if (f.adj[0] != fq && f.adj[1] != fq) continue;
        list.ft[k] = list.ft[q];
        if constexpr (Rolling) list.mr[k] = list.mr[q];
        list.touching[q] = 0;
        list.ft[q] = 0.0;
        break;
      }
    }
    // Pass 3a: the owned entries to the contact buffer, in row order.
    for (std::uint32_t k = k0; k < k1; ++k) {
      const FeatureContact& g = s.geometry[k - k0];
      if (!g.owns) {
        list.touching[k] = 0;
        list.ft[k] = 0.0;
        if constexpr (Rolling) list.mr[k] = 0.0;
        continue;
      }
      list.touching[k] = 1;
      o.entry[n] = k;
      o.row[n] = i;
      o.body[n] = static_cast<std::uint32_t>(features[list.other[k]].body);
      o.dx[n] = g.dx;
      o.dy[n] = g.dy;
      ++n;
    }
  }
  // Pass 3b: frame and law per contact, independent iterations, vectorised like the pair law;
  // pass 3c: the sums into the disks and the bodies in row order, as one loop would take them.
  const DiskArrays disks = p.arrays();
  simd::at_simd_level(simd_, [&] {
    wall_block::wall_law<Rolling, Energy, Frictional>(c, dt, n, disks, list.ft.data(),
                                                      list.mr.data(), o);
  });
  for (std::uint32_t q = 0; q < n; ++q) {
    const std::uint32_t i = o.row[q], k = o.entry[q];
    fx[i] += o.fx[q];
    fy[i] += o.fy[q];
    tq[i] += o.torque[q];
    ThreadScratch::BodyLoad& load = s.body[o.body[q]];
    load.fx -= o.fx[q];
    load.fy -= o.fy[q];
    load.moment += o.moment[q];
    load.stiffness += o.kn[q];
    load.damping += o.cn[q];
    ++load.contacts;
    s.k_max = std::max(s.k_max, o.k_max[q]);
    s.overlap_max = std::max(s.overlap_max, o.overlap[q]);
    s.fn_sum += o.fn[q];
    list.ft[k] = o.ft[q];
    if constexpr (Rolling) list.mr[k] = o.mr[q];
    if constexpr (Energy) {
      s.d_normal += o.d_normal[q];
      s.d_tangential += o.d_tangential[q];
      if constexpr (Rolling) s.d_rolling += o.d_rolling[q];
    }
  }
  s.wall_contacts += n;
}

void World::gather_spills(int t) {
  // The earlier threads' spilled shares for this thread's rows, in thread order (deterministic),
  // cleared for the next step; p.fx then holds the whole contact force of the step.
  Particles& p = particles_;
  const std::uint32_t begin = row_begin_[static_cast<std::size_t>(t)],
                      end = row_begin_[static_cast<std::size_t>(t) + 1];
  for (std::size_t u = 0; u < static_cast<std::size_t>(t); ++u) {
    ThreadScratch& o = scratch_[u];
    for (std::uint32_t i = begin; i < std::min(end, o.spill_end); ++i) {
      p.fx[i] += o.fx[i];
      p.fy[i] += o.fy[i];
      p.torque[i] += o.torque[i];
      o.fx[i] = o.fy[i] = o.torque[i] = 0.0;
    }
  }
}

void World::integrate(int t) {
  gather_spills(t);
  Particles& p = particles_;
  const bool applied = p.has_applied_loads, damped = config_.local_damping > 0.0;
  if (applied) {
    if (damped)
      integrate_rows<true, true>(t);
    else
      integrate_rows<true, false>(t);
  } else if (damped) {
    integrate_rows<false, true>(t);
  } else {
    integrate_rows<false, false>(t);
  }
}

template <bool Applied, bool Damped>
void World::integrate_rows(int t) {
  ThreadScratch& s = scratch_[static_cast<std::size_t>(t)];
  Particles& p = particles_;
  const integrate::Arrays a{p.x.data(),          p.y.data(),          p.theta.data(),
                            p.vx.data(),         p.vy.data(),         p.omega.data(),
                            p.fx.data(),         p.fy.data(),         p.torque.data(),
                            p.applied_fx.data(), p.applied_fy.data(), p.applied_torque.data(),
                            p.mass.data(),       p.inv_mass.data(),   p.inv_inertia.data(),
                            p.radius.data(),     x_built_.data(),     y_built_.data()};
  integrate::Sums sums;
  simd::at_simd_level(simd_, [&] {
    sums = integrate::rows<Applied, Damped>(a, row_begin_[static_cast<std::size_t>(t)],
                                            row_begin_[static_cast<std::size_t>(t) + 1], dt_,
                                            config_.local_damping, config_.gravity);
  });
  s.kinetic = sums.kinetic;
  s.speed2_max = sums.speed2_max;
  s.drift2_max = sums.drift2_max;
}

double World::kinetic_energy() const {
  const Particles& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.inv_mass[i] == 0.0) continue;  // fixed particles do not move
    const double r = p.radius[i];
    e += 0.5 * p.mass[i] *
         (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + 0.5 * r * r * p.omega[i] * p.omega[i]);
  }
  return e;
}

double World::elastic_energy() const {
  // Hertz: U = (8/15) E* sqrt(R*) delta^(5/2) = (2/5) fn_el delta; Mindlin spring s^2 / (2 kt);
  // rolling spring m^2 / (2 kr), kr = kt R*^2 (MODEL.md §3.4, §8).
  if (stale_) return 0.0;
  const Particles& p = particles_;
  double e = 0.0;
  auto add = [&](const ContactCoefficients& c, double r_star, double delta, double s, double m) {
    const double a = std::sqrt(r_star * delta), kn = c.kn_coef * a, kt = c.kt_coef * a;
    e += 0.4 * (2.0 / 3.0) * kn * delta * delta + s * s / (2.0 * kt);
    if (rolling_) e += m * m / (2.0 * kt * r_star * r_star);
  };
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
      const std::uint32_t j = pairs_.other[k];
      const double rs = p.radius[i] + p.radius[j];
      const double d = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
      if (d >= rs) continue;
      add(pair_coef_, p.radius[i] * p.radius[j] / rs, rs - d, pairs_.ft[k],
          rolling_ ? pairs_.mr[k] : 0.0);
    }
  const std::vector<WallFeature>& features = walls_.features();
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = wall_pairs_.start[i]; k < wall_pairs_.start[i + 1]; ++k) {
      const FeatureContact g = closest_on_feature(
          features, static_cast<std::int32_t>(wall_pairs_.other[k]), p.x[i], p.y[i]);
      const double ri = p.radius[i], dist = std::hypot(g.dx, g.dy);
      if (!g.owns || dist >= ri) continue;
      add(wall_coef_, ri, ri - dist, wall_pairs_.touching[k] ? wall_pairs_.ft[k] : 0.0,
          rolling_ && wall_pairs_.touching[k] ? wall_pairs_.mr[k] : 0.0);
    }
  return e;
}

}  // namespace shearbox
