// The sampling window and the average stress inside it (MODEL.md §7.1, paper eq. 1).
#pragma once

#include <vector>

#include "analysis/tensor2.hpp"
#include "engine/world.hpp"

namespace shearbox {

// Axis-aligned window in the current configuration (unit: m). MODEL.md §7.1: symmetric about
// the shear plane, spanning the overlap u <= x <= L of the two halves.
struct Window {
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
  bool contains(Vec2 p) const { return p.x >= x_lo && p.x <= x_hi && p.y >= y_lo && p.y <= y_hi; }
  double area() const { return (x_hi - x_lo) * (y_hi - y_lo); }
};

// The window of height h at shear displacement u in a box of length L.
inline Window shear_window(double box_length, double height, double u) {
  return {u, box_length, -0.5 * height, 0.5 * height};
}

// sigma_ij = (1/V) sum_c f_i^c l_j^c over the contacts whose contact point lies in the window,
// f the force the first body exerts on its partner, l the branch vector from the first body's
// centre (to the partner's centre, or to the contact point at a wall), V = area x b; symmetrised.
// With f pushing the partner away along l this is compression positive, as MODEL.md §1 asks.
Sym2 average_stress(const std::vector<ContactSample>& contacts, const Window& window,
                    double thickness);

// What MODEL.md §7.1 derives from a stress tensor (compression positive).
struct StressState {
  Sym2 sigma;  // (unit: Pa)
  double sigma1 = 0.0, sigma2 = 0.0;
  double angle1 = 0.0;                // direction of sigma1 (unit: rad), in (-pi/2, pi/2]
  double s = 0.0, t = 0.0;            // (sigma1 + sigma2)/2, (sigma1 - sigma2)/2
  double ratio_ps = 0.0;              // t / s = sin(phi_ps)
  double ratio_ds = 0.0;              // sigma_xy / sigma_yy = tan(phi_ds)
  double phi_ps = 0.0, phi_ds = 0.0;  // (unit: rad)
  double beta = 0.0;                  // sin(beta) = (sigma_xx - sigma_yy) / (2 t) (unit: rad)
};
StressState stress_state(const Sym2& sigma);

}  // namespace shearbox
