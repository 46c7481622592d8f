// Coulomb friction and rolling resistance (MODEL.md §3.2-§3.4).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/contact_law.hpp"
#include "engine/random.hpp"
#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {
constexpr double kR = 0.5e-3;

WorldConfig box_config() { return small_world(); }

// Overlap at which the Hertz force against a wall equals f.
double wall_overlap_for(const World& w, double f) {
  const double e_star =
      youngs_modulus(w.material()) / (1.0 - w.material().poisson * w.material().poisson);
  return std::pow(f / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
}
}  // namespace

TEST_CASE("Coulomb: a pressed disk dragged along a wall carries exactly mu Fn once sliding") {
  for (double mu : {0.2, 0.5, 0.9}) {
    CAPTURE(mu);
    World w(box_config(), glass(mu, 0.3));
    WallBody floor = segment_wall({-0.04, 0.0}, {0.04, 0.0});
    floor.velocity = {2e-3, 0.0};  // the wall slides under the held disk
    w.walls().add(floor);
    const double f0 = 5.0;
    w.add_particle({0.0, kR - wall_overlap_for(w, f0)}, kR);
    w.particles().fix(0);
    bool slid = false;
    double ratio_before = 0.0;
    for (int s = 0; s < 4000; ++s) {
      w.step();
      const WallBody& b = w.walls().bodies()[0];
      const double fn = std::abs(b.force.y), ft = std::abs(b.force.x);
      REQUIRE(fn > 0.0);
      CHECK(ft <= mu * fn * (1.0 + 1e-12));
      if (ft >= mu * fn * (1.0 - 1e-12)) slid = true;
      if (slid) {
        CHECK(ft == doctest::Approx(mu * fn).epsilon(1e-12));
      } else {
        ratio_before = ft / fn;
      }
    }
    CHECK(slid);
    CHECK(ratio_before < mu);  // the spring built up before it slipped
    CHECK(std::abs(w.walls().bodies()[0].force.y) == doctest::Approx(f0).epsilon(1e-3));
  }
}

TEST_CASE("Coulomb: a disk dragged past a held disk carries exactly mu Fn once sliding") {
  const double mu = 0.5;
  World w(box_config(), glass(mu, 0.5));
  w.add_particle({0.0, 0.0}, kR);
  w.add_particle({2.0 * kR - 2e-6, 0.0}, kR);
  auto& p = w.particles();
  p.fix(0);
  p.fix(1);
  p.vy[1] = 1e-3;  // kinematic: moves tangentially at constant speed
  bool slid = false;
  for (int s = 0; s < 3000; ++s) {
    // Components in the contact frame of the step (the normal turns as the disk passes).
    const double dx = p.x[1] - p.x[0], dy = p.y[1] - p.y[0], d = std::hypot(dx, dy);
    w.step();
    const double fn = std::abs((p.fx[1] * dx + p.fy[1] * dy) / d);
    const double ft = std::abs((-p.fx[1] * dy + p.fy[1] * dx) / d);
    REQUIRE(w.contact_count() == 1);
    CHECK(ft <= mu * fn * (1.0 + 1e-12));
    if (ft >= mu * fn * (1.0 - 1e-9)) slid = true;
  }
  CHECK(slid);
  // Force on the moving disk opposes its motion; the other disk gets the reaction.
  CHECK(p.fy[1] < 0.0);
  CHECK(p.fy[0] == doctest::Approx(-p.fy[1]));
}

TEST_CASE("rolling law: the moment never exceeds mu_r R* Fn") {
  Material m = glass(0.5, 0.5);
  m.rolling_friction = 0.2;
  const ContactCoefficients c = pair_coefficients(m);
  Random rng(7);
  double spring = 0.0;
  int at_limit = 0;
  for (int s = 0; s < 20000; ++s) {
    const double fn = rng.uniform(0.0, 50.0), kt = rng.uniform(1e5, 1e7);
    const double w_rel = rng.uniform(-50.0, 50.0), r_star = 2.5e-4, i_roll = 1e-10;
    const double moment = rolling_moment(c, r_star, kt, fn, i_roll, w_rel, 1e-6, 0.0, spring);
    const double limit = m.rolling_friction * r_star * fn;
    REQUIRE(std::abs(moment) <= limit * (1.0 + 1e-14));
    REQUIRE(std::abs(spring) <= limit * (1.0 + 1e-14));
    if (std::abs(moment) >= limit * (1.0 - 1e-12)) ++at_limit;
  }
  CHECK(at_limit > 100);  // the cap was exercised, not just never reached
}

