// Numerical stability (MODEL.md §4.4): a loaded dense packing at the default safety factor runs
// 10^5 steps with bounded energy; a step forced above the stable bound, a blown-up state, an
// excessive overlap each stop the run with numerical_instability naming the quantity. Two runs
// with one seed are bit-identical.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <vector>

#include "engine/errors.hpp"
#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {
constexpr double kSide = 0.014;  // m
constexpr std::size_t kCount = 400;
constexpr double kRmin = 0.175e-3, kRmax = 0.525e-3;  // diameters 0.35–1.05 mm (MODEL.md §2.2)

Material shear_material() {
  Material m = grains();  // mu 0.5 / 0.9, damping ratios 1.0
  m.rolling_friction = 0.1;
  return m;
}

std::unique_ptr<World> loaded_box(std::uint64_t seed, int threads = 1, double stress = 100e3,
                                  SimdLevel simd = SimdLevel::best, double skin = 0.0) {
  WorldConfig c = box_world_config(kSide);
  c.threads = threads;
  c.simd = simd;
  c.skin = skin;
  Material consolidation = shear_material();
  consolidation.friction = 0.1;
  consolidation.rolling_friction = 0.0;
  auto w = std::make_unique<World>(c, consolidation);
  fill_loaded_box(*w, kSide, kCount, kRmin, kRmax, seed, stress);
  w->set_material(shear_material());
  return w;
}
}  // namespace

TEST_CASE("a loaded dense packing runs 10^5 steps at the default safety with bounded energy") {
  auto w = loaded_box(3);
  // Cyclic shear under load: the roof swings +-0.3 mm sideways with a 0.05 s period, so walls,
  // contacts and sliding all stay active for the whole run (a steady one-way shear would pile
  // the grains into a corner of this small fixed box, which is a different test).
  const double amplitude = 0.3e-3, omega = 2.0 * 3.14159265358979 / 0.05;
  double early = 0.0, late = 0.0, overlap_early = 0.0, overlap_late = 0.0;
  for (int s = 0; s < 100000; ++s) {
    w->walls().bodies()[2].velocity = {amplitude * omega * std::cos(omega * w->time()), 0.0};
    w->step();
    const double ke = w->last_step().kinetic_energy;
    REQUIRE(std::isfinite(ke));
    const double overlap = w->last_step().max_overlap_ratio;
    if (s < 10000) early = std::max(early, ke), overlap_early = std::max(overlap_early, overlap);
    if (s >= 50000) late = std::max(late, ke), overlap_late = std::max(overlap_late, overlap);
  }
  CHECK(late <= early);  // no growth: the steady sheared state stays below the start-up transient
  CHECK(overlap_late < 1.5 * overlap_early);  // overlaps do not creep up either
  const double stress = mean_wall_stress(*w, kSide);
  CHECK(stress > 50e3);  // still loaded, not blown apart
  CHECK(stress < 200e3);
  CHECK(w->dt() < w->critical_time_step());
}

TEST_CASE("a step forced far above the stable bound stops with numerical_instability") {
  auto probe = loaded_box(4);
  const double dt_auto = probe->dt();
  for (double factor : {10.0, 30.0}) {
    CAPTURE(factor);
    WorldConfig c = box_world_config(kSide);
    Material consolidation = shear_material();
    consolidation.friction = 0.1;
    consolidation.rolling_friction = 0.0;
    World w(c, consolidation);
    fill_loaded_box(w, kSide, kCount, kRmin, kRmax, 4, 100e3);
    // Rebuild the same state with a fixed step: copy the grown packing into a fixed-step world.
    WorldConfig fixed = c;
    fixed.time_step.fixed = factor * dt_auto;
    World f(fixed, shear_material());
    for (std::size_t i = 0; i < w.particles().size(); ++i)
      f.add_particle({w.particles().x[i], w.particles().y[i]}, w.particles().radius[i]);
    for (const WallBody& b : w.walls().bodies()) f.walls().add(b);
    bool threw = false;
    try {
      f.run(100000);
    } catch (const NumericalInstability& e) {
      threw = true;
      CHECK(e.quantity() == "time_step_s");
      CHECK(e.value() == doctest::Approx(factor * dt_auto).scale(0.0));
      CHECK(e.value() > e.limit());
      CHECK(e.step() == 0);  // caught before any state was advanced with it
    }
    CHECK(threw);
  }
}

