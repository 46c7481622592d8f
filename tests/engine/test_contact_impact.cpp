// Analytic benchmarks of the Hertz–Mindlin contact after Chung & Ooi (2011), with the disk masses
// the engine uses (m = rho pi r^2 b). MODEL.md §3.1, §3.5.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

constexpr double kR = 0.5e-3;  // radius (m)

WorldConfig impact_config(double dt) { return small_world(dt); }

struct ImpactResult {
  double max_overlap = 0.0, max_force = 0.0, duration = 0.0, restitution = 0.0;
  double vt_after = 0.0, omega_after = 0.0;
};

// Two identical disks approaching head-on at relative speed v, in a world of config c; the
// steps in contact go to *steps when given.
ImpactResult pair_impact_in(const WorldConfig& c, double v, double damping, int* steps = nullptr) {
  World w(c, glass(0.5, damping));
  w.add_particle({-kR - 1e-9, 0.0}, kR);
  w.add_particle({kR + 1e-9, 0.0}, kR);
  auto& p = w.particles();
  p.vx[0] = 0.5 * v;
  p.vx[1] = -0.5 * v;
  if (steps) *steps = 0;
  ImpactResult out;
  bool touched = false;
  for (int s = 0; s < 1'000'000; ++s) {
    const double gap = (p.x[1] - p.x[0]) - 2.0 * kR;
    out.max_overlap = std::max(out.max_overlap, -gap);
    w.step();
    if (w.contact_count() > 0) {
      touched = true;
      out.duration += w.dt();
      out.max_force = std::max(out.max_force, std::abs(p.fx[0]));
      if (steps) ++*steps;
    } else if (touched) {
      break;
    }
  }
  out.restitution = (p.vx[1] - p.vx[0]) / v;
  return out;
}

ImpactResult pair_impact(double v, double damping, double dt) {
  return pair_impact_in(impact_config(dt), v, damping);
}

// A disk hitting a fixed flat wall (y = 0) with normal speed vn and tangential speed vt.
ImpactResult wall_impact(double vn, double vt, double friction, double damping, double dt) {
  World w(impact_config(dt), glass(friction, damping));
  w.walls().add(segment_wall({-0.04, 0.0}, {0.04, 0.0}));
  w.add_particle({0.0, kR + 1e-9}, kR);
  auto& p = w.particles();
  p.vx[0] = vt;
  p.vy[0] = -vn;
  ImpactResult out;
  bool touched = false;
  for (int s = 0; s < 1'000'000; ++s) {
    out.max_overlap = std::max(out.max_overlap, kR - p.y[0]);
    w.step();
    if (w.contact_count() > 0) {
      touched = true;
      out.duration += w.dt();
      out.max_force = std::max(out.max_force, std::abs(p.fy[0]));
    } else if (touched) {
      break;
    }
  }
  out.restitution = p.vy[0] / vn;
  out.vt_after = p.vx[0];
  out.omega_after = p.omega[0];
  return out;
}

double e_star_pair(const Material& m) {
  return youngs_modulus(m) / (2.0 * (1.0 - m.poisson * m.poisson));
}
double e_star_wall(const Material& m) { return youngs_modulus(m) / (1.0 - m.poisson * m.poisson); }

}  // namespace

TEST_CASE("Hertz normal impact of two identical disks matches Chung & Ooi within 1 %") {
  const double v = 1.0;
  World probe(impact_config(1e-9), glass());
  const double m = disk_mass(probe, kR);
  const HertzImpact want = hertz_impact(0.5 * m, 0.5 * kR, e_star_pair(probe.material()), v);
  const ImpactResult got = pair_impact(v, 0.0, want.duration / 2000.0);
  CHECK(rel_err(got.max_overlap, want.max_overlap) < 0.01);
  CHECK(rel_err(got.max_force, want.max_force) < 0.01);
  CHECK(rel_err(got.duration, want.duration) < 0.01);
  CHECK(std::abs(got.restitution - 1.0) < 0.005);
}

TEST_CASE("Hertz normal impact of a disk on a rigid wall matches Chung & Ooi within 1 %") {
  const double v = 0.5;
  World probe(impact_config(1e-9), glass());
  const double m = disk_mass(probe, kR);
  const HertzImpact want = hertz_impact(m, kR, e_star_wall(probe.material()), v);
  const ImpactResult got = wall_impact(v, 0.0, 0.5, 0.0, want.duration / 2000.0);
  CHECK(rel_err(got.max_overlap, want.max_overlap) < 0.01);
  CHECK(rel_err(got.max_force, want.max_force) < 0.01);
  CHECK(rel_err(got.duration, want.duration) < 0.01);
  CHECK(std::abs(got.restitution - 1.0) < 0.005);
}

