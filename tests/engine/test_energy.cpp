// Energy accounts of the contact law (docs/NUMERICS.md §8): what an impact loses is what the
// dashpots and friction dissipated, and a wall that pushes does the work that goes in.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {
constexpr double kR = 0.5e-3;

struct Impact {
  double e0, lost;
  EnergyTally tally;
};

// An oblique, spinning impact on a fixed wall at a fixed small step (the automatic step shrinks
// as the contact stiffens, and a changing step is not symplectic: an elastic impact then gains
// ~2 % of its energy, measured). The wall does no work: it does not move.
Impact oblique_impact(double friction, double damping) {
  World w(small_world(5e-9), glass(friction, damping));
  w.walls().add(segment_wall({-0.04, 0.0}, {0.04, 0.0}));
  w.add_particle({0.0, kR + 1e-9}, kR);
  auto& p = w.particles();
  p.vx[0] = 0.3;
  p.vy[0] = -0.5;
  p.omega[0] = 200.0;
  w.set_energy_tracking(true);
  const double e0 = w.kinetic_energy();
  bool touched = false;
  for (int s = 0; s < 1'000'000; ++s) {
    w.step();
    if (w.contact_count() > 0)
      touched = true;
    else if (touched)
      break;
  }
  REQUIRE(touched);
  CHECK(w.energy().boundary_work == 0.0);
  CHECK(w.elastic_energy() == 0.0);  // apart again
  return {e0, e0 - w.kinetic_energy(), w.energy()};
}
}  // namespace

TEST_CASE("an elastic impact keeps its energy and a damped one loses what the dashpot took") {
  const Impact elastic = oblique_impact(0.0, 0.0);
  CHECK(std::abs(elastic.lost) < 1e-9 * elastic.e0);
  CHECK(elastic.tally.dissipation() == 0.0);
  const Impact damped = oblique_impact(0.0, 1.0);
  CHECK(damped.lost > 0.3 * damped.e0);  // beta = 1: most of the normal energy
  // The dashpot's power is taken at the step's start velocity: an O(omega dt) error, ~1e-3 of
  // the contact's oscillation at this step (measured 1.7e-4 of e0).
  CHECK(std::abs(damped.lost - damped.tally.normal_dissipation) < 1e-3 * damped.e0);
  CHECK(damped.tally.tangential_dissipation == 0.0);
}

TEST_CASE("friction in an impact: the incremental Mindlin spring is not conservative") {
  // While the overlap changes, kt changes under a spring force the incremental law keeps, so
  // s^2 / (2 kt) is not a potential: the tally misses what that releases. Measured here (fixed
  // step 5e-9 s, converged in the step): the tally is 9.6 % below the energy lost; in a sheared
  // packing, where overlaps change slowly, the whole balance closes to ~0.2 % (scene tests).
  const Impact sliding = oblique_impact(0.5, 0.0);
  CHECK(sliding.tally.tangential_dissipation > 0.0);
  CHECK(sliding.tally.normal_dissipation == 0.0);
  const double gap = (sliding.lost - sliding.tally.dissipation()) / sliding.lost;
  CHECK(gap > 0.0);
  CHECK(gap < 0.15);
}
TEST_CASE("a wall pressing a disk against another wall does the work the contacts take") {
  Material m = glass(0.5, 1.0);
  m.rolling_friction = 0.1;
  World w(small_world(0.0), m);
  w.walls().add(segment_wall({-0.04, 0.0}, {0.04, 0.0}, "floor"));
  w.walls().add(segment_wall({-0.04, 2 * kR}, {0.04, 2 * kR}, "lid"));
  w.add_particle({0.0, kR}, kR);
  w.walls().bodies()[1].velocity = {0.05, -0.002};  // slides and presses
  w.set_energy_tracking(true);
  w.run(20000);
  const EnergyTally& t = w.energy();
  const double stored = w.kinetic_energy() + w.elastic_energy();
  CHECK(t.boundary_work > 0.0);
  CHECK(t.tangential_dissipation > 0.0);
  CHECK(t.rolling_dissipation >= 0.0);
  CHECK(std::abs(t.boundary_work - (stored + t.dissipation())) < 0.01 * t.boundary_work);
}
