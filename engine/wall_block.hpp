// The wall law over one thread's owned wall contacts (pass 3b of World::wall_forces): per
// contact, from the gathered disk and wall-body state and the closest point found by the scalar
// passes, the contact frame, the force, torque, moment on the body, updated springs and energy
// terms, each into a contiguous array. Nothing is accumulated here: the caller adds the results
// to the disks and the bodies in row order afterwards (pass 3c), so the iterations are
// independent and the loop is vectorised, as the pair law is (engine/pair_block.hpp); the sums
// are taken in the order one scalar loop would take them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "contact_law.hpp"
#include "particles.hpp"
#include "wall_contact.hpp"

namespace shearbox::wall_block {

// The owned wall contacts of a thread's rows, in row order, and the wall bodies' state.
struct Buffer {
  // In: the list entry, the disk, its wall body, the closest point relative to the centre.
  std::vector<std::uint32_t> entry, row, body;
  std::vector<double> dx, dy;
  // Out: force on the disk, torque on it, moment on the body about its reference point, kn,
  // the normal dashpot coefficient, max(kn, kt), overlap over the radius, fn, the new springs,
  // and the step's dissipation.
  std::vector<double> fx, fy, torque, moment, kn, cn, k_max, overlap, fn, ft, mr, d_normal,
      d_tangential, d_rolling;
  // Per wall body, this step: reference point, velocity and spin.
  std::vector<double> px, py, vx, vy, omega;

  void resize(std::size_t contacts) {
    for (auto* v : {&entry, &row, &body}) v->resize(contacts);
    for (auto* v : {&dx, &dy, &fx, &fy, &torque, &moment, &kn, &cn, &k_max, &overlap, &fn, &ft, &mr,
                    &d_normal, &d_tangential, &d_rolling})
      v->resize(contacts);
  }
};

template <bool Rolling, bool Energy, bool Frictional>
[[gnu::always_inline]] inline void wall_law(const ContactCoefficients& coefficients, double dt,
                                            std::uint32_t n, const DiskArrays& d,
                                            const double* __restrict ft_list,
                                            const double* __restrict mr_list, Buffer& o) {
  // Copies and local pointers: read through references, the fields would be reloaded after
  // every store of a double, and the loop would not be vectorised.
  const ContactCoefficients c = coefficients;
  const std::uint32_t* __restrict const row = o.row.data();
  const std::uint32_t* __restrict const body = o.body.data();
  const std::uint32_t* __restrict const entry = o.entry.data();
  const double* __restrict const gdx = o.dx.data();
  const double* __restrict const gdy = o.dy.data();
  const double* __restrict const bpx = o.px.data();
  const double* __restrict const bpy = o.py.data();
  const double* __restrict const bvx = o.vx.data();
  const double* __restrict const bvy = o.vy.data();
  const double* __restrict const bw = o.omega.data();
  double* __restrict const out_fx = o.fx.data();
  double* __restrict const out_fy = o.fy.data();
  double* __restrict const out_torque = o.torque.data();
  double* __restrict const out_moment = o.moment.data();
  double* __restrict const out_kn = o.kn.data();
  double* __restrict const out_cn = o.cn.data();
  double* __restrict const out_k_max = o.k_max.data();
  double* __restrict const out_overlap = o.overlap.data();
  double* __restrict const out_fn = o.fn.data();
  double* __restrict const out_ft = o.ft.data();
  double* __restrict const out_mr = o.mr.data();
  double* __restrict const out_dn = o.d_normal.data();
  double* __restrict const out_dt = o.d_tangential.data();
  double* __restrict const out_dr = o.d_rolling.data();
#pragma GCC ivdep
  for (std::uint32_t q = 0; q < n; ++q) {
    const std::uint32_t i = row[q], b = body[q], k = entry[q];
    const double ri = d.radius[i], mi = d.mass[i], wi = d.omega[i];
    const WallContactFrame f =
        wall_contact_frame(bpx[b], bpy[b], bvx[b], bvy[b], bw[b], gdx[q], gdy[q], d.x[i], d.y[i],
                           d.vx[i], d.vy[i], wi, ri, mi);
    const double s_old = ft_list[k];
    double spring = s_old;
    // The wall's side is none: a wall body does not move under one contact's impulse.
    const DashpotWeights w = dashpot_weights(
        dt, {d.dashpot_translation[i], Rolling ? d.dashpot_rotation[i] : 0.0}, {0.0, 0.0});
    const ContactForce cf = hertz_mindlin<Frictional>(c, f.kin, dt, w, spring);
    if constexpr (Energy) {
      out_dn[q] = normal_dissipation((2.0 / 3.0) * cf.kn * f.delta, cf.fn, f.kin.vn, dt);
      out_dt[q] = tangential_dissipation(cf.ft, f.kin.vt, s_old, spring, cf.kt, dt);
    }
    const double fxk = -cf.fn * f.nx - cf.ft * f.ny, fyk = -cf.fn * f.ny + cf.ft * f.nx;
    double mroll = 0.0;
    if constexpr (Rolling) {
      const double m_old = mr_list[k];
      double m = m_old;
      mroll = rolling_moment(c, ri, cf.kt, cf.fn, 1.5 * mi * ri * ri, wi - bw[b], dt, w.rolling, m);
      out_mr[q] = m;
      if constexpr (Energy)
        out_dr[q] = rolling_dissipation(mroll, wi - bw[b], m_old, m, cf.kt * ri * ri, dt);
    }
    out_fx[q] = fxk;
    out_fy[q] = fyk;
    out_torque[q] = f.ai * cf.ft + mroll;
    out_moment[q] = -(f.rx * fyk - f.ry * fxk) - mroll;
    out_kn[q] = cf.kn;
    out_cn[q] = cf.cn;
    out_k_max[q] = std::max(cf.kn, cf.kt);
    out_overlap[q] = f.delta / ri;
    out_fn[q] = cf.fn;
    out_ft[q] = spring;
  }
}

}  // namespace shearbox::wall_block