TEST_CASE(
    "rolling resistance in the engine: the moment on a spinning disk stays within mu_r r Fn") {
  // Frictionless wall: the only torque the wall exerts is the rolling moment.
  Material m = glass(0.0, 0.5);
  m.rolling_friction = 0.1;
  World w(box_config(), m);
  w.walls().add(segment_wall({-0.04, 0.0}, {0.04, 0.0}));
  const double f0 = 2.0;
  w.add_particle({0.0, kR - wall_overlap_for(w, f0)}, kR);
  auto& p = w.particles();
  p.enable_applied_loads();
  p.applied_fy[0] = -f0;
  const double limit = m.rolling_friction * kR * f0;
  p.applied_torque[0] = 1.5 * limit;  // more than the contact can resist: the disk spins up
  double largest = 0.0;
  for (int s = 0; s < 1500; ++s) {
    w.step();
    const double fn = std::abs(w.walls().bodies()[0].force.y);
    largest = std::max(largest, std::abs(p.torque[0]) / (m.rolling_friction * kR * fn));
    REQUIRE(std::abs(p.torque[0]) <= m.rolling_friction * kR * fn * (1.0 + 1e-12));
  }
  CHECK(largest == doctest::Approx(1.0).epsilon(1e-9));  // the limit is reached, and held
  CHECK(p.omega[0] > 0.0);                               // and the excess torque spins it up
}

TEST_CASE("rolling resistance: a rolling disk decelerates at mu_r g / 1.5, a free one does not") {
  const double g = 9.81, v0 = 0.01;
  auto roll = [&](double mu_r, double t_end) {
    Material m = glass(0.9, 0.5);
    m.rolling_friction = mu_r;
    WorldConfig c = box_config();
    c.gravity = {0.0, -g};
    World w(c, m);
    w.walls().add(segment_wall({-0.04, 0.0}, {0.04, 0.0}));
    w.add_particle({0.0, kR - wall_overlap_for(w, disk_mass(w, kR) * g)}, kR);
    auto& p = w.particles();
    p.vx[0] = v0;
    p.omega[0] = -v0 / kR;                         // rolling without slip to the right
    std::vector<std::pair<double, double>> trace;  // (time, vx)
    while (w.time() < t_end) {
      w.step();
      trace.emplace_back(w.time(), p.vx[0]);
    }
    return trace;
  };
  // Rolling: a = M / (r (m + I / r^2)) with M = mu_r r m g and I = m r^2 / 2: a = mu_r g / 1.5.
  const double mu_r = 0.1, a = mu_r * g / 1.5, t_stop = v0 / a;
  const auto slowed = roll(mu_r, 0.8 * t_stop);
  const auto at = [&](const auto& trace, double t) {
    return std::lower_bound(trace.begin(), trace.end(), std::make_pair(t, -1e300))->second;
  };
  const double t1 = 0.2 * t_stop, t2 = 0.7 * t_stop;
  const double measured = (at(slowed, t1) - at(slowed, t2)) / (t2 - t1);
  CHECK(rel_err(measured, a) < 0.03);
  const auto free_roll = roll(0.0, 0.8 * t_stop);
  CHECK(free_roll.back().second > 0.99 * v0);
}

TEST_CASE(
    "rolling resistance: a torque below the limit does not roll the disk away; above it does") {
  auto drift = [](double torque_over_limit) {
    Material m = glass(0.9, 0.5);
    m.rolling_friction = 0.1;
    World w(box_config(), m);
    w.walls().add(segment_wall({-0.04, 0.0}, {0.04, 0.0}));
    const double f0 = 2.0;
    w.add_particle({0.0, kR - wall_overlap_for(w, f0)}, kR);
    auto& p = w.particles();
    p.enable_applied_loads();
    p.applied_fy[0] = -f0;
    p.applied_torque[0] = torque_over_limit * m.rolling_friction * kR * f0;
    while (w.time() < 0.02) w.step();
    return std::abs(p.x[0]);
  };
  CHECK(drift(0.5) < 1e-3 * kR);
  CHECK(drift(0.9) < 1e-2 * kR);
  CHECK(drift(1.5) > kR);
}

TEST_CASE("frictionless contacts skip the tangential history and change nothing") {
  // The Frictional = false path (no spring, no cap) against the general one at mu = 0, over
  // random kinematics: the same normal force and stiffnesses, a tangential force of exactly 0.
  Material m = grains();
  m.friction = 0.0;
  const ContactCoefficients c = pair_coefficients(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    ContactKinematics kin;
    kin.delta = 1e-6 * (1.5 + u(rng));
    kin.r_star = 2e-4 * (1.5 + u(rng));
    kin.m_star = 1e-3 * (1.5 + u(rng));
    kin.vn = 1e-2 * u(rng);
    kin.vt = 1e-2 * u(rng);
    double spring_general = 1e-3 * u(rng), spring_skip = spring_general;
    const ContactForce g = hertz_mindlin<true>(c, kin, 1e-7, DashpotWeights{}, spring_general);
    const ContactForce f = hertz_mindlin<false>(c, kin, 1e-7, DashpotWeights{}, spring_skip);
    CHECK(f.fn == g.fn);
    CHECK(f.kn == g.kn);
    CHECK(f.kt == g.kt);
    CHECK(f.cn == g.cn);
    CHECK(g.ft == 0.0);  // the general law caps at mu fn = 0 ...
    CHECK(f.ft == 0.0);  // ... which the skip gives without computing it
    CHECK(spring_skip == 0.0);
    CHECK(std::abs(spring_general) == 0.0);
  }
}
