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

double damped_critical_step(const Material& m, double mass, double k) {
  // Explicit (symplectic Euler) stability bound of a damped oscillator: dt < (2 / w) (sqrt(1 +
  // z^2) - z), w = sqrt(k / m_eff), z = c / (2 sqrt(k m_eff)). Stiffest modes of the smallest
  // disks (mass m) at stiffness k (docs/NUMERICS.md derives both):
  //  - normal, a pair of smallest disks: m_eff = m* = m / 2, z = beta_n;
  //  - tangential with rolling, same pair: 1/m_eff = 1/m_i + 1/m_j + r_i^2/I_i + r_j^2/I_j = 6/m,
  //    z = beta_t sqrt(m* / m_eff) = beta_t sqrt(3).
  // Undamped this is sqrt(2 m / k) and 2 sqrt(m / (6 k)); the usual bare 2 sqrt(m / k)
  // (MODEL.md §4.2) is larger than both, and with beta = 1 about 9x the tangential bound.
  const double bn = m.damping_ratio_normal, bt = m.damping_ratio_shear * std::sqrt(3.0);
  const double normal = std::sqrt(2.0 * mass / k) * (std::sqrt(1.0 + bn * bn) - bn);
  const double tangential = 2.0 * std::sqrt(mass / (6.0 * k)) * (std::sqrt(1.0 + bt * bt) - bt);
  return std::min(normal, tangential);
}

double stiffness_floor(const Material& m, double r_max, double ratio) {
  // kn = kn_coef sqrt(R* delta) at delta = ratio * r_max.
  return std::max(wall_coefficients(m).kn_coef * r_max * std::sqrt(ratio),
                  pair_coefficients(m).kn_coef * r_max * std::sqrt(0.5 * ratio));
}

}  // namespace shearbox
