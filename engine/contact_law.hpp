// The contact force law as small stateless functions, read as a pipeline (after LAMMPS GRANULAR):
// Hertz normal -> normal dashpot -> no-tension clamp -> Mindlin tangential spring + dashpot ->
// Coulomb limit -> rolling spring + dashpot -> rolling limit. MODEL.md §3.1-§3.4.
#pragma once

#include <algorithm>
#include <cmath>

#include "material.hpp"

namespace shearbox {

// Kinematics of one contact in its own frame: n from the first body to the second, t = perp(n).
struct ContactKinematics {
  double delta;   // overlap (m), > 0
  double r_star;  // effective radius R* (m)
  double m_star;  // effective mass m* (kg)
  double vn;      // normal relative velocity of the second body w.r.t. the first, > 0 separating
  double vt;      // tangential relative velocity at the contact point, along t
};

struct ContactForce {
  double fn;  // normal force magnitude, >= 0 (repulsive)
  double ft;  // tangential force on the first body along t (the second body gets -ft)
  double kn;  // current normal tangent stiffness, for the time step and the platen servo
  double kt;  // current tangential stiffness, for the rolling spring
  double cn;  // normal dashpot coefficient as it acts (implicit_dashpot; N s/m), for servo gains
};

// Caps spring + dashpot at `limit` (Coulomb for forces, mu_r R* Fn for rolling moments). On
// slip the stored spring takes the capped total, so the dashpot acts inside the limit and a
// contact that stops slipping holds the limit (MODEL.md §3.3: the dashpot acts inside the
// Coulomb limit; the same rule for the rolling spring, Ai et al. 2011 model C).
// Written without branches (selects) so that a loop over contacts can be vectorised.
inline double cap_spring_dashpot(double& spring, double dashpot, double limit) {
  const double total = spring + dashpot;
  const bool slip = std::abs(total) > limit;
  // The elastic part alone never exceeds the limit either, even while the dashpot opposes it.
  const double held = std::copysign(std::min(std::abs(spring), limit), spring);
  spring = slip ? std::copysign(limit, total) : held;
  return slip ? spring : total;
}

// The dashpots, integrated over the step on split masses (docs/NUMERICS.md §1). Alone, a
// dashpot c on a mode of inverse mass w takes the relative velocity v to v e^(-g) over the step,
// g = c dt w, an impulse (1 - e^(-g)) v / w: the dashpot acts as c (1 - e^(-g)) / g. The engine
// takes e^(-g) as 1 / (1 + g + g^2/2 + g^3/6), which like e^(-g) lies in (0, 1) for every g
// (correctly rounded in every SIMD lane, unlike a vectorised exp): the velocity decays and never
// reverses, so the dashpot only takes kinetic energy, at any step. With w the mode's inverse
// mass after each disk's mass and inertia are shared out among its contacts ("mass splitting"),
// that holds for all contacts together, and the dashpots no longer limit the step. For g << 1
// the dashpot is c (1 - g/2 + ...): c itself while the step resolves the damping time.
// As c P(g) / Q(g), P = 1 + g/2 + g^2/6 and Q = 1 + g P.
inline double dashpot_numerator(double g) { return 1.0 + g * (0.5 + g * (1.0 / 6.0)); }
inline double implicit_dashpot(double c, double dt_w) {
  const double g = c * dt_w, p = dashpot_numerator(g);
  return c * p / (1.0 + g * p);
}

// dt times the split inverse masses of one contact's three dashpot modes (implicit_dashpot). A
// disk's share is 1 / n of its mass and inertia, n = max(1, its contacts at the last step);
// its rotational inertia is shared once more, half to the tangential and half to the rolling
// dashpots (both turn it). With s = n_i / m_i + n_j / m_j (0 for a wall's side):
//  - normal: s;
//  - tangential: n (1/m + a^2 / (I/2)) per disk, a <= r and I = m r^2 / 2: at most 5 s;
//  - rolling: n / (I/2) per disk, 2 (n_i / I_i + n_j / I_j).
// The guarantee holds while no disk more than doubles its contacts within one step (then each
// contact's update still does not reverse its relative motion on the shares).
struct DashpotWeights {
  double normal = 0.0;
  double tangential = 0.0;
  double rolling = 0.0;
};
inline double dashpot_share(double contacts) { return std::max(1.0, contacts); }
// One disk's side of the weights over dt: n / m and 2 n / I (World keeps them per disk).
struct DashpotSide {
  double translation, rotation;
};
inline DashpotSide dashpot_side(double contacts, double inv_mass, double inv_inertia) {
  const double n = dashpot_share(contacts);
  return {n * inv_mass, 2.0 * n * inv_inertia};
}
inline DashpotWeights dashpot_weights(double dt, DashpotSide a, DashpotSide b) {
  DashpotWeights w;
  w.normal = dt * (a.translation + b.translation);
  w.tangential = 5.0 * w.normal;
  w.rolling = dt * (a.rotation + b.rotation);
  return w;
}

// A contact's normal and tangential dashpots as they act (implicit_dashpot) with one division
// instead of two. Q >= 1, so the product stays far from overflow. (The rolling one keeps its own
// division: sharing it would make rolling resistance at mu_r -> 0 differ from rolling off in the
// last bit; and a division fewer per contact measured no faster, docs/BENCHMARKS.md "End to
// end".)
struct Dashpots {
  double normal, tangential;
};
inline Dashpots implicit_dashpots(double cn, double ct, const DashpotWeights& w) {
  const double gn = cn * w.normal, gt = ct * w.tangential;
  const double pn = dashpot_numerator(gn), pt = dashpot_numerator(gt);
  const double qn = 1.0 + gn * pn, qt = 1.0 + gt * pt;
  const double inv = 1.0 / (qn * qt);
  return {cn * pn * qt * inv, ct * pt * qn * inv};
}

// Hertz–Mindlin with viscous dashpots and Coulomb limit; updates the tangential history
// `ft_spring`. `a` = sqrt(R* delta) and `damp` = sqrt(m* a) are the two square roots of the law,
// passed in so that a caller can compute them for many contacts in one independent pass.
// Frictional = false (a friction coefficient of 0, e.g. the frictionless consolidation of the
// dense presets) keeps no tangential history: the Coulomb limit is 0, so the force is 0 whatever
// the spring would hold (MODEL.md §3.2).
template <bool Frictional = true>
inline ContactForce hertz_mindlin_at(const ContactCoefficients& c, const ContactKinematics& k,
                                     double a, double damp, double dt, const DashpotWeights& w,
                                     double& ft_spring) {
  const double kn = c.kn_coef * a;                  // kn = 2 E* sqrt(R* delta)
  const double kt = c.kt_coef * a;                  // kt = 8 G* sqrt(R* delta)
  const double fn_el = (2.0 / 3.0) * kn * k.delta;  // (4/3) E* sqrt(R*) delta^(3/2)
  // Normal: vn > 0 when separating, so the dashpot adds to the repulsion on approach. No tension.
  if constexpr (!Frictional) {
    const double cn = implicit_dashpot(c.cn_coef * damp, w.normal);
    ft_spring = 0.0;
    return {std::max(0.0, fn_el - cn * k.vn), 0.0, kn, kt, cn};
  }
  const Dashpots d = implicit_dashpots(c.cn_coef * damp, c.ct_coef * damp, w);
  const double cn = d.normal;
  const double fn = std::max(0.0, fn_el - cn * k.vn);
  // Tangential: incremental spring (a scalar along t rotates with the contact frame in 2D).
  ft_spring += kt * k.vt * dt;
  const double ft = cap_spring_dashpot(ft_spring, d.tangential * k.vt, c.friction * fn);
  return {fn, ft, kn, kt, cn};
}

template <bool Frictional = true>
inline ContactForce hertz_mindlin(const ContactCoefficients& c, const ContactKinematics& k,
                                  double dt, const DashpotWeights& w, double& ft_spring) {
  const double a = std::sqrt(k.r_star * k.delta);  // contact half-width, sqrt(R* delta)
  return hertz_mindlin_at<Frictional>(c, k, a, std::sqrt(k.m_star * a), dt, w, ft_spring);
}

// Rolling resistance, elastic–plastic spring–dashpot (Ai et al. 2011 model C), MODEL.md §3.4.
// w_rel = omega_first - omega_second; returns the moment on the first body (the second gets -M).
// kt is the tangential stiffness (k_r = kt R*^2); i_roll the equivalent rolling inertia I_r;
// c_r the rolling dashpot as it acts (implicit_dashpot).
inline double rolling_moment_with(const ContactCoefficients& c, double r_star, double kt, double fn,
                                  double c_r, double w_rel, double dt, double& mr_spring) {
  const double kr = kt * r_star * r_star;
  mr_spring -= kr * w_rel * dt;
  return cap_spring_dashpot(mr_spring, -c_r * w_rel, c.rolling_friction * r_star * fn);
}
// c_r = 2 eta_r sqrt(I_r k_r) is the rolling dashpot coefficient; rolling_moment_with takes it
// from a caller that has it in closed form (the pair pass: one square root fewer per contact).
// dt_w: the rolling weight (DashpotWeights::rolling).
inline double rolling_moment(const ContactCoefficients& c, double r_star, double kt, double fn,
                             double i_roll, double w_rel, double dt, double dt_w,
                             double& mr_spring) {
  const double c_r =
      implicit_dashpot(c.rolling_damping_coef * std::sqrt(i_roll * kt * r_star * r_star), dt_w);
  return rolling_moment_with(c, r_star, kt, fn, c_r, w_rel, dt, mr_spring);
}

// Energy bookkeeping of one contact over one step (docs/NUMERICS.md §8): the energy the contact
// took from the bodies minus the change of what its springs store (at this step's stiffness) is
// what it dissipated. Normal: the bodies lose -fn vn dt and the Hertz spring gains -fn_el vn dt,
// so the dashpot (or the no-tension clamp) took (fn_el - fn) vn dt.
inline double normal_dissipation(double fn_el, double fn, double vn, double dt) {
  return (fn_el - fn) * vn * dt;
}
// Tangential (dashpot and Coulomb slip): the bodies lose ft vt dt (force ft on the first body
// along t, vt the second's velocity relative to the first); the spring went from s_old to s_new.
inline double tangential_dissipation(double ft, double vt, double s_old, double s_new, double kt,
                                     double dt) {
  return ft * vt * dt - (s_new * s_new - s_old * s_old) / (2.0 * kt);
}
// The same with 1 / (2 kt) given.
inline double tangential_dissipation_inv(double ft, double vt, double s_old, double s_new,
                                         double inv_2kt, double dt) {
  return ft * vt * dt - (s_new * s_new - s_old * s_old) * inv_2kt;
}
// Rolling: moment m on the first body, w_rel = omega_first - omega_second; spring m_old -> m_new.
inline double rolling_dissipation(double m, double w_rel, double m_old, double m_new, double kr,
                                  double dt) {
  return -m * w_rel * dt - (m_new * m_new - m_old * m_old) / (2.0 * kr);
}
// The same with 1 / (2 kr) given.
inline double rolling_dissipation_inv(double m, double w_rel, double m_old, double m_new,
                                      double inv_2kr, double dt) {
  return -m * w_rel * dt - (m_new * m_new - m_old * m_old) * inv_2kr;
}

}  // namespace shearbox
