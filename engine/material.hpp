// Material constants of the grains (SI units) and the contact coefficients derived from them.
#pragma once

#include <limits>

namespace shearbox {

// The value of an engine input that a job spec sets: the engine holds no default of its own for
// those (the shipped ones are the job spec table's, MODEL.md §10), and the caller sets every one.
// NaN, not a plausible number, so that one left unset cannot pass for a choice: the engine's
// range checks refuse it (World's constructor, pair_coefficients).
inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// What a request sets (kUnset until the caller sets it), and the engine's own rolling dashpot.
// Every field carries its unit.
struct Material {
  double density = kUnset;               // (unit: kg/m^3)
  double shear_modulus = kUnset;         // G of the grains (unit: Pa)
  double poisson = kUnset;               // nu (dimensionless)
  double friction = kUnset;              // particle–particle Coulomb coefficient mu
  double wall_friction = kUnset;         // particle–wall Coulomb coefficient
  double rolling_friction = kUnset;      // mu_r (dimensionless); 0 switches the rolling model off
  double damping_ratio_normal = kUnset;  // beta_n, fraction of critical
  double damping_ratio_shear = kUnset;   // beta_t, fraction of critical
  // Rolling dashpot ratio eta_r of Ai et al. (2011) model C. [choice] 0.3: their recommended value,
  // which damps rocking of a disk on a flat in a few cycles without slowing quasi-static rolling.
  double rolling_damping_ratio = 0.3;
};

// Coefficients of one kind of contact (particle–particle or particle–wall), precomputed so the
// contact loop multiplies instead of dividing. MODEL.md §3.1 (pairs) and §3.5 (walls).
struct ContactCoefficients {
  double kn_coef = 0.0;  // kn = kn_coef * sqrt(R* delta), kn_coef = 2 E*
  double kt_coef = 0.0;  // kt = kt_coef * sqrt(R* delta), kt_coef = 8 G*
  double cn_coef = 0.0;  // c_n = cn_coef * sqrt(m* sqrt(R* delta)) = 2 beta_n sqrt(m* kn)
  double ct_coef = 0.0;  // c_t = ct_coef * sqrt(m* sqrt(R* delta)) = 2 beta_t sqrt(m* kt)
  double friction = 0.0;
  double rolling_friction = 0.0;
  double rolling_damping_coef = 0.0;  // 2 eta_r: C_r = 2 eta_r sqrt(I_r k_r)
};

// Particle–particle: identical materials, E* = E / (2 (1 - nu^2)), G* = G / (2 (2 - nu)).
// Both throw InvalidSetup naming a constant left unset (kUnset), so a World never runs one.
ContactCoefficients pair_coefficients(const Material& m);
// Particle–rigid wall: E* = E / (1 - nu^2), G* = G / (2 - nu).
ContactCoefficients wall_coefficients(const Material& m);
// Young's modulus E = 2 G (1 + nu).
double youngs_modulus(const Material& m);

// The stability bound of the stiffest modes of a disk of `mass` at contact stiffness `stiffness`
// (docs/NUMERICS.md §1): the springs' bound, the dashpots being implicit (contact_law.hpp); the
// tangential-rotational pair mode is the faster one. World's automatic step and the spec's work
// estimate share it.
double critical_step(double mass, double stiffness);
// The stiffness floor of the automatic step while no contact is loaded: a wall contact of the
// largest disk (R* = r) and a pair of the largest disks (R* = r/2), both at overlap
// ratio x r_max.
double stiffness_floor(const Material& m, double r_max, double ratio);

}  // namespace shearbox
