#include "dilatancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace shearbox {

namespace {
double asin_clamped(double v) { return std::asin(std::clamp(v, -1.0, 1.0)); }
}  // namespace

Dilatancy dilatancy(const Sym2& de, const StressState& stress) {
  Dilatancy d;
  const Principal p = principal(de);
  d.d_eps = p.major + p.minor;
  d.d_gamma = p.major - p.minor;
  d.angle1 = p.angle;
  // MODEL.md §7.3 angles; the band orientations use the stress at the same record.
  d.theta_C = 0.5 * (stress.phi_ps - stress.beta);
  if (!(d.d_gamma > 0.0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    d.psi = d.delta = d.c = d.A = d.eta = d.alpha = d.theta_R = nan;
    return d;
  }
  d.psi = asin_clamped(-d.d_eps / d.d_gamma);
  d.delta = wrap_axis_angle(p.angle - stress.angle1);
  d.c = std::cos(2.0 * d.delta);
  d.A = asin_clamped(d.c * std::sin(d.psi));
  const double sin_eta = -de.yy / (0.5 * d.d_gamma);
  d.eta = asin_clamped(sin_eta);
  d.alpha = asin_clamped(sin_eta - std::sin(d.psi));
  d.theta_R = 0.5 * (d.psi - d.alpha);
  return d;
}

double rowe_phi_ps(double phi_crit, double A) {
  const double q = std::numbers::pi / 4.0;
  return 2.0 * (std::atan(std::tan(q + 0.5 * phi_crit) * std::tan(q + 0.5 * A)) - q);
}

double davis_phi_ds(double phi_ps, double psi) {
  return std::atan(std::sin(phi_ps) * std::cos(psi) / (1.0 - std::sin(phi_ps) * std::sin(psi)));
}

double davis_general_phi_ps(double phi_ds, double beta) {
  const double t = std::tan(phi_ds);
  return asin_clamped(t / (std::cos(beta) + std::sin(beta) * t));
}

}  // namespace shearbox
