#include "job_spec.hpp"

#include "analysis/relative_density.hpp"
#include "spec_fields.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <thread>

namespace shearbox {

namespace {

using json = nlohmann::json;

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

std::string describe(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

std::string text_of(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// "a number in [min, max] unit", as a field's errors say it.
std::string format_range(const SpecField& f) {
  std::string s = f.kind == FieldKind::integer ? "an integer" : "a number";
  s += " in [" + text_of(f.min) + ", " + text_of(f.max) + "]";
  if (*f.unit.symbol) s += std::string(" ") + f.unit.symbol;
  return s;
}

bool is_numeric(const SpecField& f) {
  return f.kind == FieldKind::number || f.kind == FieldKind::integer;
}

template <class T>
T& ref(const SpecField& f, JobSpec& s) {
  return std::get<SpecPlace<T>>(f.place).ref(s);
}
template <class T>
const T& get(const SpecField& f, const JobSpec& s) {
  return std::get<SpecPlace<T>>(f.place).get(s);
}

void set_displacements(const SpecField& f, const json& v, JobSpec& s,
                       std::vector<FieldError>& errors) {
  const std::string unit = f.unit.symbol;
  if (!v.is_array() || v.size() > f.max_items) {
    errors.push_back({f.pointer, "must be an array of at most " + std::to_string(f.max_items) +
                                     " displacements in " + unit});
    return;
  }
  std::vector<double>& list = ref<std::vector<double>>(f, s);
  list.clear();
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!v[k].is_number() || !(v[k].get<double>() >= f.min))
      errors.push_back({f.pointer + ("/" + std::to_string(k)),
                        "must be a number >= " + text_of(f.min) + " " + unit});
    else
      list.push_back(v[k].get<double>());
  }
}

// Checks a value against its field's row and sets it; an error names the field (or a list's
// entry), the value and the limit. The preset is not set here: parse_job_spec applies it first,
// as the base the other fields override.
void set_field(const SpecField& f, const json& v, JobSpec& s, std::vector<FieldError>& errors) {
  const bool number = v.is_number();
  const double x = number ? v.get<double>() : 0.0;
  const bool in_range = number && x >= f.min && x <= f.max;
  switch (f.kind) {
    case FieldKind::preset:
      return;
    case FieldKind::text:
      if (!v.is_string() || static_cast<double>(v.get<std::string>().size()) > f.max)
        errors.push_back(
            {f.pointer, "must be a string of at most " + text_of(f.max) + " characters"});
      else
        ref<std::string>(f, s) = v.get<std::string>();
      return;
    case FieldKind::number:
    case FieldKind::integer:
      if (!in_range || (f.kind == FieldKind::integer && std::floor(x) != x))
        errors.push_back({f.pointer, "must be " + format_range(f) + ", got " + describe(v)});
      else
        ref<double>(f, s) = x;
      return;
    case FieldKind::nullable:
      if (v.is_null())
        ref<std::optional<double>>(f, s).reset();
      else if (!in_range)
        errors.push_back(
            {f.pointer, "must be null or " + format_range(f) + ", got " + describe(v)});
      else
        ref<std::optional<double>>(f, s) = x;
      return;
    case FieldKind::boolean:
      if (!v.is_boolean())
        errors.push_back({f.pointer, "must be true or false, got " + describe(v)});
      else
        ref<bool>(f, s) = v.get<bool>();
      return;
    case FieldKind::displacements:
      set_displacements(f, v, s, errors);
      return;
  }
}

// A field's value as a normalised spec carries it.
json value_of(const SpecField& f, const JobSpec& s) {
  switch (f.kind) {
    case FieldKind::preset: {
      const std::optional<std::string>& p = get<std::optional<std::string>>(f, s);
      return p ? json(*p) : json(nullptr);
    }
    case FieldKind::text:
      return get<std::string>(f, s);
    case FieldKind::number:
      return get<double>(f, s);
    case FieldKind::integer:
      return static_cast<std::int64_t>(get<double>(f, s));
    case FieldKind::nullable: {
      const std::optional<double>& x = get<std::optional<double>>(f, s);
      return x ? json(*x) : json(nullptr);
    }
    case FieldKind::boolean:
      return get<bool>(f, s);
    case FieldKind::displacements:
      return get<std::vector<double>>(f, s);
  }
  return nullptr;
}

// The first segment of a pointer: "specimen" for "/specimen/d50_mm", "seed" for "/seed".
std::string top_name(const char* pointer) {
  const std::string p = pointer;
  return p.substr(1, p.find('/', 1) - 1);
}

bool is_group(const std::string& key) {
  const std::string prefix = "/" + key + "/";
  return std::any_of(spec_fields().begin(), spec_fields().end(), [&](const SpecField& f) {
    return std::string(f.pointer).starts_with(prefix);
  });
}

// What a request may hold at its top level: the fields there, then the groups, in table order.
const std::string& top_level_names() {
  static const std::string names = [] {
    std::vector<std::string> seen;
    for (const SpecField& f : spec_fields())
      if (const std::string n = top_name(f.pointer);
          std::find(seen.begin(), seen.end(), n) == seen.end())
        seen.push_back(n);
    std::string out;
    for (const std::string& n : seen) out += (out.empty() ? "" : ", ") + n;
    return out;
  }();
  return names;
}

// The spec a request starts from: its preset's, or the defaults.
JobSpec base_of(const json& request, std::vector<FieldError>& errors) {
  if (!request.contains("preset")) return {};
  const json& p = request["preset"];
  if (p.is_null())
    return {};  // no preset: the defaults (what a normalised spec without one carries)
  if (!p.is_string()) {
    errors.push_back({"/preset", "must be a string, one of A-K"});
    return {};
  }
  try {
    return preset_spec(p.get<std::string>());
  } catch (const std::out_of_range&) {
    errors.push_back({"/preset", "unknown preset " + describe(p) + "; allowed: A, B, ..., K"});
    return {};
  }
}

// A request's fields onto its base, each checked against its row; unknown names are refused.
// The numbers are read last, in table order, so that their errors come in a stable order.
void read_fields(const json& request, JobSpec& spec, std::vector<FieldError>& errors) {
  for (const auto& [key, value] : request.items()) {
    const std::string ptr = "/" + key;
    if (const SpecField* f = find_spec_field(ptr)) {
      if (!is_numeric(*f)) set_field(*f, value, spec, errors);
      continue;
    }
    if (!is_group(key)) {
      errors.push_back({ptr, "unknown field; allowed: " + top_level_names()});
      continue;
    }
    if (!value.is_object()) {
      errors.push_back({ptr, "must be an object"});
      continue;
    }
    for (const auto& [name, v] : value.items()) {
      const std::string fptr = ptr + "/" + name;
      const SpecField* f = find_spec_field(fptr);
      if (!f)
        errors.push_back({fptr, "unknown field"});
      else if (!is_numeric(*f))
        set_field(*f, v, spec, errors);
    }
  }
  for (const SpecField& f : spec_fields()) {
    const json::json_pointer p(f.pointer);
    if (is_numeric(f) && request.contains(p)) set_field(f, request[p], spec, errors);
  }
}

// Defaults that follow other fields when the request does not give them.
void resolve_defaults(const json& request, JobSpec& spec) {
  // The window is half the box height (the paper's 28 of 56 mm) and default snapshots past the
  // end of the test are dropped.
  if (!request.contains(json::json_pointer("/analysis/window_height_mm")))
    spec.analysis.window_height_mm = 0.5 * spec.specimen.box_height_mm;
  if (!request.contains(json::json_pointer("/analysis/snapshots_mm")))
    std::erase_if(spec.analysis.snapshots_mm,
                  [&](double u) { return u > spec.test.max_displacement_mm; });
  // The shearing stage's safety (job_spec.hpp, docs/NUMERICS.md §1): at the shipped
  // time_step_safety, the shipped shearing one; at any other, every stage takes that
  // one (a request that chooses its own safety gets it for the whole run). It depends on the
  // values only, so a request that states a default normalises as one that leaves it out (the
  // idempotency rule, docs/SERVICE.md).
  if (!request.contains(json::json_pointer("/numerics/shear_time_step_safety")))
    spec.numerics.shear_time_step_safety = spec.numerics.time_step_safety == kShippedTimeStepSafety
                                               ? std::optional<double>(kShippedShearTimeStepSafety)
                                               : std::nullopt;
}

// Cross-field rules.
void check_relations(const json& request, const JobSpec& spec, std::vector<FieldError>& errors) {
  const SpecimenSpec& sp = spec.specimen;
  // A density is prepared by searching the frictions: a request may give one or the other.
  if (sp.relative_density)
    for (const char* f : {"/specimen/consolidation_friction", "/specimen/growth_friction"})
      if (request.contains(json::json_pointer(f)))
        errors.push_back({f,
                          "must not be given with /specimen/relative_density, which sets the "
                          "preparation's frictions itself"});
  const double d_max = diameter_range(sp.d50_mm, sp.dmax_over_dmin).d_max;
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
}

// Hard limits, on a spec that keeps every other rule.
void check_limits(const JobSpec& spec, const JobLimits& limits, std::vector<FieldError>& errors) {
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

}  // namespace

SpecError::SpecError(std::vector<FieldError> errors)
    : std::runtime_error([&] {
        std::string m = "invalid job spec:";
        for (const auto& e : errors) m += " " + e.pointer + ": " + e.message + ";";
        return m;
      }()),
      errors_(std::move(errors)) {}

JobSpec::JobSpec() : specimen(), material(), test(), numerics(), analysis() {
  std::vector<FieldError> errors;
  for (const SpecField& f : spec_fields()) set_field(f, f.default_value, *this, errors);
  // The defaults keep the table's own rules; one that did not would be a broken row.
  if (!errors.empty())
    throw std::logic_error(std::string("job spec table: ") + SpecError(errors).what());
}

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const PresetRow& p : kPresets) v.emplace_back(p.name);
    return v;
  }();
  return names;
}

