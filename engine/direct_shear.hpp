// The direct shear test scene (MODEL.md §2, §5): a box of two halves with sawtooth platens,
// generation by radius expansion, consolidation under a servo-controlled top platen, the friction
// switch, and shearing of the lower half with records of the boundary forces.
//
// Geometry (MODEL.md §1, §2.1): x to the right, y up, origin at the left end of the shear
// plane. The upper box (side walls at x = 0 and x = L above y = 0, with a flange on the right at
// y = 0) is fixed; the top platen (a sawtooth, teeth pointing down) moves vertically and rotates
// under the servo; the lower box (side walls at x = u and x = L + u below y = 0, a flange on the
// left at y = 0, a sawtooth floor, teeth pointing up) moves right by the shear displacement u.
// The flanges close the gaps that open between the halves at the shear plane as u grows.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "checkpoint.hpp"
#include "material.hpp"
#include "run_control.hpp"
#include "world.hpp"

namespace shearbox {

// Everything the scene needs, in SI units. api/ fills it from a validated job spec (to_setup);
// what a job spec sets starts unset here (kUnset, threads 0), so the one set of shipped values is
// the job spec table's (MODEL.md §10). The rest are the engine's own [choice]s.
struct DirectShearSetup {
  double box_length = kUnset;      // L (unit: m)
  double box_height = kUnset;      // H, both halves (unit: m)
  double thickness = kUnset;       // b (unit: m)
  double d50 = kUnset;             // (unit: m); diameters uniform by number in diameter_range()
  double dmax_over_dmin = kUnset;  // Dmin + Dmax = 2 d50
  double tooth_height = kUnset;    // sawtooth platens (unit: m)
  double tooth_pitch = kUnset;     // (unit: m)
  Material material;               // grains during shearing
  double consolidation_friction = kUnset;  // mu_p of Table 1 during consolidation
  // Friction on particle and wall contacts while the disks grow (docs/SCENE.md, "Preparation";
  // the job spec's growth_friction says why it is 0 by default).
  double growth_friction = kUnset;
  // The radius growth stops when the platen carries this fraction of normal_stress [choice].
  double growth_stress_fraction = 0.25;
  // > 0: prepare to this void ratio instead (docs/SCENE.md, "Preparation to a density"): the
  // preparation friction p (preparation_frictions) is searched until the consolidated
  // specimen's void ratio is within the tolerance; growth_friction and consolidation_friction
  // are then not used. A target no p in [0, kMaxPreparationFriction] reaches throws
  // PreparationOutOfReach.
  double target_void_ratio = 0.0;
  double target_void_ratio_tolerance = 0.0;
  double preparation_friction_guess = 1.0;  // where the search starts, in [0, 2]
  int max_preparation_tries = 8;
  double normal_stress = kUnset;     // sigma_n (unit: Pa)
  double max_displacement = kUnset;  // (unit: m)
  double shear_velocity = kUnset;    // lower box speed (unit: m/s), > 0
  double record_interval = kUnset;   // (unit: m)
  std::vector<double> snapshots;     // shear displacements to snapshot at (unit: m)
  double time_step_safety = kUnset;  // generation and consolidation (MODEL.md §4.3)
  // > 0: the shearing stage's time-step safety; generation and consolidation keep
  // time_step_safety. It is not part of specimen_key(), so one consolidated specimen can be
  // sheared at several steps (the paired error study, docs/BENCHMARKS.md).
  double shear_time_step_safety = 0.0;
  int threads = 0;         // unset: the World refuses fewer than 1
  std::uint64_t seed = 0;  // the caller's: every value is a valid seed, so none marks it unset
  // [choice] Area fraction the particle count is chosen for (the consolidated specimen then fills
  // about the box height): N = phi L H / mean disk area.
  double target_area_fraction = 0.82;
  // Equilibrium criterion of consolidation (MODEL.md §5.2): stress within 1 % of target
  // and mean unbalanced force / mean contact force below 1e-3, held for `hold_steps` steps.
  double equilibrium_stress_tolerance = 0.01;
  double equilibrium_unbalanced_ratio = 1e-3;
  std::int64_t equilibrium_hold_steps = 500;
  // [choice] The second way to equilibrium (docs/SCENE.md, "Consolidation"): the stress held
  // within tolerance for plateau_steps while the platen moved less than plateau_height_change of
  // the specimen height and the unbalanced ratio stayed below plateau_unbalanced_ratio. An
  // ordered near-equal specimen under friction 0.3 (preset E) holds its stress and height while a
  // few sliding contacts keep the unbalanced ratio at 0.002-0.003 for ever. 100 000 steps:
  // longer than any preset's consolidation that meets the first criterion (at most 63 500
  // steps at full size, preset A, measured), so the plateau decides only where that one never
  // would.
  std::int64_t plateau_steps = 100'000;
  double plateau_height_change = 1e-4;
  double plateau_unbalanced_ratio = 1e-2;
  std::int64_t max_consolidation_steps = 3'000'000;
  double servo_gain = 0.5;             // alpha of MODEL.md §5.3
  double servo_integral_steps = 50.0;  // integral time constant of the platen servo (steps)
  // [choice] A record whose energy residual exceeds this fraction of the work done so far (or of
  // the kinetic + elastic energy at the first record, early on) stops the run as numerically
  // unstable: past the stable step a sheared packing heats without blowing up, friction capping
  // the forces, and only the energy balance shows it (docs/STABILITY.md: at 1.5x the bound the
  // residual passes 0.68 within 0.2 mm). The accounting itself is approximate in violent flow
  // (dashpot power at the step's start velocity): 0.17 measured at I = 0.1 on a 16 x 11 mm box,
  // below 1 % at the defaults; hence 0.25.
  double max_energy_residual = 0.25;
};

// The one knob of a preparation to a density, p in [0, 2], as two frictions: up to 1 the
// growth is frictionless and p is the consolidation friction; beyond, consolidation is at 1 and
// p - 1 acts during the growth too. e grows with p: from the densest preparation (p = 0) to the
// loosest (p = 2), the limits of relative density (analysis/relative_density.hpp).
inline constexpr double kMaxPreparationFriction = 2.0;
// The preparation protocol's version, in every result (docs/SCENE.md): 1 grew the disks on a
// jittered grid with mu_p on; 2 places them at random and grows them frictionless.
inline constexpr int kPreparationVersion = 2;
struct PreparationFrictions {
  double growth, consolidation;
};
PreparationFrictions preparation_frictions(double p);

// One record of the shearing stage (MODEL.md §5.5, §6): forces on the bodies, platen motion.
struct ShearRecord {
  // Forces and the coordination number are means over the steps since the previous record.
  double displacement;           // u (unit: m)
  double shear_force;            // horizontal force on the upper box incl. the platen (unit: N)
  double shear_force_lower;      // minus the horizontal force on the lower box (unit: N)
  double normal_force;           // vertical force on the platen (unit: N)
  double vertical_displacement;  // platen rise since the start of shearing, + = dilation (m)
  double platen_rotation;        // since the start of shearing, counter-clockwise (unit: rad)
  double coordination_number;
  // Energy accounts of the shearing stage up to this record (unit: J), docs/NUMERICS.md §8:
  // boundary_work = (kinetic + elastic) + dissipation, each counted from the first record.
  double boundary_work = 0.0, kinetic_energy = 0.0, elastic_energy = 0.0;
  double normal_dissipation = 0.0, tangential_dissipation = 0.0, rolling_dissipation = 0.0;
};

// Energy residual of record q counted from the first record (unit: J): work in minus the change
// of kinetic + elastic energy minus what was dissipated (docs/NUMERICS.md §8).
double energy_residual(const ShearRecord& first, const ShearRecord& q);

// Particle state at a requested displacement, with the marked columns (MODEL.md §5.4).
struct ShearSnapshot {
  double displacement;  // (unit: m)
  std::vector<double> x, y, theta;
};

struct DirectShearResult {
  SpecimenState specimen;
  std::vector<ShearRecord> records;
  std::vector<ShearSnapshot> snapshots;
  std::vector<std::int8_t> column;  // marked column 0..15 per particle, -1 unmarked
  // Initial state of each particle at the start of shearing (the reference configuration).
  std::vector<double> x0, y0, theta0, radius;
  std::int64_t steps = 0;  // all stages
  std::int64_t shear_steps = 0;
  double time_step = 0.0;          // during shearing (unit: s)
  double max_overlap_ratio = 0.0;  // largest seen during shearing
  // Kinetic + elastic energy at the first record (unit: J), the zero of the records' balance.
  double initial_energy = 0.0;
  // Largest |energy residual| over the records relative to the largest energy in play: the
  // stage's boundary work (largest |work| up to any record), or the stored energy at the first
  // record if that is larger (docs/NUMERICS.md §8).
  double energy_balance_error = 0.0;
  // The specimen came from a SpecimenCache (generation and consolidation skipped).
  bool specimen_from_cache = false;
  double wall_time = 0.0;             // (unit: s)
  double particle_steps_per_s = 0.0;  // shearing stage
};

// What measurements inside the sample (analysis/) see of the shearing stage: the world at each
// record, after the record's boundary values were taken. The engine knows nothing of what they
// compute; a run without an observer does no such work.
class ShearObserver {
 public:
  virtual ~ShearObserver() = default;
  // Once, at the start of shearing: the reference configuration (the world at u = 0).
  virtual void on_shear_start(const World& world) = 0;
  // At every record k (the k-th element of DirectShearResult::records), shear displacement u (m).
  virtual void on_record(const World& world, std::size_t k, double u) = 0;
};

// The diameters of the size distribution (MODEL.md §2.2): uniform by number in [d_min, d_max]
// with d_min + d_max = 2 d50 and d_max = dmax_over_dmin d_min, in the unit of d50.
struct DiameterRange {
  double d_min, d_max;
};
inline DiameterRange diameter_range(double d50, double dmax_over_dmin) {
  const double d_min = 2.0 * d50 / (1.0 + dmax_over_dmin);
  return {d_min, d_min * dmax_over_dmin};
}

// Runs the whole test. Returns nothing when cancelled; throws NumericalInstability or
// StageLimitExceeded when the run fails. With a cache, a specimen stored under the setup's
// specimen_key() is restored instead of generated and consolidated, and a new one is stored:
// the results are the same, bit for bit (tests/scene/test_specimen_cache.cpp).
std::optional<DirectShearResult> run_direct_shear(const DirectShearSetup& setup,
                                                  const RunControl& control,
                                                  ShearObserver* observer = nullptr,
                                                  SpecimenCache* cache = nullptr);

// Everything that determines the consolidated specimen, as text: geometry, sizes, material,
// consolidation friction, normal stress, numerics, seed, the equilibrium criterion and the
// engine's fingerprint. Not in it: what only the shearing stage uses (friction after the switch,
// wall friction, speed, displacement, records, snapshots).
std::string specimen_key(const DirectShearSetup& setup);

// Number of particles the setup generates (for limits checked before a run).
std::size_t direct_shear_particle_count(const DirectShearSetup& setup);

}  // namespace shearbox
