// Fabric and force anisotropy of the contacts in the window (MODEL.md §7.4, paper eqs. 2-7):
// second-order Fourier series fitted by least squares over angular bins of the contact normal.
#pragma once

#include <cstddef>
#include <vector>

#include "analysis/tensor2.hpp"
#include "analysis/window_stress.hpp"

namespace shearbox {

struct Anisotropy {
  // E(theta) = (1/2pi) [1 + a cos 2(theta - theta_a)]
  // fn(theta) = f0 [1 + a_n cos 2(theta - theta_n)]
  // fs(theta) = f0 [a_w - a_s sin 2(theta - theta_s)]
  double a = 0.0, a_n = 0.0, a_s = 0.0, a_w = 0.0;
  double theta_a = 0.0, theta_n = 0.0, theta_s = 0.0;  // (unit: rad), in (-pi/2, pi/2]
  double f0 = 0.0;                                     // mean normal force (unit: N)
  double l0 = 0.0;                                     // mean branch length (unit: m)
  double contact_density = 0.0;                        // m_v = Nc / V (unit: 1/m^3)
  std::size_t contacts = 0;
  // The binned data the series were fitted to, per bin of width pi/bins centred at
  // (k + 1/2) pi/bins (the rose diagrams): 2pi E_k, and the mean forces (NaN in a bin without
  // contacts, which the force fits leave out). Empty when there were fewer than 3 contacts.
  std::vector<double> bin_density, bin_normal_force, bin_shear_force;  // (units: -, N, N)
  // Paper eqs. 4-6, p = m_v l0 f0 / 2, first order in the coefficients:
  // sigma_xx,yy = p [1 +- (a cos 2theta_a + a_n cos 2theta_n + a_s cos 2theta_s) / 2],
  // sigma_xy = p (a sin 2theta_a + a_n sin 2theta_n + a_s sin 2theta_s) / 2.
  Sym2 rebuilt_stress;  // (unit: Pa), compression positive
};

// Centre of bin k of `bins` over the folded normal angles [0, 180) deg (the rose diagrams' bins).
inline double bin_centre_deg(std::size_t k, std::size_t bins) {
  return (static_cast<double>(k) + 0.5) * 180.0 / static_cast<double>(bins);
}

// Particle-particle contacts whose contact point lies in the window; normals folded into
// [0, pi) (the shear force keeps its sign under the fold: both n and t flip). The shear force
// is the tangential force a particle exerts on its partner along t = (-n.y, n.x) (see fabric.cpp).
// `bins` >= 4. Bins without contacts are left out of the force fits.
Anisotropy fit_anisotropy(const std::vector<ContactSample>& contacts, const Window& window,
                          double thickness, int bins = 36);

}  // namespace shearbox
