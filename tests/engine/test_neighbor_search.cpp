// The Verlet lists find exactly the contacts an all-pairs search finds, on random polydisperse
// packings, before and after large displacements (many list rebuilds and skin-limited drifts);
// and the same lists, history included, whatever the number of threads that build them.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "engine/random.hpp"
#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

struct Counts {
  std::int64_t pairs = 0, walls = 0;
};

// All-pairs and all-features search on the given positions.
Counts brute_force(const World& w, const std::vector<double>& x, const std::vector<double>& y) {
  const Particles& p = w.particles();
  Counts c;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = x[j] - x[i], dy = y[j] - y[i], rs = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy < rs * rs) ++c.pairs;
    }
    const auto& f = w.walls().features();
    for (std::size_t k = 0; k < f.size(); ++k) {
      const FeatureContact g = closest_on_feature(f, static_cast<std::int32_t>(k), x[i], y[i]);
      if (g.owns && g.dx * g.dx + g.dy * g.dy < p.radius[i] * p.radius[i]) ++c.walls;
    }
  }
  return c;
}

// A box of sawtooth floor and roof and flat sides, filled with disks of radius ratio `ratio`,
// grown to a dense packing, then stirred with random velocities.
void run_case(double ratio, std::uint64_t seed) {
  WorldConfig cfg = test_world({-0.002, -0.002}, {0.022, 0.022});
  cfg.local_damping = 0.0;
  World w(cfg, glass(0.3, 0.3));
  WallBody box;
  box.name = "box";
  Polyline line;
  line.points.push_back({0.0, 0.02});
  for (int k = 0; k <= 20; ++k) line.points.push_back({k * 1e-3, (k % 2) ? 0.5e-3 : 0.0});
  line.points.push_back({0.02, 0.02});
  line.closed = true;  // the roof joins the last point to the first
  box.polylines.push_back(line);
  w.walls().add(box);
  Random rng(seed);
  const double r_max = 0.5e-3, r_min = r_max / ratio;
  // Random sequential placement, no overlaps, at about 45 % area fraction.
  double area = 0.0;
  for (int tries = 0; tries < 200000 && area < 0.45 * 0.02 * 0.0195; ++tries) {
    const double r = rng.uniform(r_min, r_max);
    const double x = rng.uniform(r, 0.02 - r), y = rng.uniform(0.5e-3 + r, 0.02 - r);
    bool free = true;
    const Particles& p = w.particles();
    for (std::size_t j = 0; j < p.size() && free; ++j)
      free = std::hypot(p.x[j] - x, p.y[j] - y) >= r + p.radius[j];
    if (!free) continue;
    w.add_particle({x, y}, r);
    area += 3.14159265 * r * r;
  }
  auto& p = w.particles();
  REQUIRE(p.size() > 50);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = rng.uniform(-0.5, 0.5);
    p.vy[i] = rng.uniform(-0.5, 0.5);
  }
  const std::vector<double> x0 = p.x, y0 = p.y;
  std::vector<double> x, y;
  std::int64_t checked = 0, with_contacts = 0;
  for (int s = 0; s < 20000; ++s) {
    x = p.x;
    y = p.y;
    w.step();
    if (s % 97 == 0 || s > 19900) {
      const Counts want = brute_force(w, x, y);
      REQUIRE(w.last_step().pair_contacts == want.pairs);
      REQUIRE(w.last_step().wall_contacts == want.walls);
      ++checked;
      if (want.pairs > 0 && want.walls > 0) ++with_contacts;
    }
  }
  // The stirred gas must have moved far and rebuilt the lists many times for this to mean much.
  double travel = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) travel += std::hypot(p.x[i] - x0[i], p.y[i] - y0[i]);
  travel /= static_cast<double>(p.size());
  CHECK(travel > 2.0 * (r_min + r_max));  // a mean travel of over two mean diameters
  CHECK(w.neighbor_builds() > 20);
  CHECK(with_contacts > checked / 2);
}

}  // namespace

TEST_CASE("Verlet lists equal the all-pairs search on polydisperse packings, ratio 1 to 5") {
  for (double ratio : {1.0, 2.0, 3.0, 5.0}) {
    CAPTURE(ratio);
    run_case(ratio, 11 + static_cast<std::uint64_t>(ratio));
  }
}

TEST_CASE("the lists and their history come out the same for any number of threads") {
  // NeighborSearch::build finds the particle rows on the world's threads, each a block of rows,
  // and places the blocks one after another: the lists must not depend on how many there are.
  // A packing grown and sheared on one thread, with rolling resistance (so both springs carry
  // history), is restored into worlds of 1, 2 and 3 threads, whose lists are rebuilt from it.
  const double side = 0.01;
  WorldConfig cfg = box_world_config(side);
  Material m = grains();
  m.rolling_friction = 0.1;
  Material consolidation = grains();
  consolidation.friction = 0.1;
  World grown(cfg, consolidation);
  fill_loaded_box(grown, side, 300, 0.175e-3, 0.525e-3, 21, 100e3);
  grown.set_material(m);
  grown.walls().bodies()[2].velocity = {0.01, 0.0};
  grown.run(500);
  const WorldState state = grown.save_state();
  std::vector<std::unique_ptr<World>> worlds;
  for (const int threads : {1, 2, 3}) {
    WorldConfig c = cfg;
    c.threads = threads;
    auto w = std::make_unique<World>(c, m);
    for (const WallBody& b : grown.walls().bodies()) w->walls().add(b);
    w->restore_state(state);
    const std::int64_t builds = w->neighbor_builds();
    w->invalidate();  // rebuilt at the next step, the restored history carried over
    w->step();
    REQUIRE(w->neighbor_builds() == builds + 1);
    worlds.push_back(std::move(w));
  }
  // One step's contact pass has run on the rebuilt lists: its springs depend only on each
  // contact's own state, so they too must match bit for bit.
  const ContactList &pairs = worlds[0]->pair_list(), &walls = worlds[0]->wall_list();
  for (std::size_t k = 1; k < worlds.size(); ++k) {
    CAPTURE(k + 1);
    const ContactList &p = worlds[k]->pair_list(), &w = worlds[k]->wall_list();
    CHECK(p.start == pairs.start);
    CHECK(p.other == pairs.other);
    CHECK(std::memcmp(p.ft.data(), pairs.ft.data(), pairs.ft.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(p.mr.data(), pairs.mr.data(), pairs.mr.size() * sizeof(double)) == 0);
    CHECK(w.start == walls.start);
    CHECK(w.other == walls.other);
    CHECK(w.touching == walls.touching);
    CHECK(std::memcmp(w.ft.data(), walls.ft.data(), walls.ft.size() * sizeof(double)) == 0);
  }
  // The comparison could fail: history was carried into the rebuilt lists.
  CHECK(std::count_if(pairs.ft.begin(), pairs.ft.end(), [](double f) { return f != 0.0; }) > 100);
  CHECK(std::count_if(pairs.mr.begin(), pairs.mr.end(), [](double f) { return f != 0.0; }) > 100);
}
