#include "job_spec.hpp"

#include "analysis/relative_density.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <thread>

namespace shearbox {

namespace {

using json = nlohmann::json;

struct Field {
  FieldInfo info;
  double& (*get)(JobSpec&);
};

#define SB_FIELD(ptr, unit, lo, hi, integer, desc, member)                             \
  Field {                                                                              \
    {ptr, unit, lo, hi, integer, desc}, [](JobSpec& s) -> double& { return s.member; } \
  }

// The one table of numeric fields: pointer, unit, allowed range, meaning. Defaults are the
// member initialisers of job_spec.hpp. Ranges are [choice]s that keep a run physical and
// finishable; each says why in its description where it is not obvious.
const std::vector<Field>& fields() {
  static const std::vector<Field> table = {
      SB_FIELD("/seed", "", 0, 9007199254740992.0, true, "random seed of specimen generation",
               seed),
      SB_FIELD("/specimen/box_length_mm", "mm", 5, 200, false, "box length L",
               specimen.box_length_mm),
      SB_FIELD("/specimen/box_height_mm", "mm", 4, 150, false, "box height H, both halves",
               specimen.box_height_mm),
      SB_FIELD("/specimen/d50_mm", "mm", 0.05, 10, false, "median diameter (Dmin + Dmax = 2 d50)",
               specimen.d50_mm),
      SB_FIELD("/specimen/dmax_over_dmin", "", 1, 5, false,
               "size ratio, diameters uniform by number", specimen.dmax_over_dmin),
      SB_FIELD("/specimen/consolidation_friction", "", 0, 1, false,
               "friction during consolidation under the platen (Table 1 mu_p)",
               specimen.consolidation_friction),
      SB_FIELD("/specimen/growth_friction", "", 0, 1, false,
               "friction while the disks grow, before consolidation (docs/SCENE.md)",
               specimen.growth_friction),
      SB_FIELD("/specimen/thickness_mm", "mm", 0.01, 10000, false,
               "out-of-plane thickness b of the disks", specimen.thickness_mm),
      SB_FIELD("/specimen/tooth_height_mm", "mm", 0, 10, false, "sawtooth platen tooth height",
               specimen.tooth_height_mm),
      SB_FIELD("/specimen/tooth_pitch_mm", "mm", 0.1, 20, false, "sawtooth platen tooth pitch",
               specimen.tooth_pitch_mm),
      SB_FIELD("/material/density_kg_m3", "kg/m^3", 100, 20000, false, "grain density",
               material.density_kg_m3),
      SB_FIELD("/material/shear_modulus_GPa", "GPa", 0.001, 1000, false, "grain shear modulus G",
               material.shear_modulus_GPa),
      SB_FIELD("/material/poisson", "", 0, 0.49, false, "grain Poisson ratio", material.poisson),
      SB_FIELD("/material/friction", "", 0, 2, false, "particle-particle friction during shearing",
               material.friction),
      SB_FIELD("/material/wall_friction", "", 0, 2, false,
               "particle-boundary friction during shearing", material.wall_friction),
      SB_FIELD("/material/rolling_friction", "", 0, 1, false, "rolling resistance mu_r (0 = off)",
               material.rolling_friction),
      SB_FIELD("/material/damping_ratio_normal", "", 0, 1, false,
               "normal viscous damping, fraction of critical", material.damping_ratio_normal),
      SB_FIELD("/material/damping_ratio_shear", "", 0, 1, false,
               "shear viscous damping, fraction of critical", material.damping_ratio_shear),
      SB_FIELD("/test/normal_stress_kPa", "kPa", 1, 10000, false,
               "normal stress held by the platen servo", test.normal_stress_kPa),
      SB_FIELD("/test/max_displacement_mm", "mm", 0.1, 20, false,
               "shear displacement at which the test ends", test.max_displacement_mm),
      SB_FIELD("/test/inertial_number", "", 1e-5, 0.1, false,
               "target inertial number setting the shear speed (quasi-static below ~1e-3)",
               test.inertial_number),
      SB_FIELD("/test/record_interval_mm", "mm", 0.005, 1, false, "displacement between records",
               test.record_interval_mm),
      SB_FIELD("/numerics/time_step_safety", "", 0.05, 1, false,
               "time step as a fraction of the damped critical step (docs/NUMERICS.md); "
               "generation and consolidation, and shearing too when shear_time_step_safety is "
               "null (which a request without it resolves to at any value but the default 0.5)",
               numerics.time_step_safety),
      SB_FIELD("/numerics/threads", "", 0, 64, true,
               "engine threads for this job; 0 = automatic (one per 4000 particles, at least 1, "
               "at most the machine's cores)",
               numerics.threads),
      SB_FIELD("/analysis/window_height_mm", "mm", 1, 150, false,
               "sampling window height about the shear plane (default: half the box height)",
               analysis.window_height_mm),
      SB_FIELD("/analysis/grid_dx_mm", "mm", 0.05, 10, false, "strain grid spacing, horizontal",
               analysis.grid_dx_mm),
      SB_FIELD("/analysis/grid_dy_mm", "mm", 0.05, 10, false, "strain grid spacing, vertical",
               analysis.grid_dy_mm),
  };
  return table;
}
#undef SB_FIELD

// Table 1 (MODEL.md §2.3): size ratio, consolidation friction, normal stress.
struct PresetRow {
  const char* name;
  double ratio, mu_p, sigma_kPa;
};
constexpr PresetRow kPresets[] = {
    {"A", 3.0, 0.0, 300}, {"B", 1.1, 0.0, 300}, {"C", 3.0, 0.3, 100}, {"D", 3.0, 0.0, 100},
    {"E", 1.1, 0.3, 100}, {"F", 1.1, 0.0, 100}, {"G", 3.0, 0.5, 50},  {"H", 1.1, 0.0, 50},
    {"I", 3.0, 0.5, 25},  {"J", 1.1, 0.5, 25},  {"K", 3.0, 0.5, 15},
};

// The analysis switches (MODEL.md §10): an analysis switched off is not computed at all.
struct BoolField {
  const char* pointer;
  bool AnalysisSpec::*member;
};
constexpr BoolField kBoolFields[] = {
    {"/analysis/window", &AnalysisSpec::window},
    {"/analysis/anisotropy", &AnalysisSpec::anisotropy},
    {"/analysis/strain_field", &AnalysisSpec::strain_field},
    {"/analysis/bands", &AnalysisSpec::bands},
};

std::string describe(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

std::string format_range(const FieldInfo& f) {
  std::ostringstream s;
  s << (f.integer ? "an integer" : "a number") << " in [" << f.min << ", " << f.max << "]";
  if (*f.unit) s << " " << f.unit;
  return s.str();
}

void set_bool(const json& v, const std::string& ptr, bool& out, std::vector<FieldError>& errors) {
  if (!v.is_boolean()) {
    errors.push_back({ptr, "must be true or false, got " + describe(v)});
    return;
  }
  out = v.get<bool>();
}

}  // namespace

SpecError::SpecError(std::vector<FieldError> errors)
    : std::runtime_error([&] {
        std::string m = "invalid job spec:";
        for (const auto& e : errors) m += " " + e.pointer + ": " + e.message + ";";
        return m;
      }()),
      errors_(std::move(errors)) {}

const std::vector<FieldInfo>& numeric_fields() {
  static const std::vector<FieldInfo> infos = [] {
    std::vector<FieldInfo> v;
    for (const Field& f : fields()) v.push_back(f.info);
    return v;
  }();
  return infos;
}

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const PresetRow& p : kPresets) v.emplace_back(p.name);
    return v;
  }();
  return names;
}

