// Stage 1 of the step, the broad phase (engine/world.hpp): the Verlet lists rebuilt when anything
// moved more than the skin allows, and what is derived from the lists at each build.
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact_law.hpp"
#include "world.hpp"
#include "world_scratch.hpp"

namespace shearbox {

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

  contacts_now_.resize(n);
  dashpot_translation_.resize(n);
  dashpot_rotation_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const DashpotSide s = dashpot_side(p.contacts[i], p.inv_mass[i], p.inv_inertia[i]);
    dashpot_translation_[i] = s.translation;
    dashpot_rotation_[i] = s.rotation;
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
    // The spill buffer (World::contact_forces) and how far into later threads' rows it reaches.
    const std::uint32_t own_end = row_begin_[t + 1];
    s.spill_end = own_end;
    for (std::uint32_t k = pairs_.start[row_begin_[t]]; k < pairs_.start[own_end]; ++k)
      s.spill_end = std::max(s.spill_end, pairs_.other[k] + 1);
    const bool spills = s.spill_end > own_end;
    s.fx.assign(spills ? n : 0, 0.0);
    s.fy.assign(spills ? n : 0, 0.0);
    s.torque.assign(spills ? n : 0, 0.0);
    s.spill_contacts.assign(spills ? n : 0, 0.0);
    s.body.assign(walls_.bodies().size(), {});
    s.wall_touch.resize(wall_pairs_.start[own_end] - wall_pairs_.start[row_begin_[t]]);
  }
  if (dt_ == 0.0)
    dt_ = config_.time_step.fixed > 0.0 ? config_.time_step.fixed
                                        : config_.time_step.safety * critical_time_step();
  stale_ = false;
}

DiskArrays World::disk_arrays() const {
  DiskArrays d = particles_.arrays();
  d.dashpot_translation = dashpot_translation_.data();
  d.dashpot_rotation = dashpot_rotation_.data();
  return d;
}

}  // namespace shearbox
