// Stage 1 of the step, the broad phase (engine/world.hpp): the Verlet lists rebuilt when anything
// moved more than the skin allows, and what is derived from the lists at each build.
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact_law.hpp"
#include "simd_dispatch.hpp"
#include "world.hpp"
#include "world_scratch.hpp"

namespace shearbox {

namespace {

// The per-entry constants of the pair law (World::pair_constants) over the flat entries, each
// entry's first disk given in `row`. Independent iterations over contiguous arrays, so the loop
// is vectorised like the force passes; divisions and roots are correctly rounded in every lane,
// so the constants are the same bits at every SIMD level and as the scalar loop gave them.
struct PairConstants {
  const std::uint32_t *row, *other;
  const double *radius, *mass;
  double *r_star, *m_star, *inv_r_min, *roll_damp, *inv_r_star2;
};
template <bool Rolling>
[[gnu::always_inline]] inline void pair_constants_pass(std::size_t entries, const PairConstants& a,
                                                       double rolling_damping_coef,
                                                       double kt_coef) {
  const std::uint32_t* __restrict const row = a.row;
  const std::uint32_t* __restrict const other = a.other;
  const double* __restrict const radius = a.radius;
  const double* __restrict const mass = a.mass;
  double* __restrict const r_star = a.r_star;
  double* __restrict const m_star = a.m_star;
  double* __restrict const inv_r_min = a.inv_r_min;
  double* __restrict const roll_damp = a.roll_damp;
  double* __restrict const inv_r_star2 = a.inv_r_star2;
#pragma omp simd
  for (std::size_t k = 0; k < entries; ++k) {
    const std::uint32_t i = row[k], j = other[k];
    const double ri = radius[i], rj = radius[j], mi = mass[i], mj = mass[j];
    const double rs = ri * rj / (ri + rj), ms = mi * mj / (mi + mj);
    r_star[k] = rs;
    m_star[k] = ms;
    inv_r_min[k] = 1.0 / std::min(ri, rj);
    // I_r: disks rolling about their contact point, I + m r^2 = 1.5 m r^2 (Ai et al. 2011).
    if constexpr (Rolling) {
      const double i_roll = 1.0 / (1.0 / (1.5 * mi * ri * ri) + 1.0 / (1.5 * mj * rj * rj));
      // c_r = 2 eta_r sqrt(I_r k_r), k_r = kt_coef sqrt(R* delta) R*^2, in terms of the pass's
      // damping scale sqrt(m* sqrt(R* delta)): c_r = this * that.
      roll_damp[k] = rolling_damping_coef * rs * std::sqrt(i_roll * kt_coef / ms);
      inv_r_star2[k] = 1.0 / (rs * rs);
    }
  }
}

}  // namespace

void World::broad_phase() {
  if (stale_ || 4.0 * max_drift2_ > skin_ * skin_ || std::sqrt(max_drift2_) + wall_moved_ > skin_)
    prepare();
  walls_.update_features();
}

void World::prepare() {
  Particles& p = particles_;
  if (skin_ == 0.0) {
    double r_sum = 0.0;
    for (const double r : p.radius) r_sum += r;
    skin_ = config_.skin > 0.0 ? config_.skin : 0.2 * r_sum / static_cast<double>(p.size());
  }
  walls_.update_features();
  search_.build(p, walls_, skin_, config_.domain_lo, config_.domain_hi, rolling_, steps_, *team_,
                pairs_, wall_pairs_);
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
  pair_constants();
  contacts_now_.resize(n);
  dashpot_translation_.resize(n);
  dashpot_rotation_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const DashpotSide s = dashpot_side(p.contacts[i], p.inv_mass[i], p.inv_inertia[i]);
    dashpot_translation_[i] = s.translation;
    dashpot_rotation_[i] = s.rotation;
  }

