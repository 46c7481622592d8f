// The job spec: defaults, presets, overrides, and each kind of bad input rejected with the field
// named as a JSON pointer (MODEL.md §10).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "api/job_spec.hpp"
#include "api/spec_fields.hpp"
#include "engine/errors.hpp"
#include "support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {
// The errors a request is rejected with (empty when it is accepted).
std::vector<FieldError> errors_of(const json& request) {
  try {
    parse_job_spec(request);
  } catch (const SpecError& e) {
    return e.errors();
  }
  return {};
}
bool names(const std::vector<FieldError>& errors, const std::string& pointer,
           const std::string& fragment = "") {
  return std::any_of(errors.begin(), errors.end(), [&](const FieldError& e) {
    return e.pointer == pointer && e.message.find(fragment) != std::string::npos;
  });
}
}  // namespace

TEST_CASE("an empty request gets every default, and the normalised spec parses to itself") {
  const JobSpec s = parse_job_spec(json::object());
  CHECK(s.specimen.box_length_mm == 88.0);
  CHECK(s.material.friction == 0.5);
  CHECK(s.test.normal_stress_kPa == 100.0);
  CHECK(s.analysis.window_height_mm == 28.0);
  const json normal = to_json(s);
  CHECK(to_json(parse_job_spec(normal)) == normal);
  for (const SpecField& f : spec_fields()) {
    const std::string field = f.pointer;
    CAPTURE(field);
    CHECK(normal.contains(json::json_pointer(f.pointer)));
  }
}

TEST_CASE("presets A-K fill Table 1, and the request overrides them") {
  REQUIRE(preset_names().size() == 11);
  for (const std::string& name : preset_names()) CHECK_NOTHROW(parse_job_spec({{"preset", name}}));
  const JobSpec d = parse_job_spec({{"preset", "D"}});
  CHECK(d.specimen.dmax_over_dmin == 3.0);
  CHECK(d.specimen.consolidation_friction == 0.0);
  CHECK(d.test.normal_stress_kPa == 100.0);
  const JobSpec j = parse_job_spec({{"preset", "J"}});
  CHECK(j.specimen.dmax_over_dmin == 1.1);
  CHECK(j.specimen.consolidation_friction == 0.5);
  CHECK(j.test.normal_stress_kPa == 25.0);
  const JobSpec o = parse_job_spec({{"preset", "D"}, {"test", {{"normal_stress_kPa", 300}}}});
  CHECK(o.test.normal_stress_kPa == 300.0);
  CHECK(o.specimen.dmax_over_dmin == 3.0);
}

TEST_CASE("each kind of bad input is rejected with the field named") {
  CHECK(names(errors_of({{"colour", "red"}}), "/colour", "unknown field"));
  CHECK(names(errors_of({{"specimen", {{"box_width_mm", 3}}}}), "/specimen/box_width_mm",
              "unknown field"));
  CHECK(names(errors_of({{"test", {{"normal_stress_kPa", "100"}}}}), "/test/normal_stress_kPa",
              "got \"100\""));
  CHECK(names(errors_of({{"material", {{"friction", 3}}}}), "/material/friction", "[0, 2]"));
  CHECK(names(errors_of({{"material", {{"friction", -0.1}}}}), "/material/friction"));
  CHECK(names(errors_of({{"preset", "Z"}}), "/preset", "unknown preset"));
  CHECK(names(errors_of({{"preset", 4}}), "/preset"));
  CHECK(names(errors_of({{"seed", 1.5}}), "/seed", "integer"));
  CHECK(names(errors_of({{"numerics", {{"threads", -1}}}}), "/numerics/threads"));
  CHECK(names(errors_of({{"specimen", 5}}), "/specimen", "object"));
  CHECK(names(errors_of({{"analysis", {{"bands", "yes"}}}}), "/analysis/bands"));
  CHECK(names(errors_of({{"analysis", {{"snapshots_mm", {1.0, -2.0}}}}}),
              "/analysis/snapshots_mm/1"));
  CHECK(names(errors_of({{"test", {{"record_interval_mm", 0.5}, {"max_displacement_mm", 0.2}}}}),
              "/test/record_interval_mm"));
  CHECK(errors_of(json::array()).size() == 1);
  // Several problems are all reported at once.
  const auto many =
      errors_of({{"colour", 1}, {"material", {{"poisson", 0.7}, {"density_kg_m3", 1}}}});
  CHECK(many.size() == 3);
}

TEST_CASE("hard limits: particle count and run time, with the limit named") {
  const auto big =
      errors_of({{"specimen", {{"box_length_mm", 200}, {"box_height_mm", 150}, {"d50_mm", 0.1}}}});
  CHECK(names(big, "/specimen", "limit is 50000"));
  const auto slow = errors_of({{"test", {{"inertial_number", 1e-5}, {"max_displacement_mm", 20}}},
                               {"specimen", {{"thickness_mm", 0.7}}}});
  CHECK(names(slow, "/test", "particle-steps"));
  // The default test is well inside both.
  CHECK(estimated_particle_steps(parse_job_spec(json::object())) < JobLimits{}.max_particle_steps);
}

