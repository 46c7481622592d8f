// The Verlet lists find exactly the contacts an all-pairs search finds, on random polydisperse
// packings, before and after large displacements (many list rebuilds and skin-limited drifts).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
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