  // The rows split evenly between the threads: n / threads consecutive rows each. The particles
  // are in space order (engine/packing.cpp), so each block is a band of the specimen with about
  // as many contacts as the others. The split depends on the particle count alone, not on the
  // lists: the rows near it add their shares in another order than one thread would (the spill
  // buffers), so a split that followed the list entries made the skin and the moments of the
  // list builds change the last bits of a two-thread run. Now they change nothing at any thread
  // count (docs/NUMERICS.md §5, §6).
  const auto threads = static_cast<std::size_t>(team_->size());
  row_begin_.resize(threads + 1);
  for (std::size_t t = 0; t <= threads; ++t)
    row_begin_[t] = static_cast<std::uint32_t>(n * t / threads);
  wall_rows_.clear();
  for (std::uint32_t i = 0; i < n; ++i)
    if (wall_pairs_.start[i + 1] > wall_pairs_.start[i]) wall_rows_.push_back(i);
  wall_row_begin_.resize(row_begin_.size());
  for (std::size_t t = 0; t < row_begin_.size(); ++t)
    wall_row_begin_[t] = static_cast<std::uint32_t>(
        std::lower_bound(wall_rows_.begin(), wall_rows_.end(), row_begin_[t]) - wall_rows_.begin());
  for (std::size_t t = 0; t < scratch_.size(); ++t) {
    ThreadScratch& s = scratch_[t];
    // The spill buffer (World::contact_forces) and how far into later threads' rows it reaches.
    const std::uint32_t own_end = row_begin_[t + 1];
    s.spill_end = own_end;
    for (std::uint32_t k = pairs_.start[row_begin_[t]]; k < pairs_.start[own_end]; ++k)
      s.spill_end = std::max(s.spill_end, pairs_.other[k] + 1);
    // Only [own_end, spill_end) is ever written, and gather_spills clears what it adds, so the
    // buffers are zero elsewhere: resized, and that range cleared, not all n rewritten at every
    // build (a serial pass of 4 n doubles).
    const bool spills = s.spill_end > own_end;
    for (std::vector<double>* v : {&s.fx, &s.fy, &s.torque, &s.spill_contacts}) {
      v->resize(spills ? n : 0, 0.0);
      if (spills) std::fill(v->begin() + own_end, v->begin() + s.spill_end, 0.0);
    }
    s.body.assign(walls_.bodies().size(), {});
    s.wall_touch.resize(wall_pairs_.start[own_end] - wall_pairs_.start[row_begin_[t]]);
  }
  integrate_ranges();
  if (dt_ == 0.0)
    dt_ = config_.time_step.fixed > 0.0 ? config_.time_step.fixed
                                        : config_.time_step.safety * critical_time_step();
  stale_ = false;
}

// The integration pass's split. Its results do not depend on it: a row's force is its owner's
// sum plus the spilled shares in thread order (gather_spills), whichever thread adds them. The
// spill buffer's lines are in the cache of the thread that wrote them; gathered by the thread
// after the split, they crossed cores there, and that thread integrated ~5 us longer per step at
// 10 000 disks while the other waited. So the thread that spills also gathers and integrates
// the rows it spilled into: 1.04x at two threads (docs/NUMERICS.md §6).
void World::integrate_ranges() {
  integrate_begin_ = row_begin_;
  for (std::size_t t = 1; t + 1 < row_begin_.size(); ++t)
    integrate_begin_[t] = std::min(scratch_[t - 1].spill_end, row_begin_[t + 1]);
}

// Per-entry constants of the pair law, fixed between builds (radii and masses change only
// through invalidate()): they take three divisions per contact out of the force pass, whose
// divider unit (shared by sqrt and div) is its bottleneck. Serial between the team's passes at
// each build, so vectorised (docs/NUMERICS.md §9).
void World::pair_constants() {
  const Particles& p = particles_;
  const std::size_t entries = pairs_.entries();
  pair_row_.resize(entries);
  std::uint32_t* const row = pair_row_.data();
  for (std::uint32_t i = 0; i < p.size(); ++i)  // rows of ~2 entries: a plain loop, not fill()
    for (std::uint32_t k = pairs_.start[i], end = pairs_.start[i + 1]; k < end; ++k) row[k] = i;
  pair_r_star_.resize(entries);
  pair_m_star_.resize(entries);
  pair_inv_r_min_.resize(entries);
  pair_roll_damp_.resize(rolling_ ? entries : 0);
  pair_inv_r_star2_.resize(rolling_ ? entries : 0);
  const PairConstants a{pair_row_.data(),       pairs_.other.data(),    p.radius.data(),
                        p.mass.data(),          pair_r_star_.data(),    pair_m_star_.data(),
                        pair_inv_r_min_.data(), pair_roll_damp_.data(), pair_inv_r_star2_.data()};
  const double roll = pair_coef_.rolling_damping_coef, kt = pair_coef_.kt_coef;
  simd::at_simd_level(simd_, [&] {
    if (rolling_)
      pair_constants_pass<true>(entries, a, roll, kt);
    else
      pair_constants_pass<false>(entries, a, roll, kt);
  });
}

DiskArrays World::disk_arrays() const {
  DiskArrays d = particles_.arrays();
  d.dashpot_translation = dashpot_translation_.data();
  d.dashpot_rotation = dashpot_rotation_.data();
  return d;
}

}  // namespace shearbox
