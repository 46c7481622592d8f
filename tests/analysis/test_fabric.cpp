// MODEL.md §7.4: contacts sampled from known E(theta), fn(theta), fs(theta) give back the
// coefficients, and the stress rebuilt from them matches the direct average of eq. 1.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/fabric.hpp"

using namespace shearbox;

TEST_CASE("anisotropy coefficients are recovered from sampled contacts") {
  const double pi = std::numbers::pi;
  const double a = 0.3, an = 0.4, as = 0.25, aw = 0.02, f0 = 50.0, l0 = 0.7e-3;
  const double ta = rad(40.0), tn = rad(35.0), ts = rad(50.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<ContactSample> c;
  const int n = 200000;
  while (static_cast<int>(c.size()) < n) {
    // Rejection sampling of theta on [0, 2pi) from E(theta).
    const double th = 2.0 * pi * u01(rng);
    if (u01(rng) * (1.0 + a) > 1.0 + a * std::cos(2.0 * (th - ta))) continue;
    const Vec2 nrm{std::cos(th), std::sin(th)};
    const double fn = f0 * (1.0 + an * std::cos(2.0 * (th - tn)));
    const double fs = f0 * (aw - as * std::sin(2.0 * (th - ts)));
    // fabric.cpp's shear force is the one on the partner along t, i.e. -ft.
    c.push_back({0, 1, {0.5e-3, 0.0}, nrm, l0 * nrm, fn, -fs});
  }
  const Window w{0.0, 1e-3, -1e-3, 1e-3};
  const Anisotropy r = fit_anisotropy(c, w, 1.0);
  // Sampling error of a 36-bin density fit with N contacts: ~ sqrt(2 / N) ~ 0.003; forces are
  // exact functions of theta, so only the bin width (10 deg) smooths them: cos 2x over a bin
  // averages to sinc(10 deg) = 0.995 of the peak.
  CHECK(r.contacts == static_cast<std::size_t>(n));
  CHECK(r.a == doctest::Approx(a).scale(0.0).epsilon(0.03));
  CHECK(r.a_n == doctest::Approx(an).scale(0.0).epsilon(0.01));
  CHECK(r.a_s == doctest::Approx(as).scale(0.0).epsilon(0.01));
  CHECK(r.a_w == doctest::Approx(aw).scale(0.0).epsilon(0.05));
  CHECK(deg(r.theta_a) == doctest::Approx(40.0).scale(0.0).epsilon(0.03));
  CHECK(deg(r.theta_n) == doctest::Approx(35.0).scale(0.0).epsilon(0.01));
  CHECK(deg(r.theta_s) == doctest::Approx(50.0).scale(0.0).epsilon(0.01));
  CHECK(r.l0 == doctest::Approx(l0).scale(0.0).epsilon(1e-9));  // rounding of a 2e5-term sum
  // The direct average (eq. 1) of the sample against the exact integral of the distributions,
  // sigma = m_v l0 int E(theta) (fn n + fs t) (x) n dtheta (fs on the partner along t), by
  // quadrature: they agree to the sampling error. The rebuilt stress against eqs. 4-6 evaluated
  // with the true coefficients: they agree to the fitting error.
  const Sym2 direct = average_stress(c, w, 1.0);
  const double mv = r.contact_density, p = 0.5 * mv * l0 * f0;
  Sym2 exact;
  const int q = 20000;
  for (int k = 0; k < q; ++k) {
    const double th = (k + 0.5) * 2.0 * pi / q, dth = 2.0 * pi / q;
    const double e = (1.0 + a * std::cos(2.0 * (th - ta))) / (2.0 * pi);
    const double fn = f0 * (1.0 + an * std::cos(2.0 * (th - tn)));
    const double fs = f0 * (aw - as * std::sin(2.0 * (th - ts)));
    const double nx = std::cos(th), ny = std::sin(th), tx = -ny, ty = nx;
    const double fx = fn * nx + fs * tx, fy = fn * ny + fs * ty;
    exact.xx += mv * l0 * e * fx * nx * dth;
    exact.yy += mv * l0 * e * fy * ny * dth;
    exact.xy += mv * l0 * e * 0.5 * (fx * ny + fy * nx) * dth;
  }
  const double sampling = 4.0 / std::sqrt(static_cast<double>(n)) * p;  // ~4 standard errors
  CHECK(std::abs(direct.xx - exact.xx) < sampling);
  CHECK(std::abs(direct.yy - exact.yy) < sampling);
  CHECK(std::abs(direct.xy - exact.xy) < sampling);
  const double cs = a * std::cos(2 * ta) + an * std::cos(2 * tn) + as * std::cos(2 * ts);
  const double sn = a * std::sin(2 * ta) + an * std::sin(2 * tn) + as * std::sin(2 * ts);
  const double fit = 0.01 * p;  // coefficients recovered to ~1 % above
  CHECK(std::abs(r.rebuilt_stress.xx - p * (1.0 + 0.5 * cs)) < fit * 3.0);
  CHECK(std::abs(r.rebuilt_stress.yy - p * (1.0 - 0.5 * cs)) < fit * 3.0);
  CHECK(std::abs(r.rebuilt_stress.xy - p * 0.5 * sn) < fit * 3.0);
  // Rebuilt against direct: the first-order formula leaves out products of the coefficients,
  // bounded by p a (a_n + a_s + a_w) (each neglected term integrates to at most that).
  const double bound = p * a * (an + as + aw) + sampling + 3.0 * fit;
  CHECK(std::abs(r.rebuilt_stress.xx - direct.xx) < bound);
  CHECK(std::abs(r.rebuilt_stress.yy - direct.yy) < bound);
  CHECK(std::abs(r.rebuilt_stress.xy - direct.xy) < bound);
}