std::optional<double> shipped_shear_time_step_safety(double dmax_over_dmin) {
  if (dmax_over_dmin >= kShearSafetyMinSizeRatio) return kShippedShearTimeStepSafety;
  return std::nullopt;
}

JobSpec preset_spec(const std::string& name) {
  for (const PresetRow& p : kPresets) {
    if (name != p.name) continue;
    JobSpec s;
    s.preset = name;
    s.label = std::string("preset ") + p.name;
    s.specimen.dmax_over_dmin = p.ratio;
    s.numerics.shear_time_step_safety = shipped_shear_time_step_safety(p.ratio);
    s.specimen.consolidation_friction = p.mu_p;
    s.test.normal_stress_kPa = p.sigma_kPa;
    return s;
  }
  throw std::out_of_range("unknown preset '" + name + "'");
}

JobSpec parse_job_spec(const json& request, const JobLimits& limits) {
  std::vector<FieldError> errors;
  if (!request.is_object())
    throw SpecError(std::vector<FieldError>{{"", "the job spec must be a JSON object"}});
  JobSpec spec;
  if (request.contains("preset")) {
    const json& p = request["preset"];
    if (p.is_null()) {
      // no preset: the defaults (what a normalised spec without one carries)
    } else if (!p.is_string()) {
      errors.push_back({"/preset", "must be a string, one of A-K"});
    } else {
      try {
        spec = preset_spec(p.get<std::string>());
      } catch (const std::out_of_range&) {
        errors.push_back({"/preset", "unknown preset " + describe(p) + "; allowed: A, B, ..., K"});
      }
    }
  }
  static const std::vector<std::string> groups = {"specimen", "material", "test", "numerics",
                                                  "analysis"};
  for (const auto& [key, value] : request.items()) {
    const std::string ptr = "/" + key;
    if (key == "preset") continue;
    if (key == "label") {
      if (!value.is_string() || value.get<std::string>().size() > 200)
        errors.push_back({ptr, "must be a string of at most 200 characters"});
      else
        spec.label = value.get<std::string>();
      continue;
    }
    if (key == "seed") continue;  // a numeric field of the table, handled below
    if (std::find(groups.begin(), groups.end(), key) == groups.end()) {
      errors.push_back({ptr,
                        "unknown field; allowed: preset, label, seed, specimen, material, "
                        "test, numerics, analysis"});
      continue;
    }
    if (!value.is_object()) {
      errors.push_back({ptr, "must be an object"});
      continue;
    }
    for (const auto& [name, v] : value.items()) {
      const std::string fptr = ptr + "/" + name;
      if (fptr == "/test/shear_velocity_mm_per_min") {
        if (v.is_null()) {
          spec.test.shear_velocity_mm_per_min.reset();
        } else if (!v.is_number() || !(v.get<double>() >= 1e-3 && v.get<double>() <= 1e7)) {
          errors.push_back(
              {fptr, "must be null or a number in [0.001, 1e+07] mm/min, got " + describe(v)});
        } else {
          spec.test.shear_velocity_mm_per_min = v.get<double>();
        }
        continue;
      }
      if (fptr == "/specimen/relative_density") {
        if (v.is_null()) {
          spec.specimen.relative_density.reset();
        } else if (!v.is_number() ||
                   !(v.get<double>() >= 0.0 && v.get<double>() <= kRelativeDensityMax)) {
          errors.push_back({fptr, "must be null or a number in [0, 150] %, got " + describe(v)});
        } else {
          spec.specimen.relative_density = v.get<double>();
        }
        continue;
      }
      if (fptr == "/numerics/shear_time_step_safety") {
        if (v.is_null()) {
          spec.numerics.shear_time_step_safety.reset();
        } else if (!v.is_number() || !(v.get<double>() >= 0.05 && v.get<double>() <= 1.0)) {
          errors.push_back({fptr, "must be null or a number in [0.05, 1], got " + describe(v)});
        } else {
          spec.numerics.shear_time_step_safety = v.get<double>();
        }
        continue;
      }
      if (fptr == "/analysis/snapshots_mm") {
        if (!v.is_array() || v.size() > 32) {
          errors.push_back({fptr, "must be an array of at most 32 displacements in mm"});
          continue;
        }
        spec.analysis.snapshots_mm.clear();
        for (std::size_t k = 0; k < v.size(); ++k) {
          if (!v[k].is_number() || !(v[k].get<double>() >= 0.0))
            errors.push_back({fptr + "/" + std::to_string(k), "must be a number >= 0 mm"});
          else
            spec.analysis.snapshots_mm.push_back(v[k].get<double>());
        }
        continue;
      }
      if (const auto b = std::find_if(std::begin(kBoolFields), std::end(kBoolFields),
                                      [&](const BoolField& x) { return fptr == x.pointer; });
          b != std::end(kBoolFields)) {
        set_bool(v, fptr, spec.analysis.*(b->member), errors);
        continue;
      }
      // Numeric fields are read below, in table order; here only unknown names are caught.
      const bool known = std::any_of(fields().begin(), fields().end(),
                                     [&](const Field& x) { return fptr == x.info.pointer; });
      if (!known) errors.push_back({fptr, "unknown field"});
    }
  }
  // Numeric fields, in table order (so errors come in a stable order).
  for (const Field& f : fields()) {
    const json::json_pointer p(f.info.pointer);
    if (!request.contains(p)) continue;
    const json& v = request[p];
    if (!v.is_number()) {
      errors.push_back(
          {f.info.pointer, "must be " + format_range(f.info) + ", got " + describe(v)});
      continue;
    }
    const double x = v.get<double>();
    if (!(x >= f.info.min && x <= f.info.max) || (f.info.integer && std::floor(x) != x)) {
      errors.push_back(
          {f.info.pointer, "must be " + format_range(f.info) + ", got " + describe(v)});
      continue;
    }
    f.get(spec) = x;
  }
  if (!errors.empty()) throw SpecError(std::move(errors));

  // Defaults that follow the box when not given: the window is half the box height (the
  // paper's 28 of 56 mm) and default snapshots past the end of the test are dropped.
  if (!request.contains(json::json_pointer("/analysis/window_height_mm")))
    spec.analysis.window_height_mm = 0.5 * spec.specimen.box_height_mm;
  if (!request.contains(json::json_pointer("/analysis/snapshots_mm")))
    std::erase_if(spec.analysis.snapshots_mm,
                  [&](double u) { return u > spec.test.max_displacement_mm; });
  // The shearing stage's safety when not given (job_spec.hpp, docs/NUMERICS.md §1): at the
  // shipped time_step_safety, the shipped value for the size ratio; at any other, every stage
  // takes that one, as the field meant before the shearing stage had a default of its own. It
  // depends on the values only, so a request that states a default normalises as one that
  // leaves it out (the idempotency rule, docs/SERVICE.md).
  if (!request.contains(json::json_pointer("/numerics/shear_time_step_safety")))
    spec.numerics.shear_time_step_safety =
        spec.numerics.time_step_safety == NumericsSpec{}.time_step_safety
            ? shipped_shear_time_step_safety(spec.specimen.dmax_over_dmin)
            : std::nullopt;

  // Cross-field rules and hard limits.
  const SpecimenSpec& sp = spec.specimen;
  // A density is prepared by searching the frictions: a request may give one or the other.
  if (sp.relative_density)
    for (const char* f : {"/specimen/consolidation_friction", "/specimen/growth_friction"})
      if (request.contains(json::json_pointer(f)))
        errors.push_back({f,
                          "must not be given with /specimen/relative_density, which sets the "
                          "preparation's frictions itself"});
  const double d_max = 2.0 * sp.d50_mm * sp.dmax_over_dmin / (1.0 + sp.dmax_over_dmin);
  if (sp.box_height_mm < 8.0 * d_max)
    errors.push_back({"/specimen/box_height_mm", "must be at least 8 largest diameters (" +
                                                     std::to_string(8.0 * d_max) + " mm)"});
  if (sp.box_length_mm < 8.0 * d_max)
    errors.push_back({"/specimen/box_length_mm", "must be at least 8 largest diameters (" +
                                                     std::to_string(8.0 * d_max) + " mm)"});
  if (sp.tooth_height_mm > 0.25 * sp.box_height_mm)
    errors.push_back({"/specimen/tooth_height_mm", "must be at most a quarter of box_height_mm"});
  if (spec.test.max_displacement_mm > 0.5 * sp.box_length_mm)
    errors.push_back({"/test/max_displacement_mm", "must be at most half of box_length_mm"});
  if (spec.test.record_interval_mm > spec.test.max_displacement_mm)
    errors.push_back({"/test/record_interval_mm", "must not exceed max_displacement_mm"});
  for (std::size_t k = 0; k < spec.analysis.snapshots_mm.size(); ++k)
    if (spec.analysis.snapshots_mm[k] > spec.test.max_displacement_mm)
      errors.push_back(
          {"/analysis/snapshots_mm/" + std::to_string(k), "must not exceed max_displacement_mm"});
  if (spec.analysis.window_height_mm > sp.box_height_mm)
    errors.push_back({"/analysis/window_height_mm", "must not exceed box_height_mm"});
  if (errors.empty()) {
    const std::size_t n = direct_shear_particle_count(to_setup(spec));
    if (n > limits.max_particles)
      errors.push_back({"/specimen", "the specimen would have " + std::to_string(n) +
                                         " particles; the limit is " +
                                         std::to_string(limits.max_particles)});
    // A specimen pressed so hard that its smallest disks would overlap by more than twice their
    // radius cannot run (the engine stops at 1.0, docs/NUMERICS.md §2): refuse it here rather
    // than after minutes of consolidation. [choice] 2.0: the estimate is rough (0.86 estimated
    // for a measured 0.68 at preset A), so runs near the engine's limit are still tried.
    const double overlap = estimated_overlap_ratio(spec);
    if (overlap > 2.0) {
      std::ostringstream m;
      m << "the smallest disks would overlap by about " << overlap
        << " of their radius (the engine's limit is 1.0): lower normal_stress_kPa, raise "
           "shear_modulus_GPa, or set specimen.thickness_mm nearer d50_mm";
      errors.push_back({"/test/normal_stress_kPa", m.str()});
    }
    const double work = estimated_particle_steps(spec);
    if (work > limits.max_particle_steps) {
      std::ostringstream m;
      m << "the run would take about " << work << " particle-steps; the limit is "
        << limits.max_particle_steps << " (reduce the box, raise d50 or inertial_number)";
      errors.push_back({"/test", m.str()});
    }
  }
  if (!errors.empty()) throw SpecError(std::move(errors));
  return spec;
}

