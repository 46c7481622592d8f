// The specimen's order parameter (engine/packing.hpp, mean |psi6| of the contact network) and the
// random placement that seeds no lattice.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/packing.hpp"
#include "engine/random.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {

// A hexagonal patch of touching equal disks, rows offset by half a diameter, overlapping by
// 0.1 % of the diameter so that every lattice neighbour is a contact.
WorldConfig patch_config(int cols, int rows, double d) {
  return test_world({-2.0 * d, -2.0 * d}, {(cols + 2) * d, (rows + 2) * d});
}
void fill_hexagonal_patch(World& w, int cols, int rows, double d) {
  const double pitch = 0.999 * d;
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k)
      w.add_particle({(k + 0.5 * (r % 2)) * pitch, r * pitch * std::sqrt(3.0) / 2.0}, 0.5 * d);
}

}  // namespace

TEST_CASE("psi6 is 1 on a hand-built hexagonal patch, 0 on a square one, low when random") {
  // Contact lists by hand: the six neighbours of a triangular lattice, the four of a square one.
  std::vector<ContactPair> hex, square;
  for (int k = 0; k < 6; ++k)
    hex.push_back({0, static_cast<std::uint32_t>(k + 1), std::cos(k * std::numbers::pi / 3 + 0.2),
                   std::sin(k * std::numbers::pi / 3 + 0.2)});
  for (int k = 0; k < 4; ++k)
    square.push_back({0, static_cast<std::uint32_t>(k + 1), std::cos(k * std::numbers::pi / 2),
                      std::sin(k * std::numbers::pi / 2)});
  // Only disk 0 has three contacts or more: the mean is its own |psi6|.
  CHECK(mean_psi6(7, hex) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(mean_psi6(5, square) == doctest::Approx(0.0).epsilon(1e-12));
  // Disks with fewer than three contacts are not counted: none here.
  CHECK(mean_psi6(3, {{0, 1, 1.0, 0.0}, {0, 2, 0.0, 1.0}}) == 0.0);

  // Random directions, four contacts each: E|psi6| = sqrt(pi / 16) ~ 0.44 for a random walk of
  // four unit steps (Rayleigh), far from the crystal's 1.
  Random rng(7);
  std::vector<ContactPair> random;
  const std::uint32_t n = 2000;
  for (std::uint32_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) {
      const double t = rng.uniform(0.0, 2.0 * std::numbers::pi);
      random.push_back({i, n, std::cos(t), std::sin(t)});  // partner n: one sink disk
    }
  const double psi = mean_psi6(n + 1, random);
  CHECK(psi > 0.35);
  CHECK(psi < 0.55);
}

TEST_CASE("contact_order_psi6 sees the lattice of a World's hexagonal patch") {
  World w(patch_config(12, 10, 1e-3), grains());
  fill_hexagonal_patch(w, 12, 10, 1e-3);
  w.run(1);  // builds the contact lists
  // Interior disks have six contacts at 60 degrees, edge disks three or four on the same
  // lattice directions: every counted disk has |psi6| = 1.
  CHECK(contact_order_psi6(w) == doctest::Approx(1.0).epsilon(1e-9));
}

TEST_CASE("random placement: the count, inside the region, no overlaps, the area fraction") {
  World w(test_world({-0.01, -0.01}, {0.03, 0.03}), grains());
  const PlacementSpec spec{{0.0, 0.0}, {0.02, 0.02}, 400, 0.5e-3, 0.55e-3, 3};  // 87 % at full size
  const double scale = place_disks_random(w, spec, 0.35);
  const Particles& p = w.particles();
  REQUIRE(p.size() == 400);
  double area = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    CHECK(p.x[i] - p.radius[i] >= 0.0);
    CHECK(p.x[i] + p.radius[i] <= 0.02);
    CHECK(p.y[i] - p.radius[i] >= 0.0);
    CHECK(p.y[i] + p.radius[i] <= 0.02);
    area += std::numbers::pi * p.radius[i] * p.radius[i];
    for (std::size_t j = 0; j < i; ++j)
      CHECK(std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]) >= p.radius[i] + p.radius[j]);
  }
  CHECK(area / (0.02 * 0.02) == doctest::Approx(0.35).epsilon(1e-9));
  CHECK(scale < 1.0);
}
