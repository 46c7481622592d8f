#include "result_json.hpp"

#include <cmath>
#include <iomanip>

namespace shearbox {

namespace {
using json = nlohmann::json;

struct Column {
  const char* name;
  const char* unit;
  double BoundaryPoint::*member;
};
// physics.md §7 `curves` columns that the boundary analysis produces, in its order, plus the
// area-corrected stresses (physics.md §4). Window and fabric columns arrive with that analysis.
constexpr Column kColumns[] = {
    {"displacement_mm", "mm", &BoundaryPoint::displacement_mm},
    {"stress_ratio", "", &BoundaryPoint::stress_ratio},
    {"stress_ratio_lower", "", &BoundaryPoint::stress_ratio_lower},
    {"shear_force_N", "N", &BoundaryPoint::shear_force_N},
    {"normal_force_N", "N", &BoundaryPoint::normal_force_N},
    {"shear_stress_kPa", "kPa", &BoundaryPoint::shear_stress_kPa},
    {"normal_stress_kPa", "kPa", &BoundaryPoint::normal_stress_kPa},
    {"shear_stress_corrected_kPa", "kPa", &BoundaryPoint::shear_stress_corrected_kPa},
    {"normal_stress_corrected_kPa", "kPa", &BoundaryPoint::normal_stress_corrected_kPa},
    {"vertical_displacement_mm", "mm", &BoundaryPoint::vertical_displacement_mm},
    {"platen_rotation_deg", "deg", &BoundaryPoint::platen_rotation_deg},
    {"coordination_number", "", &BoundaryPoint::coordination_number},
};

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
}  // namespace

const json& parameter_units() {
  static const json units = {
      {"particle_count", ""},
      {"porosity", ""},
      {"void_ratio", ""},
      {"coordination_number", ""},
      {"peak_stress_ratio", ""},
      {"peak_phi_ds_deg", "deg"},
      {"peak_displacement_mm", "mm"},
      {"peak_shear_stress_kPa", "kPa"},
      {"peak_vertical_displacement_mm", "mm"},
      {"peak_psi_deg", "deg"},
      {"critical_stress_ratio", ""},
      {"critical_phi_ds_deg", "deg"},
      {"critical_shear_stress_kPa", "kPa"},
      {"critical_state_reached", ""},
      {"critical_from_mm", "mm"},
      {"inertial_number", ""},
      {"shear_velocity_mm_per_min", "mm/min"},
      {"quasi_static_mismatch", ""},
      {"max_overlap_ratio", ""},
      {"time_step_s", "s"},
      {"steps", ""},
      {"wall_time_s", "s"},
      {"particle_steps_per_s", "1/s"},
      {"specimen_height_mm", "mm"},
      {"consolidation_steps", ""},
      {"consolidation_unbalanced_ratio", ""},
  };
  return units;
}

JobResult analyse(const JobSpec& spec, const DirectShearResult& run) {
  JobResult r;
  const DirectShearSetup setup = to_setup(spec);
  r.curves = boundary_curves(run.records, setup.box_length, setup.thickness);
  r.boundary = boundary_parameters(r.curves);
  const BoundaryParameters& b = r.boundary;
  json& p = r.parameters;
  p["particle_count"] = run.specimen.particle_count;
  p["porosity"] = run.specimen.porosity;
  p["void_ratio"] = run.specimen.void_ratio;
  p["coordination_number"] = run.specimen.coordination_number;
  p["specimen_height_mm"] = run.specimen.height * 1e3;
  p["consolidation_steps"] = run.specimen.consolidation_steps;
  p["consolidation_unbalanced_ratio"] = run.specimen.unbalanced_ratio;
  p["peak_stress_ratio"] = b.peak_stress_ratio;
  p["peak_phi_ds_deg"] = b.peak_phi_ds_deg;
  p["peak_displacement_mm"] = b.peak_displacement_mm;
  p["peak_shear_stress_kPa"] = b.peak_shear_stress_kPa;
  p["peak_vertical_displacement_mm"] = b.peak_vertical_displacement_mm;
  p["peak_psi_deg"] = b.peak_psi_deg;
  p["critical_state_reached"] = b.critical_state_reached;
  p["critical_stress_ratio"] = optional_number(b.critical_stress_ratio);
  p["critical_phi_ds_deg"] = optional_number(b.critical_phi_ds_deg);
  p["critical_shear_stress_kPa"] = optional_number(b.critical_shear_stress_kPa);
  p["critical_from_mm"] = optional_number(b.critical_from_mm);
  p["inertial_number"] = inertial_number_of(spec);
  p["shear_velocity_mm_per_min"] = shear_velocity_for(spec) * 1e3 * 60.0;
  p["quasi_static_mismatch"] = b.quasi_static_mismatch;
  p["max_overlap_ratio"] = run.max_overlap_ratio;
  p["time_step_s"] = run.time_step;
  p["steps"] = run.steps;
  p["wall_time_s"] = run.wall_time;
  p["particle_steps_per_s"] = run.particle_steps_per_s;
  return r;
}

json curves_json(const std::vector<BoundaryPoint>& curves) {
  json j;
  j["columns"] = json::object();
  j["units"] = json::object();
  for (const Column& c : kColumns) {
    json values = json::array();
    for (const BoundaryPoint& p : curves) values.push_back(p.*(c.member));
    j["columns"][c.name] = std::move(values);
    j["units"][c.name] = c.unit;
  }
  return j;
}

void write_curves_csv(std::ostream& out, const std::vector<BoundaryPoint>& curves) {
  bool first = true;
  for (const Column& c : kColumns) {
    out << (first ? "" : ",") << c.name;  // the unit is the name's suffix (physics.md §7)
    first = false;
  }
  out << "\n" << std::setprecision(10);
  for (const BoundaryPoint& p : curves) {
    first = true;
    for (const Column& c : kColumns) {
      out << (first ? "" : ",") << p.*(c.member);
      first = false;
    }
    out << "\n";
  }
}

}  // namespace shearbox
