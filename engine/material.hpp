// Material constants of the grains (SI units) and the contact coefficients derived from them.
#pragma once

namespace shearbox {

// What a request sets. Every field carries its unit.
struct Material {
  double density = 2650.0;            // (unit: kg/m^3)
  double shear_modulus = 29e9;        // G of the grains (unit: Pa)
  double poisson = 0.3;               // nu (dimensionless)
  double friction = 0.5;              // particle–particle Coulomb coefficient mu
  double wall_friction = 0.9;         // particle–wall Coulomb coefficient
  double rolling_friction = 0.0;      // mu_r (dimensionless); 0 switches the rolling model off
  double damping_ratio_normal = 1.0;  // beta_n, fraction of critical
  double damping_ratio_shear = 1.0;   // beta_t, fraction of critical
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
ContactCoefficients pair_coefficients(const Material& m);
// Particle–rigid wall: E* = E / (1 - nu^2), G* = G / (2 - nu).
ContactCoefficients wall_coefficients(const Material& m);
// Young's modulus E = 2 G (1 + nu).
double youngs_modulus(const Material& m);

// The explicit (symplectic Euler) stability bound of the stiffest damped modes of a disk of
// `mass` at contact stiffness `stiffness` (docs/NUMERICS.md §1): the smaller of the normal and
// the tangential-rotational mode. World's automatic step and the spec's work estimate share it.
double damped_critical_step(const Material& m, double mass, double stiffness);
// The stiffness floor of the automatic step while no contact is loaded: a wall contact of the
// largest disk (R* = r) and a pair of the largest disks (R* = r/2), both at overlap
// ratio x r_max.
double stiffness_floor(const Material& m, double r_max, double ratio);

}  // namespace shearbox
