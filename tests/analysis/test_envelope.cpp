// The failure envelope of a series (analysis/envelope.hpp) against values worked by hand.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "analysis/envelope.hpp"

using namespace shearbox;

namespace {
double deg(double rad) { return rad * 180.0 / std::numbers::pi; }
}  // namespace

TEST_CASE("envelope: points on a line give its c' and phi' exactly, r2 1 and no error") {
  // tau = 10 + 0.5 sigma_n.
  const EnvelopeFit f = fit_envelope({{100, 60}, {200, 110}, {300, 160}});
  CHECK(f.cohesion_kPa == doctest::Approx(10.0).epsilon(1e-12));
  CHECK(f.phi_deg == doctest::Approx(deg(std::atan(0.5))).epsilon(1e-12));
  CHECK(f.r2 == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(f.phi_se_deg == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(f.cohesion_se_kPa == doctest::Approx(0.0).epsilon(1e-9));
  // Through the origin: sum x tau / sum x^2 = 76000 / 140000.
  CHECK(f.origin_phi_deg == doctest::Approx(deg(std::atan(76000.0 / 140000.0))).epsilon(1e-12));
}

TEST_CASE("envelope: scattered points give the least-squares line and its standard errors") {
  // sigma_n 100, 300, 500 and tau 70, 190, 320: xbar 300, Sxx 80000, Sxy 50000, so b = 0.625,
  // a = 580/3 - 187.5 = 35/6; residuals 5/3, -10/3, 5/3 give SSR = 50/3 and s = sqrt(50/3)
  // (one degree of freedom); SST = 93800/3.
  const EnvelopeFit f = fit_envelope({{300, 190}, {100, 70}, {500, 320}});
  CHECK(f.phi_deg == doctest::Approx(deg(std::atan(0.625))).epsilon(1e-12));
  CHECK(f.cohesion_kPa == doctest::Approx(35.0 / 6.0).epsilon(1e-12));
  CHECK(f.r2 == doctest::Approx(1.0 - 50.0 / 93800.0).epsilon(1e-12));
  const double s = std::sqrt(50.0 / 3.0);
  const double se_b = s / std::sqrt(80000.0);
  CHECK(f.phi_se_deg == doctest::Approx(deg(se_b / (1.0 + 0.625 * 0.625))).epsilon(1e-12));
  CHECK(f.cohesion_se_kPa ==
        doctest::Approx(s * std::sqrt(1.0 / 3.0 + 90000.0 / 80000.0)).epsilon(1e-12));
  // sum x tau = 7000 + 57000 + 160000, sum x^2 = 350000.
  CHECK(f.origin_phi_deg == doctest::Approx(deg(std::atan(224000.0 / 350000.0))).epsilon(1e-12));
}

TEST_CASE("envelope: a negative cohesion is kept as it comes, beside the line through 0") {
  // tau = -20 + 0.6 sigma_n: the strength grows faster than the stress.
  const EnvelopeFit f = fit_envelope({{100, 40}, {200, 100}, {300, 160}});
  CHECK(f.cohesion_kPa == doctest::Approx(-20.0).epsilon(1e-12));
  CHECK(f.phi_deg == doctest::Approx(deg(std::atan(0.6))).epsilon(1e-12));
  CHECK(f.origin_phi_deg < f.phi_deg);
}

TEST_CASE("envelope: two stresses, a stress given twice, or a bad stress are refused") {
  CHECK_THROWS_AS(fit_envelope({{100, 60}, {300, 160}}), EnvelopeError);
  CHECK_THROWS_AS(fit_envelope({}), EnvelopeError);
  CHECK_THROWS_AS(fit_envelope({{100, 60}, {100, 61}, {100, 62}}), EnvelopeError);
  CHECK_THROWS_AS(fit_envelope({{100, 60}, {300, 160}, {300, 170}}), EnvelopeError);
  CHECK_THROWS_AS(fit_envelope({{0, 0}, {300, 160}, {500, 250}}), EnvelopeError);
  CHECK_THROWS_AS(fit_envelope({{100, NAN}, {300, 160}, {500, 250}}), EnvelopeError);
  CHECK_NOTHROW(fit_envelope({{100, 60}, {300, 160}, {500, 250}}));
}

TEST_CASE("envelope: the laboratory's glass beads, as docs/CALIBRATION.md quotes them") {
  // Dove & Jarrett (2002) via the paper: phi_ds at 100, 300 and 500 kPa; tau = sigma_n tan phi.
  auto points = [](const double(&phi)[3]) {
    std::vector<EnvelopePoint> p;
    const double stress[] = {100, 300, 500};
    for (int k = 0; k < 3; ++k)
      p.push_back({stress[k], stress[k] * std::tan(phi[k] * std::numbers::pi / 180.0)});
    return p;
  };
  const EnvelopeFit peak = fit_envelope(points({35.6, 32.2, 30.1}));
  CHECK(peak.phi_deg == doctest::Approx(28.62).epsilon(0.0002));
  CHECK(peak.cohesion_kPa == doctest::Approx(19.77).epsilon(0.0005));
  CHECK(peak.origin_phi_deg == doctest::Approx(30.81).epsilon(0.0002));
  const EnvelopeFit critical = fit_envelope(points({21.8, 23.3, 21.3}));
  CHECK(critical.phi_deg == doctest::Approx(21.17).epsilon(0.0003));
  CHECK(critical.cohesion_kPa == doctest::Approx(5.17).epsilon(0.002));
  CHECK(critical.origin_phi_deg == doctest::Approx(21.83).epsilon(0.0003));
}
