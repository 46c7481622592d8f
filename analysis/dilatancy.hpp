// Dilatancy and non-coaxiality from a window strain increment and the window stress
// (MODEL.md §7.3, paper eqs. 12-17, 24, 39-49). Angles in radians; NaN where the increment
// has no shear (d gamma = 0) and the angle is undefined.
#pragma once

#include "analysis/tensor2.hpp"
#include "analysis/window_stress.hpp"

namespace shearbox {

struct Dilatancy {
  double d_eps = 0.0;    // volumetric increment d e_1 + d e_2 (compression positive)
  double d_gamma = 0.0;  // maximum shear increment d e_1 - d e_2
  double angle1 = 0.0;   // direction of the major principal increment d e_1, (-pi/2, pi/2]
  double psi = 0.0;      // sin(psi) = -d eps / d gamma (dilation positive)
  double delta = 0.0;    // non-coaxiality: from sigma_1's direction to d e_1's, (-pi/2, pi/2]
  double c = 0.0;        // Gutierrez-Ishihara c = cos(2 delta)
  double A = 0.0;        // nominal dilation angle, sin(A) = c sin(psi)
  double eta = 0.0;      // sin(eta) = -d e_yy / (d gamma / 2)
  double alpha = 0.0;    // sin(alpha) = sin(eta) - sin(psi)
  double theta_C = 0.0;  // Mohr-Coulomb band orientation (phi_ps - beta) / 2
  double theta_R = 0.0;  // Roscoe band orientation (psi - alpha) / 2
};

Dilatancy dilatancy(const Sym2& strain_increment, const StressState& stress);

// Extended Rowe flow rule: the phi_ps it predicts,
// tan(pi/4 + phi_ps/2) = tan(pi/4 + phi_crit/2) tan(pi/4 + A/2).
double rowe_phi_ps(double phi_crit, double A);
// Davis: tan(phi_ds) = sin(phi_ps) cos(psi) / (1 - sin(phi_ps) sin(psi)) (paper eq. 38).
double davis_phi_ds(double phi_ps, double psi);
// Its general form sin(phi_ps) = tan(phi_ds) / (cos(beta) + sin(beta) tan(phi_ds)), solved for
// phi_ps; with beta = psi it is eq. 38 inverted.
double davis_general_phi_ps(double phi_ds, double beta);

}  // namespace shearbox
