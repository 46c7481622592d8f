// Stage 2 of the step (engine/world.hpp): the contact forces, per thread over its block of
// particle rows: particle pairs, then particle-wall features, each a Hertz-Mindlin pipeline
// (contact_law.hpp) of plain passes over contiguous arrays.
#include <algorithm>
#include <cmath>
#include <vector>

#include "contact_law.hpp"
#include "pair_block.hpp"
#include "simd_dispatch.hpp"
#include "wall_block.hpp"
#include "wall_contact.hpp"
#include "world.hpp"
#include "world_scratch.hpp"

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

// The constants and springs of the n touching entries of a block to the block buffer (pass 1 of
// World::pair_forces), in a loop of their own: inside the loop that finds them the extra arrays
// would not fit in the registers. `o` is the caller's restrict buffer; qualified restrict here as
// well, GCC compiles the caller's pass 1 with other (and more) instructions than inline.
template <bool Rolling, bool Energy>
[[gnu::always_inline]] inline void gather_constants(
    std::uint32_t n, const double* const r_star, const double* const m_star, const double* const ft,
    const double* const roll_damp, const double* const mr, const double* const inv_r_star2,
    pair_block::Buffer& o) {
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
}

}  // namespace

void World::contact_forces(int t) {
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
  std::fill(contacts_now_.begin() + begin, contacts_now_.begin() + end, 0.0);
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

// The pair pass of thread t over its rows' entries. The entries go in blocks of passes over the
// block buffer. The law needs three dependent square roots and a division per contact, and in one
// long scalar loop their latencies serialise the contacts; split into passes whose iterations are
// independent, the roots (pass 2) and the law (pass 3a) are vectorised, and only the sums stay
// scalar (3b). A block is kBlock entries whatever rows they belong to: a row may continue in the
// next block, and the sums' running row (i, fxi, fyi, tqi) carries over, so the results do not
// depend on it. Pass 1's row: the entries [start[row], row_next) are its, xi, yi, ri its centre
// and radius. Partners beyond the thread's rows get their shares in the spill buffer
// (World::contact_forces). The block buffer is restrict: it never overlaps the particles' or the
// list's arrays.
template <bool Rolling, bool Energy, bool Frictional>
void World::pair_forces(int t) {
  ThreadScratch& s = scratch_[static_cast<std::size_t>(t)];
  Particles& p = particles_;
  double* const fx = p.fx.data();
  double* const fy = p.fy.data();
  double* const tq = p.torque.data();
  const std::uint32_t own_end = row_begin_[static_cast<std::size_t>(t) + 1];
  double* const spill_fx = s.fx.data();
  double* const spill_fy = s.fy.data();
  double* const spill_tq = s.torque.data();
  double* const count = contacts_now_.data();
  double* const spill_count = s.spill_contacts.data();
  const double* const x = p.x.data();
  const double* const y = p.y.data();
  const double* const r = p.radius.data();
  const DiskArrays bodies = disk_arrays();
  const std::uint32_t* const start = pairs_.start.data();
  const std::uint32_t* const other = pairs_.other.data();
  const double* const r_star = pair_r_star_.data();
  const double* const m_star = pair_m_star_.data();
  const double* const inv_r_min = pair_inv_r_min_.data();
  const double* const roll_damp = pair_roll_damp_.data();
  const double* const inv_r_star2 = pair_inv_r_star2_.data();
  double* const ft = pairs_.ft.data();
  double* const mr = pairs_.mr.data();
  pair_block::Buffer& __restrict o = *s.touch;
  const ContactCoefficients c = pair_coef_;
  const double dt = dt_;
  double k_max = 0.0, overlap_max = 0.0, fn_sum = 0.0;
  double d_normal = 0.0, d_tangential = 0.0, d_rolling = 0.0;
  std::int64_t contacts = 0;

  const std::uint32_t row_end = row_begin_[static_cast<std::size_t>(t) + 1];
  if (row_begin_[static_cast<std::size_t>(t)] == row_end) return;  // a thread may have no rows
  std::uint32_t row = row_begin_[static_cast<std::size_t>(t)];
  std::uint32_t row_next = start[row + 1];
  double xi = x[row], yi = y[row], ri = r[row];
  std::uint32_t i = row;  // the sums' running row
  double fxi = 0.0, fyi = 0.0, tqi = 0.0, ni = 0.0;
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
    // The touching entries' constants and springs, in a loop of their own.
    gather_constants<Rolling, Energy>(n, r_star, m_star, ft, roll_damp, mr, inv_r_star2, o);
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
        count[i] += ni;
        fxi = fyi = tqi = ni = 0.0;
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
      ni += 1.0;
      (own ? count : spill_count)[j] += 1.0;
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
  count[i] += ni;
  s.add_pair_sums<Energy>(k_max, overlap_max, contacts, fn_sum, d_normal, d_tangential, d_rolling);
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
  const DiskArrays disks = disk_arrays();
  simd::at_simd_level(simd_, [&] {
    wall_block::wall_law<Rolling, Energy, Frictional>(c, dt, n, disks, list.ft.data(),
                                                      list.mr.data(), o);
  });
  for (std::uint32_t q = 0; q < n; ++q) {
    const std::uint32_t i = o.row[q], k = o.entry[q];
    fx[i] += o.fx[q];
    fy[i] += o.fy[q];
    tq[i] += o.torque[q];
    contacts_now_[i] += 1.0;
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
  // The spilled shares for the rows thread t integrates, each row's in thread order
  // (deterministic: the same order whichever thread adds them), cleared for the next step; p.fx
  // then holds the whole contact force of the step. Thread u spills into [its own end, spill_end).
  Particles& p = particles_;
  const std::uint32_t begin = integrate_begin_[static_cast<std::size_t>(t)],
                      end = integrate_begin_[static_cast<std::size_t>(t) + 1];
  for (std::size_t u = 0; u + 1 < row_begin_.size(); ++u) {
    ThreadScratch& o = scratch_[u];
    const std::uint32_t from = std::max(begin, row_begin_[u + 1]), to = std::min(end, o.spill_end);
    for (std::uint32_t i = from; i < to; ++i) {
      p.fx[i] += o.fx[i];
      p.fy[i] += o.fy[i];
      p.torque[i] += o.torque[i];
      contacts_now_[i] += o.spill_contacts[i];
      o.fx[i] = o.fy[i] = o.torque[i] = o.spill_contacts[i] = 0.0;
    }
  }
}

}  // namespace shearbox