TEST_CASE("a shearing-stage time-step safety: 0.8 at every size ratio, null follows, validated") {
  const JobSpec s = parse_job_spec(json::object());
  CHECK(s.numerics.shear_time_step_safety == 0.8);
  CHECK(to_setup(s).shear_time_step_safety == 0.8);
  CHECK(to_setup(s).time_step_safety == 0.5);
  CHECK(to_json(s)["numerics"]["shear_time_step_safety"] == 0.8);
  // Narrow packings too (they no longer heat at 0.8, docs/NUMERICS.md §1): the 1.1 presets and a
  // request's own ratio.
  CHECK(parse_job_spec({{"preset", "D"}}).numerics.shear_time_step_safety == 0.8);
  CHECK(preset_spec("D").numerics.shear_time_step_safety == 0.8);
  for (const char* p : {"B", "E", "F", "H", "J"}) {
    CHECK(preset_spec(p).numerics.shear_time_step_safety == 0.8);
    CHECK(to_setup(parse_job_spec({{"preset", p}})).shear_time_step_safety == 0.8);
  }
  CHECK(parse_job_spec({{"specimen", {{"dmax_over_dmin", 1.0}}}}).numerics.shear_time_step_safety ==
        0.8);
  CHECK(parse_job_spec({{"preset", "F"}, {"specimen", {{"dmax_over_dmin", 3.0}}}})
            .numerics.shear_time_step_safety == 0.8);
  CHECK(parse_job_spec({{"preset", "F"}, {"numerics", {{"shear_time_step_safety", 0.9}}}})
            .numerics.shear_time_step_safety == 0.9);
  // Another time_step_safety without a shearing one sets every stage's step, as the field did
  // before the shearing stage had a default.
  for (const char* p : {"D", "F"}) {
    const JobSpec t = parse_job_spec({{"preset", p}, {"numerics", {{"time_step_safety", 0.25}}}});
    CHECK_FALSE(t.numerics.shear_time_step_safety.has_value());
    CHECK(to_setup(t).shear_time_step_safety == 0.0);
    CHECK(to_setup(t).time_step_safety == 0.25);
  }
  // The rule reads values, not presence: the default stated explicitly is the default.
  CHECK(to_json(parse_job_spec({{"preset", "D"}, {"numerics", {{"time_step_safety", 0.5}}}})) ==
        to_json(parse_job_spec({{"preset", "D"}})));
  // A spec stored before the field existed has no key; stored, it means what it meant then.
  json old_stored = to_json(parse_job_spec({{"preset", "D"}}));
  old_stored["numerics"].erase("shear_time_step_safety");
  CHECK(parse_job_spec(old_stored).numerics.shear_time_step_safety == 0.8);
  CHECK_FALSE(parse_stored_job_spec(old_stored).numerics.shear_time_step_safety.has_value());
  CHECK(parse_stored_job_spec(to_json(parse_job_spec({{"preset", "D"}})))
            .numerics.shear_time_step_safety == 0.8);
  // The normalised spec carries the resolved value, so a stored spec runs the same again.
  const JobSpec f11 = parse_job_spec({{"preset", "F"}});
  CHECK(to_json(f11)["numerics"]["shear_time_step_safety"] == 0.8);
  CHECK(parse_job_spec(to_json(f11)).numerics.shear_time_step_safety == 0.8);
  // null: the shearing stage takes time_step_safety (what a job stored before the 0.8 default
  // meant), and it survives the round trip through the stored spec.
  const JobSpec n = parse_job_spec({{"numerics", {{"shear_time_step_safety", nullptr}}}});
  CHECK_FALSE(n.numerics.shear_time_step_safety.has_value());
  CHECK(to_setup(n).shear_time_step_safety == 0.0);
  CHECK(to_json(n)["numerics"]["shear_time_step_safety"].is_null());
  CHECK_FALSE(parse_job_spec(to_json(n)).numerics.shear_time_step_safety.has_value());
  const JobSpec f = parse_job_spec({{"numerics", {{"shear_time_step_safety", 0.25}}}});
  CHECK(to_setup(f).shear_time_step_safety == 0.25);
  CHECK(to_setup(f).time_step_safety == 0.5);
  CHECK(parse_job_spec(to_json(f)).numerics.shear_time_step_safety == 0.25);
  // The run-time limit counts the shearing stage at its own step: its work goes as 1/safety
  // (generation and consolidation are shared), so the differences of the estimates at 0.25,
  // 0.5 (null) and 0.8 stand as (1/0.25 - 1/0.8) : (1/0.5 - 1/0.8) = 2.75 : 0.75.
  const double e08 = estimated_particle_steps(s), e05 = estimated_particle_steps(n),
               e025 = estimated_particle_steps(f);
  CHECK(e025 > e05);
  CHECK(e05 > e08);
  CHECK((e025 - e08) / (e05 - e08) == doctest::Approx(2.75 / 0.75).epsilon(1e-9));

  CHECK(names(errors_of({{"numerics", {{"shear_time_step_safety", 0.01}}}}),
              "/numerics/shear_time_step_safety", "[0.05, 1]"));
  CHECK(names(errors_of({{"numerics", {{"shear_time_step_safety", "fine"}}}}),
              "/numerics/shear_time_step_safety", "[0.05, 1]"));
}

