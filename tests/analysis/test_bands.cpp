// MODEL.md §7.5: a synthetic strain field with a band of known angle and thickness.
#include <doctest/doctest.h>

#include <cmath>

#include "analysis/bands.hpp"

using namespace shearbox;

namespace {
StrainFieldSnapshot synthetic(double angle_deg, double half_width, double centre) {
  StrainFieldSnapshot f;
  f.displacement = 2e-3;
  f.grid = grid_over(0.32e-3, 87.68e-3, -27e-3, 27e-3, 0.64e-3, 0.7e-3);
  const GridSpec& g = f.grid;
  f.deviatoric.resize(g.size());
  f.e12.resize(g.size());
  f.volumetric.resize(g.size());
  const double t = std::tan(rad(angle_deg));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.x0 + i * g.dx, y = g.y0 + j * g.dy;
      const double z = (y - (centre + t * x)) / half_width;  // vertical distance in widths
      f.deviatoric[static_cast<std::size_t>(j * g.nx + i)] = 0.01 + 0.2 * std::exp(-z * z);
    }
  return f;
}
}  // namespace

TEST_CASE("a band of known angle and thickness is recovered within a grid spacing") {
  for (double angle : {-4.0, 0.0, 3.0}) {
    const double w = 2.0e-3, centre = 1e-3;
    const BandSnapshot b = detect_band(synthetic(angle, w, centre), 14e-3);
    REQUIRE(b.has_line);
    CHECK(b.spans);
    CHECK(b.localised_fraction == doctest::Approx(1.0));
    // Angle: the centre line moves by less than a grid spacing over the box.
    CHECK(std::abs(std::tan(b.angle) - std::tan(rad(angle))) * 88e-3 < 0.7e-3);
    CHECK(std::abs(b.intercept - centre) < 0.7e-3);
    // Width at half of the peak above the background: strain 0.01 + 0.2 exp(-z^2) exceeds half
    // of 0.21 where exp(-z^2) > 0.475, |z| < 0.8626: vertical width 1.725 w, across the band
    // that times cos(angle).
    const double expect = 2.0 * std::sqrt(-std::log(0.475)) * w * std::cos(rad(angle));
    CHECK(std::abs(b.thickness - expect) < 0.7e-3);
    CHECK(std::abs(b.curvature) < 1.0);  // a straight band: curvature ~ 0 (1/m)
  }
}

TEST_CASE("a diffuse field has no band, and a band across half the box does not span it") {
  StrainFieldSnapshot f = synthetic(0.0, 2e-3, 0.0);
  for (double& v : f.deviatoric) v = 0.05;
  CHECK_FALSE(detect_band(f, 14e-3).spans);
  CHECK(detect_band(f, 14e-3).localised_fraction == doctest::Approx(0.0));
  StrainFieldSnapshot half = synthetic(0.0, 2e-3, 0.0);
  const GridSpec& g = half.grid;
  for (int j = 0; j < g.ny; ++j)
    for (int i = g.nx / 2; i < g.nx; ++i)
      half.deviatoric[static_cast<std::size_t>(j * g.nx + i)] = 0.05;
  const BandSnapshot b = detect_band(half, 14e-3);
  CHECK_FALSE(b.spans);
  CHECK(b.localised_fraction == doctest::Approx(0.5).epsilon(0.05));
}
