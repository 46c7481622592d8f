#include "material.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "errors.hpp"

namespace shearbox {

double youngs_modulus(const Material& m) { return 2.0 * m.shear_modulus * (1.0 + m.poisson); }

namespace {
// A material with a constant left at kUnset is a setup error, not a run on NaN forces.
void require_set(const Material& m) {
  const struct {
    const char* name;
    double value;
  } constants[] = {{"density", m.density},
                   {"shear_modulus", m.shear_modulus},
                   {"poisson", m.poisson},
                   {"friction", m.friction},
                   {"wall_friction", m.wall_friction},
                   {"rolling_friction", m.rolling_friction},
                   {"damping_ratio_normal", m.damping_ratio_normal},
                   {"damping_ratio_shear", m.damping_ratio_shear}};
  for (const auto& c : constants)
    if (std::isnan(c.value)) throw InvalidSetup(std::string("material.") + c.name + " is unset");
}

ContactCoefficients make(double e_star, double g_star, const Material& m, double friction) {
  require_set(m);
  ContactCoefficients c;
  c.kn_coef = 2.0 * e_star;
  c.kt_coef = 8.0 * g_star;
  // 2 beta sqrt(m* k) with k = coef sqrt(R* delta): pull sqrt(coef) out so one sqrt per contact
  // serves both dashpots.
  c.cn_coef = 2.0 * m.damping_ratio_normal * std::sqrt(c.kn_coef);
  c.ct_coef = 2.0 * m.damping_ratio_shear * std::sqrt(c.kt_coef);
  c.friction = friction;
  c.rolling_friction = m.rolling_friction;
  c.rolling_damping_coef = 2.0 * m.rolling_damping_ratio;
  return c;
}
}  // namespace

ContactCoefficients pair_coefficients(const Material& m) {
  const double e = youngs_modulus(m);
  const double nu = m.poisson;
  return make(e / (2.0 * (1.0 - nu * nu)), m.shear_modulus / (2.0 * (2.0 - nu)), m, m.friction);
}

ContactCoefficients wall_coefficients(const Material& m) {
  const double e = youngs_modulus(m);
  const double nu = m.poisson;
  return make(e / (1.0 - nu * nu), m.shear_modulus / (2.0 - nu), m, m.wall_friction);
}

double critical_step(double mass, double k) {
  // The springs' bound with the dashpots implicit on the split masses (contact_law.hpp,
  // docs/NUMERICS.md §1). Per mode, symplectic Euler with the dashpot as the factor
  // a ~ e^(-g) on the start-of-step velocity (implicit_dashpot) is stable for
  // (w dt)^2 < 2 (1 + a), w = sqrt(k / m_eff); a lies in (0, 1) whatever the damping, so
  // dt < sqrt(2) / w always holds.
  // Stiffest modes of the smallest disks (mass m) at stiffness k:
  //  - normal, a pair of smallest disks: m_eff = m / 2, sqrt(2) / w = sqrt(m / k);
  //  - tangential with rolling, same pair: 1/m_eff = 1/m_i + 1/m_j + r_i^2/I_i + r_j^2/I_j = 6/m,
  //    sqrt(2) / w = sqrt(m / (3 k)), the smaller.
  // The usual bare 2 sqrt(m / k) (MODEL.md §4.2) is 3.5x larger.
  return std::sqrt(mass / (3.0 * k));
}

double stiffness_floor(const Material& m, double r_max, double ratio) {
  // kn = kn_coef sqrt(R* delta) at delta = ratio * r_max.
  return std::max(wall_coefficients(m).kn_coef * r_max * std::sqrt(ratio),
                  pair_coefficients(m).kn_coef * r_max * std::sqrt(0.5 * ratio));
}

}  // namespace shearbox