TEST_CASE("shear speed from the inertial number, and back") {
  const JobSpec s = parse_job_spec(json::object());
  // I = (v / 10 d50) d50 sqrt(rho / sigma) => v = 10 I sqrt(sigma / rho) = 0.0614 m/s at defaults.
  CHECK(shear_velocity_for(s) == doctest::Approx(10 * 1e-3 * std::sqrt(100e3 / 2650.0)));
  CHECK(inertial_number_of(s) == doctest::Approx(1e-3).scale(0.0));
  const JobSpec v = parse_job_spec({{"test", {{"shear_velocity_mm_per_min", 3000.0}}}});
  CHECK(shear_velocity_for(v) == doctest::Approx(3.0 / 60.0));
  CHECK(inertial_number_of(v) ==
        doctest::Approx(3.0 / 60.0 / 10.0 * std::sqrt(2650.0 / 100e3)).scale(0.0));
  // The laboratory's 1 mm/min would take ~10^13 particle-steps: refused with the limit named.
  CHECK(names(errors_of({{"test", {{"shear_velocity_mm_per_min", 1.0}}}}), "/test",
              "particle-steps"));
}

TEST_CASE("the specimen key follows exactly the fields the table marks as the specimen's") {
  // Each field moved a little within its range, one at a time, on the small preset-D job: the
  // consolidated specimen may be reused from the cache (specimen_key) across the change exactly
  // when the table says the field is not an input of generation and consolidation.
  const json base = test::small_preset_d();
  const json normal = to_json(parse_job_spec(base));
  const std::string key = specimen_key(to_setup(parse_job_spec(base)));
  auto moved = [](const SpecField& f, double v) {
    return v < f.max ? v + 0.01 * (f.max - v) : v - 0.01 * (v - f.min);
  };
  for (const SpecField& f : spec_fields()) {
    const std::string field = f.pointer;
    CAPTURE(field);
    const json::json_pointer p(f.pointer);
    const json& now = normal[p];
    json changed = base;
    switch (f.kind) {
      case FieldKind::preset:
        continue;  // another preset is other values of the fields below
      case FieldKind::text:
        changed[p] = "another";
        break;
      case FieldKind::number:
        changed[p] = moved(f, now.get<double>());
        break;
      case FieldKind::integer:  // +2: threads 1 is what 0 (automatic) gives on this box
        changed[p] = now.get<std::int64_t>() + 2;
        break;
      case FieldKind::nullable:
        changed[p] = now.is_null() ? 0.5 * (f.min + f.max) : moved(f, now.get<double>());
        break;
      case FieldKind::boolean:
        changed[p] = !now.get<bool>();
        break;
      case FieldKind::displacements:
        changed[p] = {0.1};
        break;
    }
    const JobSpec spec = parse_job_spec(changed);
    REQUIRE(to_json(spec)[p] != now);
    CHECK((specimen_key(to_setup(spec)) != key) == f.specimen);
  }
}

TEST_CASE("the engine holds no shipped values: what the spec sets comes from the table") {
  // A default-constructed setup has every spec-set quantity unset, and to_setup sets them all:
  // the one set of shipped values is the table's (MODEL.md §10).
  const DirectShearSetup unset;
  CHECK(std::isnan(unset.box_length));
  CHECK(std::isnan(unset.material.rolling_friction));
  CHECK(std::isnan(unset.time_step_safety));
  CHECK(std::isnan(WorldConfig{}.time_step.safety));
  const DirectShearSetup d = to_setup(JobSpec{});
  CHECK(d.material.rolling_friction == 0.1);
  CHECK(d.time_step_safety == kShippedTimeStepSafety);
  CHECK(d.box_length == 0.088);
  for (double v : {d.box_length,
                   d.box_height,
                   d.thickness,
                   d.d50,
                   d.dmax_over_dmin,
                   d.tooth_height,
                   d.tooth_pitch,
                   d.consolidation_friction,
                   d.growth_friction,
                   d.normal_stress,
                   d.max_displacement,
                   d.shear_velocity,
                   d.record_interval,
                   d.time_step_safety,
                   d.material.density,
                   d.material.shear_modulus,
                   d.material.poisson,
                   d.material.friction,
                   d.material.wall_friction,
                   d.material.rolling_friction,
                   d.material.damping_ratio_normal,
                   d.material.damping_ratio_shear})
    CHECK_FALSE(std::isnan(v));
  CHECK(d.threads >= 1);
  // An engine input left unset is refused before anything runs.
  CHECK_THROWS_AS(pair_coefficients(Material{}), InvalidSetup);
  WorldConfig c;
  c.thickness = 1.0;
  CHECK_THROWS_AS(World(c, to_setup(JobSpec{}).material), InvalidSetup);  // no safety
  c.time_step.safety = 0.5;
  CHECK_THROWS_AS(World(c, Material{}), InvalidSetup);
  CHECK_NOTHROW(World(c, to_setup(JobSpec{}).material));
}
