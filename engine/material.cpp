#include "material.hpp"

#include <cmath>

namespace shearbox {

double youngs_modulus(const Material& m) { return 2.0 * m.shear_modulus * (1.0 + m.poisson); }

namespace {
ContactCoefficients make(double e_star, double g_star, const Material& m, double friction) {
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

}  // namespace shearbox
