#include "analysis/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace shearbox {

namespace {

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

void check_points(const std::vector<EnvelopePoint>& points) {
  if (points.size() < kMinEnvelopePoints)
    throw EnvelopeError("an envelope needs at least " + std::to_string(kMinEnvelopePoints) +
                        " specimens at different normal stresses, got " +
                        std::to_string(points.size()));
  std::vector<double> stresses;
  for (const EnvelopePoint& p : points) {
    if (!std::isfinite(p.normal_stress_kPa) || p.normal_stress_kPa <= 0.0 ||
        !std::isfinite(p.shear_stress_kPa))
      throw EnvelopeError(
          "every point needs a finite positive normal stress and a finite shear "
          "stress");
    stresses.push_back(p.normal_stress_kPa);
  }
  std::sort(stresses.begin(), stresses.end());
  const auto twice = std::adjacent_find(stresses.begin(), stresses.end());
  if (twice != stresses.end())
    throw EnvelopeError("the normal stresses of a series must differ; " + std::to_string(*twice) +
                        " kPa is given twice");
}

}  // namespace

EnvelopeFit fit_envelope(const std::vector<EnvelopePoint>& points) {
  check_points(points);
  const double n = static_cast<double>(points.size());
  double sx = 0.0, sy = 0.0;
  for (const EnvelopePoint& p : points) {
    sx += p.normal_stress_kPa;
    sy += p.shear_stress_kPa;
  }
  const double xbar = sx / n, ybar = sy / n;
  // Centred sums: the stresses are hundreds of kPa, the raw sums of squares would lose digits.
  double sxx = 0.0, sxy = 0.0, syy = 0.0, sxx0 = 0.0, sxy0 = 0.0;
  for (const EnvelopePoint& p : points) {
    const double dx = p.normal_stress_kPa - xbar, dy = p.shear_stress_kPa - ybar;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
    sxx0 += p.normal_stress_kPa * p.normal_stress_kPa;
    sxy0 += p.normal_stress_kPa * p.shear_stress_kPa;
  }
  const double b = sxy / sxx;  // sxx > 0: the stresses differ (check_points)
  const double a = ybar - b * xbar;
  double ssr = 0.0;
  for (const EnvelopePoint& p : points) {
    const double r = p.shear_stress_kPa - (a + b * p.normal_stress_kPa);
    ssr += r * r;
  }
  const double s = std::sqrt(ssr / (n - 2.0));
  const double se_b = s / std::sqrt(sxx);
  EnvelopeFit fit{};
  fit.phi_deg = deg(std::atan(b));
  fit.cohesion_kPa = a;
  // A horizontal line through equal strengths has SST = SSR = 0: it passes through every point.
  fit.r2 = syy > 0.0 ? 1.0 - ssr / syy : 1.0;
  fit.phi_se_deg = deg(se_b / (1.0 + b * b));
  fit.cohesion_se_kPa = s * std::sqrt(1.0 / n + xbar * xbar / sxx);
  fit.origin_phi_deg = deg(std::atan(sxy0 / sxx0));
  return fit;
}

}  // namespace shearbox