JobSpec parse_stored_job_spec(json stored, const JobLimits& limits) {
  // A spec normalised before numerics.shear_time_step_safety existed has no such key, and its
  // shearing stage ran at time_step_safety: say so, or it would shear at the current default.
  if (stored.is_object() && stored.contains("numerics") && stored["numerics"].is_object() &&
      !stored["numerics"].contains("shear_time_step_safety"))
    stored["numerics"]["shear_time_step_safety"] = nullptr;
  // A normalised spec carries every numeric field (to_json), the frictions a relative_density
  // replaces too; a request may not give both, so they are dropped here to parse it again as it
  // was accepted (their values then come from the defaults and the preset, as they did).
  if (stored.is_object() && stored.contains("specimen") && stored["specimen"].is_object()) {
    json& sp = stored["specimen"];
    if (sp.contains("relative_density") && !sp["relative_density"].is_null()) {
      sp.erase("consolidation_friction");
      sp.erase("growth_friction");
    }
  }
  return parse_job_spec(stored, limits);
}

json to_json(const JobSpec& s) {
  json j;
  j["preset"] = s.preset ? json(*s.preset) : json(nullptr);
  j["label"] = s.label;
  JobSpec copy = s;
  for (const Field& f : fields()) {
    const double v = f.get(copy);
    j[json::json_pointer(f.info.pointer)] =
        f.info.integer ? json(static_cast<std::int64_t>(v)) : json(v);
  }
  j["test"]["shear_velocity_mm_per_min"] =
      s.test.shear_velocity_mm_per_min ? json(*s.test.shear_velocity_mm_per_min) : json(nullptr);
  j["specimen"]["relative_density"] =
      s.specimen.relative_density ? json(*s.specimen.relative_density) : json(nullptr);
  j["numerics"]["shear_time_step_safety"] =
      s.numerics.shear_time_step_safety ? json(*s.numerics.shear_time_step_safety) : json(nullptr);
  j["analysis"]["snapshots_mm"] = s.analysis.snapshots_mm;
  for (const BoolField& b : kBoolFields) j[json::json_pointer(b.pointer)] = s.analysis.*(b.member);
  return j;
}

