// The contact law over the touching pairs of one block of kBlock pair-list entries (pass 3a of
// World::pair_forces; a row may continue in the next block): per contact, from the gathered
// positions and velocities and the block's contact buffers, the force, torques, rolling moment,
// updated spring histories and energy terms, each into a contiguous array. Nothing is
// accumulated here: the caller adds the results to the bodies in row order afterwards (pass 3b),
// so the iterations are independent and the loop is vectorised; the sums are taken in the order
// one scalar loop would take them.
#pragma once

#include <algorithm>
#include <cstdint>

#include "contact_law.hpp"
#include "particles.hpp"

namespace shearbox::pair_block {

// Contacts per block: the block's buffers stay in L1 (docs/BENCHMARKS.md).
inline constexpr std::uint32_t kBlock = 160;
// Array lengths in the buffer: kBlock rounded up to whole cache lines, plus a line so that the
// arrays do not start a multiple of 4 KiB apart (they would share L1 sets).
inline constexpr std::uint32_t kStride = 168;       // doubles: 1 344 bytes, 21 lines
inline constexpr std::uint32_t kStrideIndex = 176;  // 32-bit indices: 704 bytes, 11 lines

// The block's contact buffers, indexed by contact (0..n), as one object: every array lies at a
// fixed offset from one address, so the passes over them hold one pointer, not twenty (with
// twenty the scalar passes spill them and reload one from the stack per array per contact).
struct alignas(64) Buffer {
  // The list entry, row (first disk) and other disk of each touching contact.
  std::uint32_t entry[kStrideIndex];
  std::uint32_t row[kStrideIndex];
  std::uint32_t other[kStrideIndex];
  // In: squared distance, radius sum, m*, R*, and while rolling the rolling dashpot coefficient
  // over the damping scale and 1/R*^2. Pass 2 (World::pair_forces) turns the first three into
  // 1/d, a = sqrt(R* delta) and the damping scale sqrt(m* a), and fills the overlap.
  double inv_d[kStride];
  double a[kStride];
  double damp[kStride];
  double r_star[kStride];
  double delta[kStride];
  double roll_damp[kStride];
  double inv_r_star2[kStride];
  // In and out: the tangential and rolling springs.
  double ft_spring[kStride];
  double mr_spring[kStride];
  // Out: force on the row's disk (the other gets the opposite), the torques on the row's disk
  // and the other (a_i ft + M_roll and a_j ft - M_roll), fn, max(kn, kt), and the step's
  // dissipation.
  double fx[kStride];
  double fy[kStride];
  double torque_i[kStride];
  double torque_j[kStride];
  double fn[kStride];
  double k_max[kStride];
  double d_normal[kStride];
  double d_tangential[kStride];
  double d_rolling[kStride];
};

template <bool Rolling, bool Energy, bool Frictional>
[[gnu::always_inline]] inline void contact_law(const ContactCoefficients& coefficients, double dt,
                                               std::uint32_t n, const DiskArrays& b, Buffer& o) {
  // A copy: through the reference its fields would be reloaded after every store of a double
  // (they might alias), and the loop would not be if-converted, so not vectorised.
  const ContactCoefficients c = coefficients;
  const double half_inv_kt_coef = 0.5 / c.kt_coef;  // 1 / (2 kt) = this / sqrt(R* delta)
  // The buffers and the body arrays never overlap, and each iteration writes only its own
  // contact's entries.
#pragma GCC ivdep
  for (std::uint32_t q = 0; q < n; ++q) {
    const std::uint32_t i = o.row[q], j = o.other[q];
    const double dx = b.x[j] - b.x[i], dy = b.y[j] - b.y[i];
    const double inv_d = o.inv_d[q], delta = o.delta[q];
    const double nx = dx * inv_d, ny = dy * inv_d;
    // Contact point mid-way through the overlap: lever arms r - delta/2.
    const double ai = b.radius[i] - 0.5 * delta, aj = b.radius[j] - 0.5 * delta;
    const double dvx = b.vx[j] - b.vx[i], dvy = b.vy[j] - b.vy[i];
    const double wi = b.omega[i], wj = b.omega[j];
    ContactKinematics kin;
    kin.delta = delta;
    kin.r_star = o.r_star[q];
    kin.m_star = 0.0;  // not read: the damping scale comes in as o.damp
    kin.vn = dvx * nx + dvy * ny;
    kin.vt = -dvx * ny + dvy * nx - (wi * ai + wj * aj);
    const double s_old = o.ft_spring[q];
    double s = s_old;
    // The rotation sides only while rolling: the normal and tangential weights need the
    // translation sides alone.
    const DashpotWeights w =
        dashpot_weights(dt, {b.dashpot_translation[i], Rolling ? b.dashpot_rotation[i] : 0.0},
                        {b.dashpot_translation[j], Rolling ? b.dashpot_rotation[j] : 0.0});
    const ContactForce f = hertz_mindlin_at<Frictional>(c, kin, o.a[q], o.damp[q], dt, w, s);
    o.ft_spring[q] = s;
    // Force on i: -fn n + ft t, with t = (-ny, nx); j gets the opposite. Both torques are
    // a * ft (lever arm a n on i and -a n on j, force +-ft t).
    o.fx[q] = -f.fn * nx - f.ft * ny;
    o.fy[q] = -f.fn * ny + f.ft * nx;
    o.fn[q] = f.fn;
    o.k_max[q] = std::max(f.kn, f.kt);
    [[maybe_unused]] double inv_2kt = 0.0;  // 1 / (2 kt), for the energy accounts
    if constexpr (Energy) {
      inv_2kt = half_inv_kt_coef / o.a[q];
      o.d_normal[q] = normal_dissipation((2.0 / 3.0) * f.kn * delta, f.fn, kin.vn, dt);
      o.d_tangential[q] = tangential_dissipation_inv(f.ft, kin.vt, s_old, s, inv_2kt, dt);
    }
    if constexpr (Rolling) {
      const double m_old = o.mr_spring[q];
      double m = m_old;
      const double c_r = implicit_dashpot(o.roll_damp[q] * o.damp[q], w.rolling);
      const double mroll = rolling_moment_with(c, kin.r_star, f.kt, f.fn, c_r, wi - wj, dt, m);
      o.mr_spring[q] = m;
      // The rolling moment goes into the torques here rather than as a second sum per disk
      // in pass 3b: one dependent addition fewer per contact on each disk's running torque.
      o.torque_i[q] = ai * f.ft + mroll;
      o.torque_j[q] = aj * f.ft - mroll;
      if constexpr (Energy)
        o.d_rolling[q] =
            rolling_dissipation_inv(mroll, wi - wj, m_old, m, inv_2kt * o.inv_r_star2[q], dt);
    } else {
      o.torque_i[q] = ai * f.ft;
      o.torque_j[q] = aj * f.ft;
    }
  }
}

}  // namespace shearbox::pair_block
