// The failure envelope of a test series (ASTM D3080, ISO 17892-10, BS 1377-7): a laboratory
// shears three or more specimens of one material at different normal stresses and reports the
// Mohr-Coulomb line through (sigma_n, tau) as an effective cohesion c' and friction angle phi'.
//
//   tau = c' + sigma_n tan(phi')                                   (ordinary least squares)
//   tau = sigma_n tan(phi'_0)                                      (least squares through 0)
//
// Pure functions on values; docs/ANALYSIS.md "Failure envelope" gives the formulas in full.
#pragma once

#include <stdexcept>
#include <vector>

namespace shearbox {

// One specimen of the series: the normal stress it was sheared at and its shear strength.
struct EnvelopePoint {
  double normal_stress_kPa;
  double shear_stress_kPa;
};

// The least-squares line and its quality. With n points the residual variance is
// s^2 = SSR / (n - 2); the standard errors are those of the slope b and intercept a of
// ordinary least squares (s / sqrt(Sxx) and s sqrt(1/n + xbar^2 / Sxx)); phi's follows from the
// slope's by the delta method, se(phi) = se(b) / (1 + b^2), in degrees.
struct EnvelopeFit {
  double phi_deg;          // atan(b)
  double cohesion_kPa;     // a, reported as it comes (negative when the data say so)
  double r2;               // 1 - SSR / SST; 1 for a line that passes through every point
  double phi_se_deg;       // standard error of phi_deg
  double cohesion_se_kPa;  // standard error of cohesion_kPa
  double origin_phi_deg;   // the line through the origin: atan(sum x tau / sum x^2)
};

// The series cannot be fitted: fewer than kMinEnvelopePoints points or a normal stress given
// twice (a series shears each specimen at its own stress). The message names the rule.
class EnvelopeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Three points, as the standards ask for, so that the two-parameter line has a residual to
// judge it by (n - 2 >= 1).
inline constexpr std::size_t kMinEnvelopePoints = 3;

// Throws EnvelopeError as above, and for a stress that is not finite and positive.
EnvelopeFit fit_envelope(const std::vector<EnvelopePoint>& points);

}  // namespace shearbox