JobSpec preset_spec(const std::string& name) {
  for (const PresetRow& p : kPresets) {
    if (name != p.name) continue;
    JobSpec s;
    s.preset = name;
    s.label = std::string("preset ") + p.name;
    s.specimen.dmax_over_dmin = p.ratio;
    s.numerics.shear_time_step_safety = kShippedShearTimeStepSafety;
    s.specimen.consolidation_friction = p.mu_p;
    s.test.normal_stress_kPa = p.sigma_kPa;
    return s;
  }
  throw std::out_of_range("unknown preset '" + name + "'");
}

JobSpec parse_job_spec(const json& request, const JobLimits& limits) {
  if (!request.is_object())
    throw SpecError(std::vector<FieldError>{{"", "the job spec must be a JSON object"}});
  std::vector<FieldError> errors;
  JobSpec spec = base_of(request, errors);
  read_fields(request, spec, errors);
  if (!errors.empty()) throw SpecError(std::move(errors));
  resolve_defaults(request, spec);
  check_relations(request, spec, errors);
  if (errors.empty()) check_limits(spec, limits, errors);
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
  json j = json::object();
  for (const SpecField& f : spec_fields()) j[json::json_pointer(f.pointer)] = value_of(f, s);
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
  for (const SpecField& f : spec_fields())
    if (f.setup) f.setup(d) = get<double>(f, s) * f.unit.si;
  // The fields the table does not map.
  if (s.specimen.relative_density) set_density_target(d, *s.specimen.relative_density);
  d.shear_velocity = shear_velocity_for(s);
  for (double u : s.analysis.snapshots_mm) d.snapshots.push_back(u * kMm.si);
  d.shear_time_step_safety = s.numerics.shear_time_step_safety.value_or(0.0);  // 0: none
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
  const auto [d_min, d_max] = diameter_range(d.d50, d.dmax_over_dmin);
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
  const double dt = safety * critical_step(c.mass, c.stiffness);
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
