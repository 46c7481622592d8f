// MODEL.md §7.3: angles from constructed stress and strain-increment tensors.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "analysis/dilatancy.hpp"

using namespace shearbox;

namespace {
constexpr double kPi = std::numbers::pi;
Sym2 rotated(double major, double minor, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {major * c * c + minor * s * s, major * s * s + minor * c * c, (major - minor) * s * c};
}
}  // namespace

TEST_CASE("constructed tensors give the exact delta, psi, A, eta, alpha, beta, theta_C, theta_R") {
  const double a_sigma = rad(35.0), a_strain = rad(47.0);
  const StressState st = stress_state(rotated(250e3, 90e3, a_sigma));
  // Increment with d e1 = 2e-4, d e2 = -5e-4: d eps = -3e-4 (dilation), d gamma = 7e-4.
  const Sym2 de = rotated(2e-4, -5e-4, a_strain);
  const Dilatancy d = dilatancy(de, st);
  const double psi = std::asin(3.0 / 7.0);
  CHECK(d.psi == doctest::Approx(psi).epsilon(1e-12));
  CHECK(d.delta == doctest::Approx(a_strain - a_sigma).epsilon(1e-12));
  CHECK(d.c == doctest::Approx(std::cos(2.0 * (a_strain - a_sigma))).epsilon(1e-12));
  CHECK(std::sin(d.A) == doctest::Approx(d.c * std::sin(psi)).epsilon(1e-12));
  const double sin_eta = -de.yy / (0.5 * 7e-4);
  CHECK(std::sin(d.eta) == doctest::Approx(sin_eta).epsilon(1e-12));
  CHECK(std::sin(d.alpha) == doctest::Approx(sin_eta - std::sin(psi)).epsilon(1e-12));
  const double phi_ps = std::asin((250e3 - 90e3) / (250e3 + 90e3));
  const double beta = std::asin(std::cos(2.0 * a_sigma));
  CHECK(st.phi_ps == doctest::Approx(phi_ps).epsilon(1e-12));
  CHECK(st.beta == doctest::Approx(beta).epsilon(1e-12));
  CHECK(d.theta_C == doctest::Approx(0.5 * (phi_ps - beta)).epsilon(1e-12));
  CHECK(d.theta_R ==
        doctest::Approx(0.5 * (psi - std::asin(sin_eta - std::sin(psi)))).epsilon(1e-12));
}

TEST_CASE("delta wraps into (-90, 90) deg and coaxial tensors give delta 0, A = psi") {
  const StressState st = stress_state(rotated(2.0, 1.0, rad(80.0)));
  const Dilatancy far = dilatancy(rotated(1.0, -1.0, rad(-80.0)), st);  // 160 deg apart
  CHECK(deg(far.delta) == doctest::Approx(20.0).epsilon(1e-9));
  const Dilatancy co = dilatancy(rotated(1.0, -2.0, rad(80.0)), st);
  CHECK(co.delta == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(co.A == doctest::Approx(co.psi).epsilon(1e-12));
  // No shear in the increment: the angles are undefined, not invented.
  const Dilatancy none = dilatancy(Sym2{1e-4, 1e-4, 0.0}, st);
  CHECK(std::isnan(none.psi));
  CHECK(std::isnan(none.delta));
}

TEST_CASE("Davis' general relation reduces to eq. 38 when beta = psi, and Rowe's rule at A = 0") {
  for (double phi_ps_deg : {20.0, 30.0, 40.0})
    for (double psi_deg : {-5.0, 0.0, 10.0, 20.0}) {
      const double phi_ps = rad(phi_ps_deg), psi = rad(psi_deg);
      const double phi_ds = davis_phi_ds(phi_ps, psi);
      CHECK(davis_general_phi_ps(phi_ds, psi) == doctest::Approx(phi_ps).epsilon(1e-12));
    }
  // A = 0: the peak is the critical-state angle; A > 0 raises it.
  CHECK(rowe_phi_ps(rad(25.0), 0.0) == doctest::Approx(rad(25.0)).epsilon(1e-12));
  // tan(45 + phi/2) = tan(45 + 25/2) tan(45 + 10/2)
  const double expect =
      2.0 * (std::atan(std::tan(kPi / 4 + rad(12.5)) * std::tan(kPi / 4 + rad(5.0))) - kPi / 4);
  CHECK(rowe_phi_ps(rad(25.0), rad(10.0)) == doctest::Approx(expect).epsilon(1e-12));
  CHECK(rowe_phi_ps(rad(25.0), rad(10.0)) > rad(25.0));
}