TEST_CASE("blown-up states stop the run with the quantity named") {
  const WorldConfig c = test_world({-0.01, -0.01}, {0.01, 0.01});
  SUBCASE("overlap beyond the smaller radius") {
    World w(c, grains());
    w.add_particle({0.0, 0.0}, 1e-3);
    w.add_particle({0.9e-3, 0.0}, 0.5e-3);  // overlap 0.6 mm = 1.2 of the smaller radius
    try {
      w.step();
      FAIL("no exception");
    } catch (const NumericalInstability& e) {
      CHECK(e.quantity() == "overlap_ratio");
      CHECK(e.value() == doctest::Approx(1.2));
      CHECK(e.limit() == 1.0);
    }
  }
  SUBCASE("a non-finite velocity") {
    World w(c, grains());
    w.add_particle({0.0, 0.0}, 1e-3);
    w.particles().vx[0] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(w.step(), NumericalInstability);
  }
  SUBCASE("a particle leaving the domain") {
    World w(c, grains());
    w.add_particle({0.0, 0.0}, 1e-3);
    w.particles().vx[0] = 1.0;  // slow enough per step, but it keeps going
    try {
      w.run(1'000'000);
      FAIL("no exception");
    } catch (const NumericalInstability& e) {
      CHECK(e.quantity() == "particle_position");
    }
  }
  SUBCASE("a particle jumping a tenth of the smallest radius in one step") {
    World w(c, grains());
    w.add_particle({0.0, 0.0}, 1e-3);
    w.step();
    w.particles().vx[0] = 0.2e-3 / w.dt();
    try {
      w.run(10);
      FAIL("no exception");
    } catch (const NumericalInstability& e) {
      CHECK(e.quantity() == "step_displacement_ratio");
    }
  }
}

