#include "api/parameter_list.hpp"

#include <cmath>
#include <string>

#include "analysis/relative_density.hpp"

namespace shearbox {

namespace {

using json = nlohmann::json;
using In = ParameterInputs;
using enum ParameterSource;
using enum ParameterShown;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json text_or_null(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

const SpecimenState& specimen_of(const In& i) { return i.run.specimen; }
const WindowParameters& window_of(const In& i) { return *i.window; }
// A dilatancy parameter at the window's peak: null where the peak's increment has none.
template <class F>
json at_peak_dilatancy(const In& i, F value) {
  return i.window->dilatancy ? number_or_null(value(*i.window->dilatancy)) : json(nullptr);
}
const PeakFabric& fabric_of(const In& i) { return *i.window->fabric; }

// MODEL.md §9, group by group. The status summary holds the figures a job list compares: the
// peak and critical strength, the peak dilation, the specimen's size and density, the cost.
constexpr ParameterInfo kParameters[] = {
    // Specimen after consolidation (MODEL.md §5).
    {"particle_count", "", summary, run,
     [](const In& i) { return json(specimen_of(i).particle_count); }},
    {"porosity", "", summary, run, [](const In& i) { return json(specimen_of(i).porosity); }},
    {"void_ratio", "", results, run, [](const In& i) { return json(specimen_of(i).void_ratio); }},
    {"coordination_number", "", results, run,
     [](const In& i) { return json(specimen_of(i).coordination_number); }},
    {"order_psi6", "", results, run, [](const In& i) { return json(specimen_of(i).order_psi6); }},
    {"relative_density", "%", results, run,
     [](const In& i) {
       return json(relative_density_percent(specimen_of(i).void_ratio,
                                            density_limits(i.spec.specimen.dmax_over_dmin)));
     }},
    {"preparation_version", "", results, run, [](const In&) { return json(kPreparationVersion); }},
    {"preparation_growth_friction", "", results, run,
     [](const In& i) { return json(specimen_of(i).growth_friction); }},
    {"preparation_consolidation_friction", "", results, run,
     [](const In& i) { return json(specimen_of(i).consolidation_friction); }},
    {"preparation_tries", "", results, run,
     [](const In& i) { return json(specimen_of(i).preparation_tries); }},
    {"specimen_height_mm", "mm", results, run,
     [](const In& i) { return json(specimen_of(i).height * 1e3); }},
    {"consolidation_steps", "", results, run,
     [](const In& i) { return json(specimen_of(i).consolidation_steps); }},
    {"consolidation_unbalanced_ratio", "", results, run,
     [](const In& i) { return json(specimen_of(i).unbalanced_ratio); }},
    {"specimen_from_cache", "", results, run,
     [](const In& i) { return json(i.run.specimen_from_cache); }},
    // Boundary (MODEL.md §6).
    {"peak_stress_ratio", "", summary, run,
     [](const In& i) { return json(i.boundary.peak_stress_ratio); }},
    {"peak_phi_ds_deg", "deg", summary, run,
     [](const In& i) { return json(i.boundary.peak_phi_ds_deg); }},
    {"peak_displacement_mm", "mm", summary, run,
     [](const In& i) { return json(i.boundary.peak_displacement_mm); }},
    {"peak_shear_stress_kPa", "kPa", summary, run,
     [](const In& i) { return json(i.boundary.peak_shear_stress_kPa); }},
    {"peak_vertical_displacement_mm", "mm", results, run,
     [](const In& i) { return json(i.boundary.peak_vertical_displacement_mm); }},
    {"peak_psi_deg", "deg", summary, run,
     [](const In& i) { return json(i.boundary.peak_psi_deg); }},
    {"critical_stress_ratio", "", results, run,
     [](const In& i) { return optional_number(i.boundary.critical_stress_ratio); }},
    {"critical_phi_ds_deg", "deg", summary, run,
     [](const In& i) { return optional_number(i.boundary.critical_phi_ds_deg); }},
    {"critical_shear_stress_kPa", "kPa", results, run,
     [](const In& i) { return optional_number(i.boundary.critical_shear_stress_kPa); }},
    {"critical_state_reached", "", summary, run,
     [](const In& i) { return json(i.boundary.critical_state_reached); }},
    {"critical_source", "", summary, run,
     [](const In& i) { return text_or_null(i.boundary.critical_source); }},
    {"critical_from_mm", "mm", results, run,
     [](const In& i) { return optional_number(i.boundary.critical_from_mm); }},
    // Window (MODEL.md §7.1, §7.3).
    {"window_peak_ratio_ps", "", results, window,
     [](const In& i) { return json(window_of(i).peak_ratio_ps); }},
    {"window_peak_ratio_ds", "", results, window,
     [](const In& i) { return json(window_of(i).peak_ratio_ds); }},
    {"window_peak_phi_ps_deg", "deg", results, window,
     [](const In& i) { return json(window_of(i).peak_phi_ps_deg); }},
    {"window_peak_phi_ds_deg", "deg", results, window,
     [](const In& i) { return json(window_of(i).peak_phi_ds_deg); }},
    {"window_peak_displacement_mm", "mm", results, window,
     [](const In& i) { return json(window_of(i).peak_displacement_mm); }},
    {"window_critical_phi_ps_deg", "deg", results, window,
     [](const In& i) { return number_or_null(window_of(i).critical_phi_ps_deg); }},
    {"window_peak_psi_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.psi_deg; });
     }},
    {"peak_delta_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.delta_deg; });
     }},
    {"peak_c", "", results, window,
     [](const In& i) { return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.c; }); }},
    {"peak_A_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.A_deg; });
     }},
    {"peak_eta_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.eta_deg; });
     }},
    {"peak_alpha_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.alpha_deg; });
     }},
    {"peak_beta_deg", "deg", results, window,
     [](const In& i) { return json(window_of(i).peak_beta_deg); }},
    {"flow_rule_phi_ps_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.flow_rule_phi_ps_deg; });
     }},
    {"flow_rule_phi_crit_deg", "deg", results, window,
     [](const In& i) { return number_or_null(window_of(i).critical_phi_ps_deg); }},
    {"flow_rule_critical_source", "", results, window,
     [](const In& i) { return text_or_null(i.boundary.critical_source); }},
    {"flow_rule_residual_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.flow_rule_residual_deg; });
     }},
    {"davis_phi_ds_deg", "deg", results, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.davis_phi_ds_deg; });
     }},
    // Fabric at the window's peak (MODEL.md §7.4).
    {"peak_a", "", results, fabric, [](const In& i) { return json(fabric_of(i).a); }},
    {"peak_a_n", "", results, fabric, [](const In& i) { return json(fabric_of(i).a_n); }},
    {"peak_a_s", "", results, fabric, [](const In& i) { return json(fabric_of(i).a_s); }},
    {"peak_a_w", "", results, fabric, [](const In& i) { return json(fabric_of(i).a_w); }},
    {"fabric_stress_error", "", results, fabric,
     [](const In& i) { return json(fabric_of(i).stress_error); }},
    // Band orientations at the window's peak and the observed band (MODEL.md §7.3, §7.5).
    {"theta_C_deg", "deg", bands_document, window,
     [](const In& i) { return json(window_of(i).theta_C_deg); }},
    {"theta_R_deg", "deg", bands_document, window,
     [](const In& i) {
       return at_peak_dilatancy(i, [](const PeakDilatancy& d) { return d.theta_R_deg; });
     }},
    {"band_angle_deg", "deg", bands_document, bands,
     [](const In& i) { return optional_number(i.bands->angle_deg); }},
    {"band_thickness_d50", "", bands_document, bands,
     [](const In& i) { return optional_number(i.bands->thickness_d50); }},
    {"band_curvature_per_mm", "1/mm", bands_document, bands,
     [](const In& i) { return optional_number(i.bands->curvature_per_mm); }},
    {"band_onset_mm", "mm", bands_document, bands,
     [](const In& i) { return optional_number(i.bands->onset_mm); }},
    // Quality and cost (MODEL.md §5.4, §6, §8).
    {"inertial_number", "", results, run,
     [](const In& i) { return json(inertial_number_of(i.spec)); }},
    {"shear_velocity_mm_per_min", "mm/min", results, run,
     [](const In& i) { return json(shear_velocity_for(i.spec) * 1e3 * 60.0); }},
    {"quasi_static", "", results, run,
     [](const In& i) { return json(is_quasi_static(i.boundary)); }},
    {"quasi_static_mismatch", "", results, run,
     [](const In& i) { return json(i.boundary.quasi_static_mismatch); }},
    {"energy_balance_error", "", results, run,
     [](const In& i) { return json(i.run.energy_balance_error); }},
    {"max_overlap_ratio", "", results, run,
     [](const In& i) { return json(i.run.max_overlap_ratio); }},
    {"time_step_s", "s", results, run, [](const In& i) { return json(i.run.time_step); }},
    {"steps", "", results, run, [](const In& i) { return json(i.run.steps); }},
    {"threads", "", results, runner, [](const In& i) { return json(*i.threads); }},
    {"wall_time_s", "s", summary, run, [](const In& i) { return json(i.run.wall_time); }},
    {"analysis_time_s", "s", results, run, [](const In& i) { return json(i.analysis_time_s); }},
    {"particle_steps_per_s", "1/s", results, run,
     [](const In& i) { return json(i.run.particle_steps_per_s); }},
};

bool present(ParameterSource source, const In& i) {
  switch (source) {
    case run:
      return true;
    case window:
      return i.window != nullptr;
    case fabric:
      return i.window != nullptr && i.window->fabric.has_value();
    case bands:
      return i.bands != nullptr;
    case runner:
      return i.threads.has_value();
  }
  return false;
}

}  // namespace

std::span<const ParameterInfo> parameter_list() { return kParameters; }

json parameters_json(const In& inputs) {
  json p = json::object();
  for (const ParameterInfo& info : kParameters)
    if (present(info.source, inputs)) p[info.name] = info.value(inputs);
  return p;
}

}  // namespace shearbox
