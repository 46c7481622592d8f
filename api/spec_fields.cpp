#include "spec_fields.hpp"

#include <algorithm>
#include <sstream>
#include <type_traits>
#include <utility>

namespace shearbox {

namespace {

// A member of JobSpec reached through a chain of members, e.g.
// at<&JobSpec::specimen, &SpecimenSpec::d50_mm> for specimen.d50_mm: the fold
// (s .* ... .* Members) applies the pointers to members in turn.
template <auto... Members>
inline constexpr auto at = [] {
  using T = std::remove_cvref_t<decltype((std::declval<JobSpec&>().*....*Members))>;
  return SpecPlace<T>{[](JobSpec& s) -> T& { return (s.*....*Members); },
                      [](const JobSpec& s) -> const T& { return (s.*....*Members); }};
}();

// The same for the engine's setup, e.g. to<&DirectShearSetup::material, &Material::poisson>.
template <auto... Members>
inline constexpr SetupPlace to = [](DirectShearSetup& d) -> double& { return (d.*....*Members); };

std::string text_of(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

using SP = SpecimenSpec;
using MS = MaterialSpec;
using TS = TestSpec;
using NS = NumericsSpec;
using AS = AnalysisSpec;
using DS = DirectShearSetup;
// A row without a kind is a number.
constexpr FieldKind kInteger = FieldKind::integer, kNullable = FieldKind::nullable,
                    kBoolean = FieldKind::boolean;

// The specimen's rows. Ranges are [choice]s that keep a run physical and finishable; each says
// why in its description where it is not obvious.
void add_specimen_rows(std::vector<SpecField>& t) {
  t.push_back({.pointer = "/specimen/box_length_mm",
               .unit = kMm,
               .default_value = 88.0,
               .min = 5,
               .max = 200,
               .specimen = true,
               .description = "box length L",
               .place = at<&JobSpec::specimen, &SP::box_length_mm>,
               .setup = to<&DS::box_length>});
  t.push_back({.pointer = "/specimen/box_height_mm",
               .unit = kMm,
               .default_value = 56.0,
               .min = 4,
               .max = 150,
               .specimen = true,
               .description = "box height H, both halves",
               .place = at<&JobSpec::specimen, &SP::box_height_mm>,
               .setup = to<&DS::box_height>});
  t.push_back({.pointer = "/specimen/d50_mm",
               .unit = kMm,
               .default_value = 0.7,
               .min = 0.05,
               .max = 10,
               .specimen = true,
               .description = "median diameter (Dmin + Dmax = 2 d50)",
               .place = at<&JobSpec::specimen, &SP::d50_mm>,
               .setup = to<&DS::d50>});
  t.push_back({.pointer = "/specimen/dmax_over_dmin",
               .default_value = 3.0,
               .min = 1,
               .max = 5,
               .specimen = true,
               .description = "size ratio, diameters uniform by number",
               .place = at<&JobSpec::specimen, &SP::dmax_over_dmin>,
               .setup = to<&DS::dmax_over_dmin>});
  t.push_back({.pointer = "/specimen/consolidation_friction",
               .default_value = 0.0,
               .min = 0,
               .max = 1,
               .specimen = true,
               .description = "friction during consolidation under the platen (Table 1 mu_p)",
               .place = at<&JobSpec::specimen, &SP::consolidation_friction>,
               .setup = to<&DS::consolidation_friction>});
  // [choice] 0: the growth jams the skeleton, and friction during it locks arches that the
  // platen never breaks (measured: mu_p 0.5 grown with friction gives Z 3.2 and a contracting
  // specimen). mu_p acts from the end of growth, under the platen, as in PFC's usual recipe.
  t.push_back({.pointer = "/specimen/growth_friction",
               .default_value = 0.0,
               .min = 0,
               .max = 1,
               .specimen = true,
               .description = "friction while the disks grow, before consolidation (docs/SCENE.md)",
               .place = at<&JobSpec::specimen, &SP::growth_friction>,
               .setup = to<&DS::growth_friction>});
  t.push_back({.pointer = "/specimen/relative_density",
               .kind = kNullable,
               .unit = kPercent,
               .min = 0,
               .max = kRelativeDensityMax,
               .specimen = true,
               .description = "when given, the preparation reaches this relative density (within "
                              "+-" +
                              text_of(kRelativeDensityTolerance) +
                              " points) by searching its frictions (docs/SCENE.md), and "
                              "consolidation_friction and growth_friction must not be given; one "
                              "out of reach fails with /problems/preparation-out-of-reach",
               .place = at<&JobSpec::specimen, &SP::relative_density>});
  t.push_back({.pointer = "/specimen/thickness_mm",
               .unit = kMm,
               .default_value = 1000.0,
               .min = 0.01,
               .max = 10000,
               .specimen = true,
               .description = "out-of-plane thickness b of the disks",
               .place = at<&JobSpec::specimen, &SP::thickness_mm>,
               .setup = to<&DS::thickness>});
  t.push_back({.pointer = "/specimen/tooth_height_mm",
               .unit = kMm,
               .default_value = 0.7,
               .min = 0,
               .max = 10,
               .specimen = true,
               .description = "sawtooth platen tooth height",
               .place = at<&JobSpec::specimen, &SP::tooth_height_mm>,
               .setup = to<&DS::tooth_height>});
  t.push_back({.pointer = "/specimen/tooth_pitch_mm",
               .unit = kMm,
               .default_value = 1.4,
               .min = 0.1,
               .max = 20,
               .specimen = true,
               .description = "sawtooth platen tooth pitch",
               .place = at<&JobSpec::specimen, &SP::tooth_pitch_mm>,
               .setup = to<&DS::tooth_pitch>});
}

// The grains (MODEL.md §2.2): the calibrated material (docs/CALIBRATION.md).
void add_material_rows(std::vector<SpecField>& t) {
  t.push_back({.pointer = "/material/density_kg_m3",
               .unit = kKgPerM3,
               .default_value = 2650.0,
               .min = 100,
               .max = 20000,
               .specimen = true,
               .description = "grain density",
               .place = at<&JobSpec::material, &MS::density_kg_m3>,
               .setup = to<&DS::material, &Material::density>});
  t.push_back({.pointer = "/material/shear_modulus_GPa",
               .unit = kGPa,
               .default_value = 29.0,
               .min = 0.001,
               .max = 1000,
               .specimen = true,
               .description = "grain shear modulus G",
               .place = at<&JobSpec::material, &MS::shear_modulus_GPa>,
               .setup = to<&DS::material, &Material::shear_modulus>});
  t.push_back({.pointer = "/material/poisson",
               .default_value = 0.3,
               .min = 0,
               .max = 0.49,
               .specimen = true,
               .description = "grain Poisson ratio",
               .place = at<&JobSpec::material, &MS::poisson>,
               .setup = to<&DS::material, &Material::poisson>});
  t.push_back({.pointer = "/material/friction",
               .default_value = 0.5,
               .min = 0,
               .max = 2,
               .description = "particle-particle friction during shearing",
               .place = at<&JobSpec::material, &MS::friction>,
               .setup = to<&DS::material, &Material::friction>});
  t.push_back({.pointer = "/material/wall_friction",
               .default_value = 0.9,
               .min = 0,
               .max = 2,
               .description = "particle-boundary friction during shearing",
               .place = at<&JobSpec::material, &MS::wall_friction>,
               .setup = to<&DS::material, &Material::wall_friction>});
  t.push_back({.pointer = "/material/rolling_friction",
               .default_value = 0.1,
               .min = 0,
               .max = 1,
               .specimen = true,
               .description = "rolling resistance mu_r (0 = off)",
               .place = at<&JobSpec::material, &MS::rolling_friction>,
               .setup = to<&DS::material, &Material::rolling_friction>});
  t.push_back({.pointer = "/material/damping_ratio_normal",
               .default_value = 1.0,
               .min = 0,
               .max = 1,
               .specimen = true,
               .description = "normal viscous damping, fraction of critical",
               .place = at<&JobSpec::material, &MS::damping_ratio_normal>,
               .setup = to<&DS::material, &Material::damping_ratio_normal>});
  t.push_back({.pointer = "/material/damping_ratio_shear",
               .default_value = 1.0,
               .min = 0,
               .max = 1,
               .specimen = true,
               .description = "shear viscous damping, fraction of critical",
               .place = at<&JobSpec::material, &MS::damping_ratio_shear>,
               .setup = to<&DS::material, &Material::damping_ratio_shear>});
}

void add_test_rows(std::vector<SpecField>& t) {
  t.push_back({.pointer = "/test/normal_stress_kPa",
               .unit = kKPa,
               .default_value = 100.0,
               .min = 1,
               .max = 10000,
               .specimen = true,
               .description = "normal stress held by the platen servo",
               .place = at<&JobSpec::test, &TS::normal_stress_kPa>,
               .setup = to<&DS::normal_stress>});
  t.push_back({.pointer = "/test/max_displacement_mm",
               .unit = kMm,
               .default_value = 10.0,
               .min = 0.1,
               .max = 20,
               .description = "shear displacement at which the test ends",
               .place = at<&JobSpec::test, &TS::max_displacement_mm>,
               .setup = to<&DS::max_displacement>});
  // to_setup turns it into the lower box's speed (shear_velocity_for).
  t.push_back(
      {.pointer = "/test/inertial_number",
       .default_value = 1e-3,
       .min = 1e-5,
       .max = 0.1,
       .description = "target inertial number setting the shear speed (quasi-static below ~1e-3)",
       .place = at<&JobSpec::test, &TS::inertial_number>});
  t.push_back({.pointer = "/test/shear_velocity_mm_per_min",
               .kind = kNullable,
               .unit = kMmPerMin,
               .min = 1e-3,
               .max = 1e7,
               .description = "when given, replaces inertial_number",
               .place = at<&JobSpec::test, &TS::shear_velocity_mm_per_min>});
  t.push_back({.pointer = "/test/record_interval_mm",
               .unit = kMm,
               .default_value = 0.05,
               .min = 0.005,
               .max = 1,
               .description = "displacement between records",
               .place = at<&JobSpec::test, &TS::record_interval_mm>,
               .setup = to<&DS::record_interval>});
}

// Time step (MODEL.md §4.3) and threads.
void add_numerics_rows(std::vector<SpecField>& t) {
  const std::string safety = text_of(kShippedTimeStepSafety);
  t.push_back(
      {.pointer = "/numerics/time_step_safety",
       .default_value = kShippedTimeStepSafety,
       .min = 0.05,
       .max = 1,
       .specimen = true,
       .description = "time step as a fraction of the damped critical step (docs/NUMERICS.md); "
                      "generation and consolidation, and shearing too when "
                      "shear_time_step_safety is null (which a request without it resolves to "
                      "at any value but the default " +
                      safety + ")",
       .place = at<&JobSpec::numerics, &NS::time_step_safety>,
       .setup = to<&DS::time_step_safety>});
  // Null in the spec is 0 in the setup (the engine's "none"): to_setup maps it by hand.
  t.push_back(
      {.pointer = "/numerics/shear_time_step_safety",
       .kind = kNullable,
       .min = 0.05,
       .max = 1,
       .description = "the shearing stage's time-step safety (time_step_safety applies to "
                      "generation and consolidation); null: the same as time_step_safety. When a "
                      "request does not give it: " +
                      text_of(kShippedShearTimeStepSafety) +
                      " if time_step_safety is its default " + safety +
                      ", else null. Resolved at submission, so a spec copied from a normalised "
                      "one keeps the resolved value (docs/NUMERICS.md §1)",
       .place = at<&JobSpec::numerics, &NS::shear_time_step_safety>});
  // 0 is resolved to a count by to_setup (automatic_threads); the count is in the specimen key
  // (the summation order depends on it).
  t.push_back({.pointer = "/numerics/threads",
               .kind = kInteger,
               .default_value = 0,
               .min = 0,
               .max = 64,
               .specimen = true,
               .description = "engine threads for this job; 0 = automatic (one per 4000 "
                              "particles, at least 1, at most the machine's cores)",
               .place = at<&JobSpec::numerics, &NS::threads>});
}

// What is evaluated besides the boundary results (docs/ANALYSIS.md): an analysis switched off is
// not computed at all.
void add_analysis_rows(std::vector<SpecField>& t) {
  t.push_back(
      {.pointer = "/analysis/window_height_mm",
       .unit = kMm,
       .default_value = 28.0,
       .min = 1,
       .max = 150,
       .description = "sampling window height about the shear plane (default: half the box height)",
       .place = at<&JobSpec::analysis, &AS::window_height_mm>});
  t.push_back({.pointer = "/analysis/grid_dx_mm",
               .unit = kMm,
               .default_value = 0.64,
               .min = 0.05,
               .max = 10,
               .description = "strain grid spacing, horizontal",
               .place = at<&JobSpec::analysis, &AS::grid_dx_mm>});
  t.push_back({.pointer = "/analysis/grid_dy_mm",
               .unit = kMm,
               .default_value = 0.7,
               .min = 0.05,
               .max = 10,
               .description = "strain grid spacing, vertical",
               .place = at<&JobSpec::analysis, &AS::grid_dy_mm>});
  // Default snapshots past the test's end are dropped at parsing (parse_job_spec).
  t.push_back({.pointer = "/analysis/snapshots_mm",
               .kind = FieldKind::displacements,
               .unit = kMm,
               .default_value = {0.2, 1.8, 2.3, 5.0},
               .min = 0,
               .max_items = 32,
               .description = "displacements of the field snapshots",
               .place = at<&JobSpec::analysis, &AS::snapshots_mm>});
  t.push_back({.pointer = "/analysis/window",
               .kind = kBoolean,
               .default_value = true,
               .description = "the window evaluations at every record: stress and strain "
                              "increment in the sampling window, dilatancy and non-coaxiality "
                              "(docs/MODEL.md §7.1, §7.3)",
               .place = at<&JobSpec::analysis, &AS::window>});
  t.push_back({.pointer = "/analysis/anisotropy",
               .kind = kBoolean,
               .default_value = true,
               .description = "the fabric and force anisotropy of the window's contacts at every "
                              "record (docs/MODEL.md §7.4)",
               .place = at<&JobSpec::analysis, &AS::anisotropy>});
  t.push_back({.pointer = "/analysis/strain_field",
               .kind = kBoolean,
               .default_value = true,
               .description = "the strain field on the grid at each snapshot (docs/MODEL.md §7.2)",
               .place = at<&JobSpec::analysis, &AS::strain_field>});
  t.push_back({.pointer = "/analysis/bands",
               .kind = kBoolean,
               .default_value = true,
               .description = "shear band detection on the strain field at each snapshot "
                              "(docs/MODEL.md §7.5)",
               .place = at<&JobSpec::analysis, &AS::bands>});
}

std::vector<SpecField> make_table() {
  std::vector<SpecField> t;
  t.push_back({.pointer = "/preset",
               .kind = FieldKind::preset,
               .description = "the paper's Table 1",
               .place = at<&JobSpec::preset>});
  t.push_back({.pointer = "/label",
               .kind = FieldKind::text,
               .default_value = "",
               .max = 200,
               .description = "a free-text name kept with the job and shown with it",
               .place = at<&JobSpec::label>});
  // 2^53: every integer up to it is exact in a double (and in JSON readers that use them).
  t.push_back({.pointer = "/seed",
               .kind = kInteger,
               .default_value = 1,
               .min = 0,
               .max = 9007199254740992.0,
               .specimen = true,
               .description = "random seed of specimen generation",
               .place = at<&JobSpec::seed>});
  add_specimen_rows(t);
  add_material_rows(t);
  add_test_rows(t);
  add_numerics_rows(t);
  add_analysis_rows(t);
  return t;
}

}  // namespace

const std::vector<SpecField>& spec_fields() {
  static const std::vector<SpecField> table = make_table();
  return table;
}

const SpecField* find_spec_field(std::string_view pointer) {
  const auto& t = spec_fields();
  const auto f =
      std::find_if(t.begin(), t.end(), [&](const SpecField& x) { return pointer == x.pointer; });
  return f == t.end() ? nullptr : &*f;
}

}  // namespace shearbox
