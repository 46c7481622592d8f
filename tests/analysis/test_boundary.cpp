// The boundary's critical state (MODEL.md §6): the criterion's window when the dilation rate has
// fallen below the threshold, the last 2 mm otherwise ("end_of_test"), never empty.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "analysis/boundary.hpp"

using namespace shearbox;

namespace {

constexpr double kSpacingMm = 0.05;  // the engine's default record interval

// A record k of a synthetic test: the platen rises by `rise(u)`, the stress ratio falls slowly
// after 1 mm, so a mean over a different range of records gives a different value.
template <class Rise>
BoundaryPoint record(double u, Rise rise) {
  BoundaryPoint p{};
  p.displacement_mm = u;
  p.stress_ratio = u < 1.0 ? 0.3 + 0.3 * u : 0.6 - 0.02 * (u - 1.0);
  p.normal_force_N = 100.0;
  p.shear_force_N = p.stress_ratio * p.normal_force_N;
  p.stress_ratio_lower = p.stress_ratio;
  p.normal_stress_kPa = 100.0;
  p.shear_stress_kPa = p.stress_ratio * 100.0;
  p.vertical_displacement_mm = rise(u);
  return p;
}

// Records land on the first step past each interval: positions overshoot k * spacing by a
// deterministic sub-step amount (below 1e-4 mm), as in the engine.
double overshoot(int k) { return 1e-5 * ((k * 37) % 11); }

template <class Rise>
std::vector<BoundaryPoint> curve(int records, Rise rise, bool jitter = true) {
  std::vector<BoundaryPoint> c;
  for (int k = 0; k < records; ++k)
    c.push_back(record(k * kSpacingMm + (jitter ? overshoot(k) : 0.0), rise));
  return c;
}

double mean_ratio_from(const std::vector<BoundaryPoint>& c, std::size_t first) {
  double sum = 0.0;
  for (std::size_t k = first; k < c.size(); ++k) sum += c[k].stress_ratio;
  return sum / static_cast<double>(c.size() - first);
}

double deg_atan(double ratio) { return std::atan(ratio) * 180.0 / std::numbers::pi; }

// Dilating at 0.1 mm/mm (tan 5.7 deg, above the tan 2 deg threshold) to the end: a dense
// specimen that never reaches the critical state.
const auto still_dilating = [](double u) { return 0.1 * u; };

}  // namespace

TEST_CASE("a curve still dilating at the end reports the mean over the last 2 mm") {
  const auto c = curve(201, still_dilating);  // 0 .. 10 mm
  // Records 160 .. 200 span 8 .. 10 mm by their index; record 160 lies at 8.00002 mm and the last
  // at 10.00008 mm, so a plain u >= end - 2 mm would drop it on the overshoots.
  REQUIRE(c[160].displacement_mm < c.back().displacement_mm - 2.0);
  const std::size_t first = 160;
  const BoundaryParameters b = boundary_parameters(c);
  CHECK_FALSE(b.critical_state_reached);
  CHECK(b.critical_source == "end_of_test");
  REQUIRE(b.critical_phi_ds_deg);
  REQUIRE(b.critical_stress_ratio);
  REQUIRE(b.critical_shear_stress_kPa);
  REQUIRE(b.critical_from_mm);
  const double ratio = mean_ratio_from(c, first);
  CHECK(*b.critical_stress_ratio == doctest::Approx(ratio).epsilon(1e-12));
  CHECK(*b.critical_phi_ds_deg == doctest::Approx(deg_atan(ratio)).epsilon(1e-12));
  CHECK(*b.critical_shear_stress_kPa == doctest::Approx(100.0 * ratio).epsilon(1e-12));
  CHECK(*b.critical_from_mm == c[first].displacement_mm);
  // The window matters: one record more or less gives a different mean.
  CHECK(mean_ratio_from(c, first - 1) != doctest::Approx(ratio).epsilon(1e-9));
  CHECK(mean_ratio_from(c, first + 1) != doctest::Approx(ratio).epsilon(1e-9));
  CHECK(end_of_test_start(c, 2.0) == first);
}

TEST_CASE("a curve that reaches the critical state keeps the criterion's window") {
  // Dilates to 3 mm, then constant volume to 10 mm: the criterion holds over ~7 mm.
  const auto c = curve(
      201, [](double u) { return 0.1 * std::min(u, 3.0); }, false);
  const BoundaryParameters b = boundary_parameters(c);
  CHECK(b.critical_state_reached);
  CHECK(b.critical_source == "critical_state");
  REQUIRE(b.critical_from_mm);
  REQUIRE(b.critical_stress_ratio);
  REQUIRE(b.critical_phi_ds_deg);
  // The window starts where the +-0.25 mm fit of dv/du drops below tan 2 deg, past the kink.
  CHECK(*b.critical_from_mm > 3.0);
  CHECK(*b.critical_from_mm < 3.25 + 1e-9);
  std::size_t first = 0;
  while (c[first].displacement_mm < *b.critical_from_mm) ++first;
  const double ratio = mean_ratio_from(c, first);
  CHECK(*b.critical_stress_ratio == doctest::Approx(ratio).epsilon(1e-12));
  CHECK(*b.critical_phi_ds_deg == doctest::Approx(deg_atan(ratio)).epsilon(1e-12));
  // Not the end-of-test value: the ratio still falls, so the last 2 mm average lower.
  CHECK(*b.critical_stress_ratio > mean_ratio_from(c, 160) + 0.01);
}

TEST_CASE("a run shorter than 2 mm averages the whole run at its end of test") {
  const auto c = curve(31, still_dilating);  // 0 .. 1.5 mm
  const BoundaryParameters b = boundary_parameters(c);
  CHECK_FALSE(b.critical_state_reached);
  CHECK(b.critical_source == "end_of_test");
  REQUIRE(b.critical_phi_ds_deg);
  REQUIRE(b.critical_from_mm);
  CHECK(*b.critical_from_mm == c.front().displacement_mm);
  CHECK(*b.critical_phi_ds_deg == doctest::Approx(deg_atan(mean_ratio_from(c, 0))).epsilon(1e-12));
}

TEST_CASE("the end-of-test window: the last record always, nothing without records") {
  const auto c = curve(3, still_dilating);
  CHECK(end_of_test_start(c, 0.0) == 2);
  CHECK(end_of_test_start(c, 0.05) == 1);
  CHECK(end_of_test_start({}, 2.0) == 0);
  const BoundaryParameters none = boundary_parameters({});
  CHECK_FALSE(none.critical_phi_ds_deg);
  CHECK(none.critical_source.empty());
}