double shear_velocity_for(const JobSpec& s) {
  if (s.test.shear_velocity_mm_per_min) return *s.test.shear_velocity_mm_per_min * 1e-3 / 60.0;
  // I = (v / h_band) d50 sqrt(rho / sigma), h_band = 10 d50  =>  v = 10 I sqrt(sigma / rho).
  return 10.0 * s.test.inertial_number *
         std::sqrt(s.test.normal_stress_kPa * 1e3 / s.material.density_kg_m3);
}

double inertial_number_of(const JobSpec& s) {
  return shear_velocity_for(s) / 10.0 *
         std::sqrt(s.material.density_kg_m3 / (s.test.normal_stress_kPa * 1e3));
}

namespace {
// A target relative density as the engine's target void ratio (analysis/relative_density.hpp),
// with the search starting where the reference stress's line would put it: p = 0 gives 100 %
// there and p = kMaxPreparationFriction 0 %.
void set_density_target(DirectShearSetup& d, double dr) {
  const DensityLimits limits = density_limits(d.dmax_over_dmin);
  d.target_void_ratio = void_ratio_for(dr, limits);
  d.target_void_ratio_tolerance = 0.01 * kRelativeDensityTolerance * (limits.e_max - limits.e_min);
  d.preparation_friction_guess =
      std::clamp(kMaxPreparationFriction * (1.0 - 0.01 * dr), 0.0, kMaxPreparationFriction);
}
}  // namespace

