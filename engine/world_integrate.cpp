// Stage 4 of the step (engine/world.hpp): the particles' and the wall bodies' motion over the step.
#include <algorithm>
#include <cmath>

#include "contact_law.hpp"
#include "simd_dispatch.hpp"
#include "world.hpp"
#include "world_scratch.hpp"

namespace shearbox {

namespace {

// The integration pass over rows [begin, end) (World::integrate_rows).
namespace integrate {
struct Arrays {
  double *x, *y, *theta, *vx, *vy, *omega, *contacts, *dashpot_translation, *dashpot_rotation;
  const double *fx, *fy, *torque, *applied_fx, *applied_fy, *applied_torque;
  const double *mass, *inv_mass, *inv_inertia, *radius, *x_built, *y_built, *contacts_now;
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
  double* __restrict const contacts = a.contacts;
  double* __restrict const dashpot_translation = a.dashpot_translation;
  double* __restrict const dashpot_rotation = a.dashpot_rotation;
  const double* __restrict const contacts_now = a.contacts_now;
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
    // The next step's dashpot shares (contact_law.hpp, dashpot_side).
    contacts[i] = contacts_now[i];
    const DashpotSide side = dashpot_side(contacts_now[i], inv_mass[i], inv_inertia[i]);
    dashpot_translation[i] = side.translation;
    dashpot_rotation[i] = side.rotation;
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
  integrate::Arrays a{};
  a.x = p.x.data();
  a.y = p.y.data();
  a.theta = p.theta.data();
  a.vx = p.vx.data();
  a.vy = p.vy.data();
  a.omega = p.omega.data();
  a.contacts = p.contacts.data();
  a.dashpot_translation = dashpot_translation_.data();
  a.dashpot_rotation = dashpot_rotation_.data();
  a.fx = p.fx.data();
  a.fy = p.fy.data();
  a.torque = p.torque.data();
  a.applied_fx = p.applied_fx.data();
  a.applied_fy = p.applied_fy.data();
  a.applied_torque = p.applied_torque.data();
  a.mass = p.mass.data();
  a.inv_mass = p.inv_mass.data();
  a.inv_inertia = p.inv_inertia.data();
  a.radius = p.radius.data();
  a.x_built = x_built_.data();
  a.y_built = y_built_.data();
  a.contacts_now = contacts_now_.data();
  integrate::Sums sums;
  simd::at_simd_level(simd_, [&] {
    sums = integrate::rows<Applied, Damped>(a, integrate_begin_[static_cast<std::size_t>(t)],
                                            integrate_begin_[static_cast<std::size_t>(t) + 1], dt_,
                                            config_.local_damping, config_.gravity);
  });
  s.kinetic = sums.kinetic;
  s.speed2_max = sums.speed2_max;
  s.drift2_max = sums.drift2_max;
}

void World::integrate_walls() { wall_moved_ += walls_.advance(dt_); }

}  // namespace shearbox
