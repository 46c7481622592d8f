// The job spec (MODEL.md §10): the one request shape of the API and the command line, as value
// types in the lab's units (named in the fields). Every field's default, unit and allowed range
// are in one table (api/spec_fields.*) that the defaults, validation, the mapping to the engine
// and the docs read from; these types hold values only.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/direct_shear.hpp"

namespace shearbox {

// The groups' members start unset (kUnset, as the engine's inputs do): a JobSpec's constructor
// sets every one from the field table, and a group made on its own holds no plausible value.
struct SpecimenSpec {
  double box_length_mm = kUnset;
  double box_height_mm = kUnset;
  double d50_mm = kUnset;
  double dmax_over_dmin = kUnset;
  double consolidation_friction = kUnset;
  double growth_friction = kUnset;
  // Percent; when given the preparation reaches it (docs/SCENE.md "Preparation to a density")
  // and the two frictions above are not used (a request may not give them with it; the result
  // reports the ones the search chose).
  std::optional<double> relative_density;
  double thickness_mm = kUnset;
  double tooth_height_mm = kUnset;
  double tooth_pitch_mm = kUnset;
};

struct MaterialSpec {
  double density_kg_m3 = kUnset;
  double shear_modulus_GPa = kUnset;
  double poisson = kUnset;
  double friction = kUnset;
  double wall_friction = kUnset;
  double rolling_friction = kUnset;
  double damping_ratio_normal = kUnset;
  double damping_ratio_shear = kUnset;
};

struct TestSpec {
  double normal_stress_kPa = kUnset;
  double max_displacement_mm = kUnset;
  double inertial_number = kUnset;
  // When given, the lower box moves at this speed and inertial_number is what it implies.
  std::optional<double> shear_velocity_mm_per_min;
  double record_interval_mm = kUnset;
};

// The shipped time-step safety of generation and consolidation (MODEL.md §4.3).
inline constexpr double kShippedTimeStepSafety = 0.5;
// The shipped shearing-stage safety (docs/NUMERICS.md §1), chosen by the paired error study
// (docs/BENCHMARKS.md), at every size ratio: with the dashpots integrated over the step, narrow
// packings no longer heat at it (docs/STABILITY.md §5).
inline constexpr double kShippedShearTimeStepSafety = 0.8;

struct NumericsSpec {
  double time_step_safety = kUnset;
  // The shearing stage's safety; time_step_safety then applies to generation and consolidation
  // only (a cached specimen is reused across it). null: the same as time_step_safety.
  // parse_job_spec and preset_spec resolve it when a request does not give it (to
  // kShippedShearTimeStepSafety at the shipped time_step_safety, to null at
  // any other), so a normalised spec carries the value that runs; a spec built in code without
  // them shears at time_step_safety.
  std::optional<double> shear_time_step_safety;
  double threads = 0;  // integer-valued; 0 = automatic_threads()
};

struct AnalysisSpec {
  double window_height_mm = kUnset;
  double grid_dx_mm = kUnset;
  double grid_dy_mm = kUnset;
  std::vector<double> snapshots_mm;
  bool window = false, anisotropy = false, strain_field = false, bands = false;
};

struct JobSpec {
  // Every field at the table's default (spec_fields()): what a request without a preset and
  // without the field gets.
  JobSpec();
  std::optional<std::string> preset;
  std::string label;
  double seed = 0;  // integer-valued
  SpecimenSpec specimen;
  MaterialSpec material;
  TestSpec test;
  NumericsSpec numerics;
  AnalysisSpec analysis;
};

// One offending field: a JSON pointer into the request and what is wrong with it.
struct FieldError {
  std::string pointer;
  std::string message;
};

// The request was rejected; nothing runs. Each error names the field, the value and the limit.
class SpecError : public std::runtime_error {
 public:
  explicit SpecError(std::vector<FieldError> errors);
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

// Hard limits enforced at submission (api/job_spec.cpp says why each is where it is).
struct JobLimits {
  std::size_t max_particles = 50'000;
  double max_particle_steps = 2e11;  // the estimate's limit at submission
  // The work a run may really take before it stops with stage_limit (RunControl's budget).
  // [choice] Twice the submission limit: the estimate (estimated_particle_steps) can be short by
  // a slow consolidation or a shrinking step, and a run near the limit should not be lost to
  // that, while a run that consolidates for ever still stops within a known time.
  double run_budget_factor = 2.0;
  double run_budget() const { return run_budget_factor * max_particle_steps; }
};

// Presets A–K of Table 1 (MODEL.md §2.3), as full specs.
const std::vector<std::string>& preset_names();
JobSpec preset_spec(const std::string& name);  // throws std::out_of_range for an unknown name

// Validates a request (preset -> request overrides) and returns the normalised spec.
JobSpec parse_job_spec(const nlohmann::json& request, const JobLimits& limits = {});
// A spec stored by the service (a normalised one, possibly of an older version): parsed with the
// meaning it had when it was stored.
JobSpec parse_stored_job_spec(nlohmann::json stored, const JobLimits& limits = {});
nlohmann::json to_json(const JobSpec& spec);

// What the engine runs, in SI units.
DirectShearSetup to_setup(const JobSpec& spec);
// Engine threads for numerics.threads = 0: one per 4 000 particles, within [1, cores].
int automatic_threads(std::size_t particles);
// Inertial number I = gamma_dot d50 sqrt(rho / sigma), gamma_dot = v / (10 d50) (MODEL.md §5.4)
// and its inverse.
double shear_velocity_for(const JobSpec& spec);  // m/s
double inertial_number_of(const JobSpec& spec);
// Estimated largest overlap / smallest radius of a run (Hertz at a force-chain load), for the
// submission check that refuses specimens the engine cannot hold.
double estimated_overlap_ratio(const JobSpec& spec);
// Steps of generation and consolidation together, which end on a criterion: 0.49e5 for preset
// D on the 44 x 28 mm box and 0.79e5 at full size (the run's steps less its displacement over
// the box speed times its reported step); an earlier estimate gave 0.3-1.5e5 over the presets.
// The run-time limit takes the bound, the eta the typical figure.
constexpr double kPrepStepsBound = 2e5;
constexpr double kPrepStepsTypical = 1e5;
// Preparations a run makes: one, or up to the engine's max_preparation_tries for a target
// relative density, typically three (docs/SCENE.md).
double expected_preparations(const JobSpec& spec);
double max_preparations(const JobSpec& spec);
// [choice] A requested relative density is reached within this many points (the issue's +-3).
inline constexpr double kRelativeDensityTolerance = 3.0;
inline constexpr double kRelativeDensityMax = 150.0;
// Estimated steps of the shearing stage: max displacement / (shear velocity x its step).
double estimated_shear_steps(const JobSpec& spec);
// Estimated engine work (particle-steps) of a run, for the run-time limit.
double estimated_particle_steps(const JobSpec& spec);

}  // namespace shearbox
