// Random job specs within the valid ranges of the field table (api/spec_fields.cpp), small enough
// to run in seconds: the fixed-seed fuzz of the stability suite (docs/STABILITY.md), shared by
// bench/stability and tests/stability.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "api/job_spec.hpp"
#include "engine/run_control.hpp"

namespace shearbox::fuzz {

// Fields drawn at random (log-uniform where the range spans decades), others left to preset D.
// The box stays small (<= 24 x 16 mm) and the test short (<= 0.4 mm) so each case is bounded.
inline nlohmann::json random_request(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  auto logu = [&](double lo, double hi) { return lo * std::pow(hi / lo, u01(rng)); };
  const char* presets[] = {"A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K"};
  nlohmann::json r;
  r["preset"] = presets[rng() % 11];
  r["seed"] = static_cast<std::int64_t>(rng() % 1000);
  const double d50 = uni(0.5, 1.0);
  r["specimen"] = {{"box_length_mm", uni(10.0, 24.0)},
                   {"box_height_mm", uni(9.0, 16.0)},
                   {"d50_mm", d50},
                   {"dmax_over_dmin", uni(1.0, 5.0)},
                   {"consolidation_friction", uni(0.0, 1.0)},
                   {"tooth_height_mm", uni(0.0, 1.0)},
                   {"tooth_pitch_mm", uni(0.3, 2.0)}};
  // [choice] The thickness in 60 % of cases: at the presets' b = 1 m most soft or highly
  // stressed specs are refused by the overlap estimate and never reach the engine.
  if (u01(rng) < 0.6) r["specimen"]["thickness_mm"] = logu(0.5, 1000.0);
  r["material"] = {{"friction", uni(0.0, 2.0)},
                   {"wall_friction", uni(0.0, 2.0)},
                   {"rolling_friction", u01(rng) < 0.3 ? 0.0 : uni(0.0, 1.0)},
                   {"damping_ratio_normal", uni(0.0, 1.0)},
                   {"damping_ratio_shear", uni(0.0, 1.0)},
                   {"poisson", uni(0.0, 0.49)},
                   {"shear_modulus_GPa", logu(0.1, 100.0)},
                   {"density_kg_m3", logu(500.0, 10000.0)}};
  const double max_u = uni(0.1, 0.4);
  r["test"] = {{"normal_stress_kPa", logu(1.0, 10000.0)},
               {"max_displacement_mm", max_u},
               {"inertial_number", logu(1e-4, 0.1)},
               {"record_interval_mm", uni(0.005, max_u)}};
  r["numerics"] = {{"time_step_safety", uni(0.05, 1.0)}};
  r["analysis"] = {
      {"snapshots_mm", {max_u}}, {"grid_dx_mm", uni(0.3, 2.0)}, {"grid_dy_mm", uni(0.3, 2.0)}};
  return r;
}

// The fuzz's bound on work per case (particle-steps): cases estimated above it are rejected by
// validation with the limit named, which is one of the outcomes under test.
inline JobLimits fuzz_limits() {
  JobLimits l;
  l.max_particle_steps = 1e8;
  return l;
}

// The run-time budget that goes with the limits, as the service sets it: no case can take more
// than this much work, whatever it does.
inline RunControl fuzz_control(const JobLimits& l) {
  RunControl c;
  c.max_particle_steps = l.run_budget();
  return c;
}

}  // namespace shearbox::fuzz