TEST_CASE("determinism: two runs with one seed are bit-identical") {
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    auto a = loaded_box(9, threads), b = loaded_box(9, threads);
    a->walls().bodies()[2].velocity = {0.01, 0.0};
    b->walls().bodies()[2].velocity = {0.01, 0.0};
    a->run(3000);
    b->run(3000);
    const Particles &pa = a->particles(), &pb = b->particles();
    REQUIRE(pa.size() == pb.size());
    CHECK(std::memcmp(pa.x.data(), pb.x.data(), pa.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(pa.y.data(), pb.y.data(), pa.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(pa.omega.data(), pb.omega.data(), pa.size() * sizeof(double)) == 0);
    CHECK(a->walls().bodies()[0].force.y == b->walls().bodies()[0].force.y);
  }
  // A different seed gives a different packing (the comparison above could fail).
  auto c = loaded_box(10), d = loaded_box(9);
  CHECK(c->particles().x != d->particles().x);
}

TEST_CASE("every SIMD level gives the same results bit for bit") {
  // The vectorised passes run at the machine's widest level by default; baseline x86-64, AVX2 and
  // AVX-512 builds of them must round alike (no FMA contraction, correctly rounded roots), or a
  // result would depend on the machine. Growth at friction 0.1 without rolling, then shear with
  // rolling resistance and energy accounting: both kinds of law pass run at each level.
  const SimdLevel machine = machine_simd_level();
  MESSAGE("machine level: " << simd_level_name(machine));
  std::vector<std::unique_ptr<World>> worlds;
  for (const SimdLevel level : {SimdLevel::baseline, SimdLevel::avx2, SimdLevel::avx512}) {
    auto w = loaded_box(11, 1, 100e3, level);
    CHECK(w->simd_level() == std::min(level, machine));
    w->set_energy_tracking(true);
    w->walls().bodies()[2].velocity = {0.01, 0.0};
    w->run(2000);
    worlds.push_back(std::move(w));
  }
  const Particles& ref = worlds[0]->particles();
  for (std::size_t k = 1; k < worlds.size(); ++k) {
    CAPTURE(simd_level_name(worlds[k]->simd_level()));
    const Particles& p = worlds[k]->particles();
    REQUIRE(p.size() == ref.size());
    CHECK(std::memcmp(p.x.data(), ref.x.data(), p.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(p.omega.data(), ref.omega.data(), p.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(p.fx.data(), ref.fx.data(), p.size() * sizeof(double)) == 0);
    CHECK(worlds[k]->energy().tangential_dissipation == worlds[0]->energy().tangential_dissipation);
    CHECK(worlds[k]->energy().rolling_dissipation == worlds[0]->energy().rolling_dissipation);
  }
  // The comparison could fail: the shear moved the disks and dissipated energy.
  CHECK(worlds[0]->energy().rolling_dissipation > 0.0);
}

TEST_CASE("the Verlet skin changes when the lists are rebuilt, not the results") {
  // docs/BENCHMARKS.md leaves the skin out of the run-time-against-error sweep on this claim: a
  // list holds every pair within the skin, and the force pass visits the touching ones in the
  // same (row, partner) order whatever else the list holds. Growth, then shear with rolling
  // resistance and energy accounting, at three skins (0: the automatic 0.2 x the mean radius,
  // ~0.07 mm), bit for bit on one thread and on two: the rows are split between the threads by
  // the particle count alone, so the skin does not move the split, and with it the order in
  // which the force sums of the rows near it are added (docs/NUMERICS.md §6). (When the split
  // followed the list entries, two threads differed by up to 3.1e-11 m after these 1200 steps.)
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    std::vector<std::unique_ptr<World>> worlds;
    for (const double skin : {0.0, 0.01e-3, 0.3e-3}) {
      auto w = loaded_box(12, threads, 100e3, SimdLevel::best, skin);
      w->set_energy_tracking(true);
      w->walls().bodies()[2].velocity = {0.01, 0.0};
      w->run(1200);
      worlds.push_back(std::move(w));
    }
    const World& ref = *worlds[0];
    for (std::size_t k = 1; k < worlds.size(); ++k) {
      const World& w = *worlds[k];
      CAPTURE(w.skin());
      // The comparison could fail: the lists were rebuilt a different number of times.
      CHECK(w.neighbor_builds() != ref.neighbor_builds());
      const Particles &p = w.particles(), &q = ref.particles();
      REQUIRE(p.size() == q.size());
      const double wall_fy = w.walls().bodies()[0].force.y,
                   ref_fy = ref.walls().bodies()[0].force.y;
      CHECK(std::memcmp(p.x.data(), q.x.data(), p.size() * sizeof(double)) == 0);
      CHECK(std::memcmp(p.y.data(), q.y.data(), p.size() * sizeof(double)) == 0);
      CHECK(std::memcmp(p.omega.data(), q.omega.data(), p.size() * sizeof(double)) == 0);
      CHECK(std::memcmp(p.fx.data(), q.fx.data(), p.size() * sizeof(double)) == 0);
      CHECK(wall_fy == ref_fy);
      CHECK(w.energy().tangential_dissipation == ref.energy().tangential_dissipation);
      CHECK(w.energy().rolling_dissipation == ref.energy().rolling_dissipation);
    }
  }
}

TEST_CASE("two threads give the same physics as one") {
  auto one = loaded_box(5, 1), two = loaded_box(5, 2);
  // Summation order differs between thread counts, so compare figures, not bits.
  one->run(2000);
  two->run(2000);
  CHECK(two->last_step().pair_contacts ==
        doctest::Approx(static_cast<double>(one->last_step().pair_contacts)).epsilon(0.05));
  CHECK(mean_wall_stress(*two, kSide) ==
        doctest::Approx(mean_wall_stress(*one, kSide)).epsilon(0.05));
}

TEST_CASE("a step on 2 and 3 threads gives every disk all of its contacts, as one thread does") {
  // Each thread adds its rows' forces; a partner in a later thread's rows gets its share in a
  // spill buffer that the thread integrating that row adds (World::gather_spills). The threads'
  // integration ranges are not their force ranges (World::integrate_ranges), so a share lost or
  // added twice would show here: one sheared state restored into worlds of 1, 2 and 3 threads,
  // one step each. The contact counts are sums of ones, exact in any order, so they match bit
  // for bit; the velocities differ by rounding only (the order of a disk's sum).
  auto grown = loaded_box(8, 1);
  grown->walls().bodies()[2].velocity = {0.01, 0.0};
  grown->run(300);
  const WorldState state = grown->save_state();
  std::vector<std::unique_ptr<World>> worlds;
  for (const int threads : {1, 2, 3}) {
    WorldConfig c = box_world_config(kSide);
    c.threads = threads;
    auto w = std::make_unique<World>(c, shear_material());
    for (const WallBody& b : grown->walls().bodies()) w->walls().add(b);
    w->restore_state(state);
    w->step();
    worlds.push_back(std::move(w));
  }
  const Particles& one = worlds[0]->particles();
  double v_max = 0.0;
  for (std::size_t i = 0; i < one.size(); ++i) v_max = std::max(v_max, std::abs(one.vx[i]));
  REQUIRE(v_max > 0.0);
  for (std::size_t k = 1; k < worlds.size(); ++k) {
    CAPTURE(k + 1);
    const Particles& p = worlds[k]->particles();
    REQUIRE(p.size() == one.size());
    CHECK(std::memcmp(p.contacts.data(), one.contacts.data(), p.size() * sizeof(double)) == 0);
    double dv = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      dv = std::max({dv, std::abs(p.vx[i] - one.vx[i]), std::abs(p.vy[i] - one.vy[i])});
    CHECK(dv <= 1e-9 * v_max);
  }
  // The comparison could fail: the disks touch, several each.
  CHECK(std::accumulate(one.contacts.begin(), one.contacts.end(), 0.0) > 2.0 * one.size());
}

TEST_CASE("rolling resistance off (mu_r = 0) skips its state and work and changes nothing") {
  // Issue "fast and accurate": no rolling state or work when its coefficient is 0. The same
  // packing sheared with mu_r = 0 (the rolling model skipped: no springs, no moments) and with
  // mu_r = 1e-300 through the full rolling law, whose moments are then capped at ~1e-304 N m,
  // far below a rounding step of the torques from friction (~1e-6 N m): bit for bit the same
  // motion, on 1 and 2 threads, with energy accounting.
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    std::vector<std::unique_ptr<World>> worlds;
    for (const double mu_r : {0.0, 1e-300}) {
      auto w = loaded_box(14, threads);
      Material m = shear_material();
      m.rolling_friction = mu_r;
      w->set_material(m);
      w->set_energy_tracking(true);
      w->walls().bodies()[2].velocity = {0.01, 0.0};
      w->run(2000);
      worlds.push_back(std::move(w));
    }
    const Particles &p = worlds[0]->particles(), &q = worlds[1]->particles();
    REQUIRE(p.size() == q.size());
    CHECK(std::memcmp(p.x.data(), q.x.data(), p.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(p.y.data(), q.y.data(), p.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(p.omega.data(), q.omega.data(), p.size() * sizeof(double)) == 0);
    CHECK(worlds[0]->walls().bodies()[0].force.y == worlds[1]->walls().bodies()[0].force.y);
    CHECK(worlds[0]->energy().tangential_dissipation == worlds[1]->energy().tangential_dissipation);
    CHECK(worlds[0]->energy().rolling_dissipation == 0.0);
    // The comparison could fail: the disks spun, so a rolling law with a real limit would act.
    double spin = 0.0;
    for (const double w : p.omega) spin = std::max(spin, std::abs(w));
    CHECK(spin > 0.0);
  }
}