DirectShearSetup to_setup(const JobSpec& s) {
  DirectShearSetup d;
  d.box_length = s.specimen.box_length_mm * 1e-3;
  d.box_height = s.specimen.box_height_mm * 1e-3;
  d.thickness = s.specimen.thickness_mm * 1e-3;
  d.d50 = s.specimen.d50_mm * 1e-3;
  d.dmax_over_dmin = s.specimen.dmax_over_dmin;
  d.tooth_height = s.specimen.tooth_height_mm * 1e-3;
  d.tooth_pitch = s.specimen.tooth_pitch_mm * 1e-3;
  d.consolidation_friction = s.specimen.consolidation_friction;
  d.growth_friction = s.specimen.growth_friction;
  if (s.specimen.relative_density) set_density_target(d, *s.specimen.relative_density);
  d.material.density = s.material.density_kg_m3;
  d.material.shear_modulus = s.material.shear_modulus_GPa * 1e9;
  d.material.poisson = s.material.poisson;
  d.material.friction = s.material.friction;
  d.material.wall_friction = s.material.wall_friction;
  d.material.rolling_friction = s.material.rolling_friction;
  d.material.damping_ratio_normal = s.material.damping_ratio_normal;
  d.material.damping_ratio_shear = s.material.damping_ratio_shear;
  d.normal_stress = s.test.normal_stress_kPa * 1e3;
  d.max_displacement = s.test.max_displacement_mm * 1e-3;
  d.shear_velocity = shear_velocity_for(s);
  d.record_interval = s.test.record_interval_mm * 1e-3;
  for (double u : s.analysis.snapshots_mm) d.snapshots.push_back(u * 1e-3);
  d.time_step_safety = s.numerics.time_step_safety;
  d.shear_time_step_safety = s.numerics.shear_time_step_safety.value_or(0.0);
  d.seed = static_cast<std::uint64_t>(s.seed);
  d.threads = s.numerics.threads >= 1 ? static_cast<int>(s.numerics.threads)
                                      : automatic_threads(direct_shear_particle_count(d));
  return d;
}