TEST_CASE("restitution falls monotonically as the damping ratio rises") {
  World probe(impact_config(1e-9), glass());
  const double m = disk_mass(probe, kR);
  const double dt =
      hertz_impact(0.5 * m, 0.5 * kR, e_star_pair(probe.material()), 1.0).duration / 2000.0;
  double previous_pair = 1.01, previous_wall = 1.01;
  for (double beta : {0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0}) {
    CAPTURE(beta);
    const double e_pair = pair_impact(1.0, beta, dt).restitution;
    const double e_wall = wall_impact(1.0, 0.0, 0.5, beta, dt).restitution;
    CHECK(e_pair < previous_pair);
    CHECK(e_wall < previous_wall);
    CHECK(e_pair >= 0.0);
    previous_pair = e_pair;
    previous_wall = e_wall;
  }
  CHECK(previous_pair < 0.2);  // near-critical damping leaves little rebound
}

TEST_CASE("oblique impact in gross sliding: rebound spin and tangential velocity ratio") {
  // Disk: sliding throughout while tan(theta) > 3 mu (1 + e) (I = m r^2 / 2).
  const double mu = 0.3, vn = 0.5;
  World probe(impact_config(1e-9), glass());
  const double m = disk_mass(probe, kR);
  const double dt = hertz_impact(m, kR, e_star_wall(probe.material()), vn).duration / 2000.0;
  for (double tan_theta : {2.5, 4.0, 8.0}) {
    CAPTURE(tan_theta);
    const double vt = vn * tan_theta;
    const ImpactResult got = wall_impact(vn, vt, mu, 0.0, dt);
    const double e = got.restitution;
    REQUIRE(tan_theta > 3.0 * mu * (1.0 + e));
    // Friction on the disk points against +x at its lowest point: clockwise (negative) spin.
    CHECK(rel_err(-got.omega_after, 2.0 * mu * (1.0 + e) * vn / kR) < 0.01);
    CHECK(rel_err(got.vt_after / vt, 1.0 - mu * (1.0 + e) / tan_theta) < 0.01);
  }
  // Below the threshold the contact sticks for part of the impact: less spin than sliding gives.
  for (double tan_theta : {0.3, 0.8, 1.2}) {
    CAPTURE(tan_theta);
    const ImpactResult got = wall_impact(vn, vn * tan_theta, mu, 0.0, dt);
    const double sliding_spin = 2.0 * mu * (1.0 + got.restitution) * vn / kR;
    CHECK(-got.omega_after < sliding_spin);
    CHECK(-got.omega_after > 0.0);
  }
}

// The same impacts at the automatic step (docs/NUMERICS.md §1): the step a run takes, at the
// shipped safeties 0.5 (preparation) and 0.8 (shearing) and at 1.0. The dashpots are integrated
// over the step, so the springs alone set it and an impact spans only 5-15 steps: the elastic
// impact keeps Hertz's overlap, force and rebound, the duration is resolved to a step, and the
// damping still rules the rebound, if less strongly than when resolved (at beta = 1 a rebound
// of 0.17-0.26 against 0.12: the dashpot acts on the start-of-step velocity of each step).
TEST_CASE("impacts at the automatic step keep Hertz's peak and rebound") {
  World probe(impact_config(1e-9), glass());
  const double m = disk_mass(probe, kR);
  const HertzImpact want = hertz_impact(0.5 * m, 0.5 * kR, e_star_pair(probe.material()), 1.0);
  for (double safety : {0.5, 0.8, 1.0}) {
    CAPTURE(safety);
    int steps = 0;
    const auto impact = [&](double beta) {
      WorldConfig c = impact_config(0.0);
      c.time_step.safety = safety;
      return pair_impact_in(c, 1.0, beta, &steps);
    };
    const ImpactResult elastic = impact(0.0);
    CAPTURE(steps);
    CHECK(steps >= 4);
    CHECK(rel_err(elastic.max_overlap, want.max_overlap) < 0.03);
    CHECK(rel_err(elastic.max_force, want.max_force) < 0.03);
    CHECK(rel_err(elastic.duration, want.duration) < 1.0 / steps + 0.01);  // within a step
    CHECK(std::abs(elastic.restitution - 1.0) < 0.01);
    double previous = elastic.restitution;
    for (double beta : {0.1, 0.4, 1.0}) {
      CAPTURE(beta);
      const double e = impact(beta).restitution;
      CHECK(e < previous);
      CHECK(e >= 0.0);
      previous = e;
    }
    CHECK(previous < 0.3);
  }
}