int automatic_threads(std::size_t particles) {
  // [choice] One thread per 4 000 particles: below that a second thread gains little over
  // running a second job beside it (docs/BENCHMARKS.md, throughput at 1 000 - 40 000 disks).
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<int>(std::clamp<std::size_t>(particles / 4000, 1, cores));
}

namespace {
// A 3D Hertz contact (MODEL.md §3.1) of effective radius r_star under a normal force: its
// overlap, and its stiffness dF/d(delta) = kn_coef sqrt(r_star delta), where F = (2/3) kn_coef
// sqrt(r_star) delta^(3/2) (kn_coef = 2 E*, engine/material.cpp).
struct Hertz {
  double overlap, stiffness;
};
Hertz hertz(double kn_coef, double r_star, double force) {
  const double delta = std::pow(1.5 * force / (kn_coef * std::sqrt(r_star)), 2.0 / 3.0);
  return {delta, kn_coef * std::sqrt(r_star * delta)};
}

// The extreme contacts of a run under a force-chain load of 3 sigma d_max b:
// - the largest overlap / radius: a pair of the smallest disks. At preset D 0.41 of the smallest
//   radius (measured largest 0.45), 0.86 at A (measured 0.68);
// - the largest stiffness, which with the smallest disk's mass sets the engine's step
//   (World::critical_time_step): the largest disk against a platen or wall, whose E* is twice a
//   pair's and R* the disk's radius. At preset D it is 1.9e7 N/m, 2.9x the pair of smallest disks
//   (6.6e6), which would put the estimated shearing steps at 0.58x the run's. With it the
//   estimate is 0.99x at D and 0.71-1.08x over presets A-K (22 x 14 mm box, docs/SERVICE.md;
//   short at 15-50 kPa, where the engine's largest stiffness stays near D's 1.9e7 N/m: the
//   largest force does not scale with sigma there, why was not measured); the scene test holds
//   D within 5 %. The engine's stiffness floor is taken too, as the engine does.
struct StiffestContact {
  double overlap_ratio, stiffness, mass;
};
StiffestContact stiffest_contact(const DirectShearSetup& d) {
  const double d_min = 2.0 * d.d50 / (1.0 + d.dmax_over_dmin), d_max = d_min * d.dmax_over_dmin;
  const double force = 3.0 * d.normal_stress * d_max * d.thickness;
  const double pair = pair_coefficients(d.material).kn_coef;
  const double wall = wall_coefficients(d.material).kn_coef;
  const Hertz smallest_pair = hertz(pair, 0.25 * d_min, force);
  const double r_max = 0.5 * d_max;
  const double stiffness =
      std::max({smallest_pair.stiffness, hertz(pair, 0.25 * d_max, force).stiffness,
                hertz(wall, r_max, force).stiffness,
                stiffness_floor(d.material, r_max, TimeStepConfig{}.reference_overlap_ratio)});
  return {smallest_pair.overlap / (0.5 * d_min), stiffness,
          d.material.density * std::numbers::pi * 0.25 * d_min * d_min * d.thickness};
}
}  // namespace

double estimated_overlap_ratio(const JobSpec& s) {
  return stiffest_contact(to_setup(s)).overlap_ratio;
}

double estimated_shear_steps(const JobSpec& s) {
  const DirectShearSetup d = to_setup(s);
  const StiffestContact c = stiffest_contact(d);
  // The shearing stage's step: its own safety when given.
  const double safety =
      d.shear_time_step_safety > 0.0 ? d.shear_time_step_safety : d.time_step_safety;
  const double dt = safety * damped_critical_step(d.material, c.mass, c.stiffness);
  return d.max_displacement / (d.shear_velocity * dt);
}

double expected_preparations(const JobSpec& s) { return s.specimen.relative_density ? 3.0 : 1.0; }
double max_preparations(const JobSpec& s) {
  return s.specimen.relative_density ? DirectShearSetup{}.max_preparation_tries : 1.0;
}

double estimated_particle_steps(const JobSpec& s) {
  const double steps = estimated_shear_steps(s) + max_preparations(s) * kPrepStepsBound;
  return steps * static_cast<double>(direct_shear_particle_count(to_setup(s)));
}

}  // namespace shearbox
