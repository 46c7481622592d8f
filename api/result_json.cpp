#include "result_json.hpp"

#include "analysis/relative_density.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>

namespace shearbox {

namespace {
using json = nlohmann::json;

struct Column {
  const char* name;
  const char* unit;
  double BoundaryPoint::*member;
};
// MODEL.md §9 `curves` columns that the boundary analysis produces, in its order, plus the
// area-corrected stresses (MODEL.md §6). Window and fabric columns arrive with that analysis.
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
json text_or_null(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }
}  // namespace

const json& parameter_units() {
  static const json units = {
      {"particle_count", ""},
      {"porosity", ""},
      {"void_ratio", ""},
      {"coordination_number", ""},
      {"order_psi6", ""},
      {"relative_density", "%"},
      {"preparation_version", ""},
      {"preparation_growth_friction", ""},
      {"preparation_consolidation_friction", ""},
      {"preparation_tries", ""},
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
      {"critical_source", ""},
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
      {"specimen_from_cache", ""},
      {"threads", ""},
      {"consolidation_unbalanced_ratio", ""},
      {"window_peak_ratio_ps", ""},
      {"window_peak_ratio_ds", ""},
      {"window_peak_phi_ps_deg", "deg"},
      {"window_peak_phi_ds_deg", "deg"},
      {"window_peak_displacement_mm", "mm"},
      {"window_critical_phi_ps_deg", "deg"},
      {"window_peak_psi_deg", "deg"},
      {"peak_delta_deg", "deg"},
      {"peak_c", ""},
      {"peak_A_deg", "deg"},
      {"peak_eta_deg", "deg"},
      {"peak_alpha_deg", "deg"},
      {"peak_beta_deg", "deg"},
      {"flow_rule_phi_ps_deg", "deg"},
      {"flow_rule_phi_crit_deg", "deg"},
      {"flow_rule_critical_source", ""},
      {"flow_rule_residual_deg", "deg"},
      {"davis_phi_ds_deg", "deg"},
      {"peak_a", ""},
      {"peak_a_n", ""},
      {"peak_a_s", ""},
      {"peak_a_w", ""},
      {"fabric_stress_error", ""},
      {"theta_C_deg", "deg"},
      {"theta_R_deg", "deg"},
      {"band_angle_deg", "deg"},
      {"band_thickness_d50", ""},
      {"band_curvature_per_mm", "1/mm"},
      {"band_onset_mm", "mm"},
      {"analysis_time_s", "s"},
      {"energy_balance_error", ""},
      {"quasi_static", ""},
  };
  return units;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
// Field values rounded to 1e-6 (strain resolution far below the grid's noise) keep field
// documents small: the shortest round-trip form of a rounded double has few digits.
double rounded(double v) { return std::round(v * 1e6) / 1e6; }

void add_boundary_columns(const std::vector<BoundaryPoint>& curves, CurveTable& t) {
  for (const Column& c : kColumns) {
    if (std::string_view(c.name) == "coordination_number") continue;  // last, as in §7
    CurveColumn col{c.name, c.unit, {}};
    for (const BoundaryPoint& p : curves) col.values.push_back(p.*(c.member));
    t.push_back(std::move(col));
  }
}

// Energy terms of the shearing stage per record (MODEL.md §8), each counted from the first
// record like the balance (engine/direct_shear.cpp): work in = stored + dissipated + residual.
void add_energy_columns(const std::vector<ShearRecord>& records, CurveTable& t) {
  if (records.empty()) return;
  const ShearRecord& r0 = records.front();
  auto column = [&](const char* name, auto value) {
    CurveColumn col{name, "J", {}};
    for (const ShearRecord& q : records) col.values.push_back(value(q));
    t.push_back(std::move(col));
  };
  column("boundary_work_J",
         [&](const ShearRecord& q) { return q.boundary_work - r0.boundary_work; });
  column("kinetic_energy_J", [](const ShearRecord& q) { return q.kinetic_energy; });
  column("elastic_energy_J", [](const ShearRecord& q) { return q.elastic_energy; });
  column("normal_dissipation_J",
         [&](const ShearRecord& q) { return q.normal_dissipation - r0.normal_dissipation; });
  column("tangential_dissipation_J", [&](const ShearRecord& q) {
    return q.tangential_dissipation - r0.tangential_dissipation;
  });
  column("rolling_dissipation_J",
         [&](const ShearRecord& q) { return q.rolling_dissipation - r0.rolling_dissipation; });
  column("energy_residual_J", [&](const ShearRecord& q) { return energy_residual(r0, q); });
}

void add_window_columns(const std::vector<WindowRecord>& w, bool stress, bool fabric,
                        CurveTable& t) {
  auto column = [&](const char* name, const char* unit, auto value) {
    CurveColumn col{name, unit, {}};
    for (const WindowRecord& r : w) col.values.push_back(value(r));
    t.push_back(std::move(col));
  };
  auto dil = [](const WindowRecord& r, double Dilatancy::*m) {
    return r.dilatancy ? deg((*r.dilatancy).*m) : kNaN;
  };
  if (stress) {
    column("window_ratio_ps", "", [](const WindowRecord& r) { return r.stress.ratio_ps; });
    column("window_ratio_ds", "", [](const WindowRecord& r) { return r.stress.ratio_ds; });
    column("window_sigma1_angle_deg", "deg",
           [](const WindowRecord& r) { return deg(r.stress.angle1); });
    column("window_psi_deg", "deg", [&](const WindowRecord& r) { return dil(r, &Dilatancy::psi); });
    column("window_delta_deg", "deg",
           [&](const WindowRecord& r) { return dil(r, &Dilatancy::delta); });
    column("window_A_deg", "deg", [&](const WindowRecord& r) { return dil(r, &Dilatancy::A); });
  }
  if (fabric) {
    auto fab = [](const WindowRecord& r, double Anisotropy::*m, bool angle) {
      if (!r.fabric || r.fabric->contacts < 3) return kNaN;
      return angle ? deg((*r.fabric).*m) : (*r.fabric).*m;
    };
    column("a", "", [&](const WindowRecord& r) { return fab(r, &Anisotropy::a, false); });
    column("a_n", "", [&](const WindowRecord& r) { return fab(r, &Anisotropy::a_n, false); });
    column("a_s", "", [&](const WindowRecord& r) { return fab(r, &Anisotropy::a_s, false); });
    column("a_w", "", [&](const WindowRecord& r) { return fab(r, &Anisotropy::a_w, false); });
    column("theta_a_deg", "deg",
           [&](const WindowRecord& r) { return fab(r, &Anisotropy::theta_a, true); });
    column("theta_n_deg", "deg",
           [&](const WindowRecord& r) { return fab(r, &Anisotropy::theta_n, true); });
    column("theta_s_deg", "deg",
           [&](const WindowRecord& r) { return fab(r, &Anisotropy::theta_s, true); });
  }
}

// Window parameters (MODEL.md §7.3, §9). "Peak" is the record of the window's largest
// (tau/sigma)_ps, where Rowe's flow rule relates the peak stress ratio to the dilatancy.
void window_parameters(const std::vector<WindowRecord>& w, const BoundaryParameters& b, bool fabric,
                       json& p) {
  if (w.empty()) return;
  std::size_t peak = 0, peak_ds = 0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w[k].stress.ratio_ps > w[peak].stress.ratio_ps) peak = k;
    if (w[k].stress.ratio_ds > w[peak_ds].stress.ratio_ds) peak_ds = k;
  }
  const StressState& s = w[peak].stress;
  p["window_peak_ratio_ps"] = s.ratio_ps;
  p["window_peak_phi_ps_deg"] = deg(s.phi_ps);
  p["window_peak_displacement_mm"] = w[peak].displacement * 1e3;
  p["window_peak_ratio_ds"] = w[peak_ds].stress.ratio_ds;
  p["window_peak_phi_ds_deg"] = deg(w[peak_ds].stress.phi_ds);
  p["peak_beta_deg"] = deg(s.beta);
  // Critical phi_ps: the mean over the records the boundary's critical values average (its
  // critical-state window, or the last 2 mm when the criterion is not met), so the window and the
  // boundary describe the same part of the test; the flow rule uses it too. Compared in mm, as
  // the boundary computed critical_from_mm, so its first record is included exactly.
  auto mean_phi_ps_from = [&](double from_mm) {
    double sum = 0.0;
    int n = 0;
    for (const WindowRecord& r : w)
      if (r.displacement * 1e3 >= from_mm) {
        sum += r.stress.phi_ps;
        ++n;
      }
    return n > 0 ? sum / n : kNaN;
  };
  const double phi_crit = b.critical_from_mm ? mean_phi_ps_from(*b.critical_from_mm) : kNaN;
  p["window_critical_phi_ps_deg"] = number_or_null(deg(phi_crit));
  p["flow_rule_critical_source"] = text_or_null(b.critical_source);
  p["flow_rule_phi_crit_deg"] = number_or_null(deg(phi_crit));
  const std::optional<Dilatancy>& d = w[peak].dilatancy;
  p["theta_C_deg"] = deg(0.5 * (s.phi_ps - s.beta));
  if (d) {
    p["window_peak_psi_deg"] = number_or_null(deg(d->psi));
    p["peak_delta_deg"] = number_or_null(deg(d->delta));
    p["peak_c"] = number_or_null(d->c);
    p["peak_A_deg"] = number_or_null(deg(d->A));
    p["peak_eta_deg"] = number_or_null(deg(d->eta));
    p["peak_alpha_deg"] = number_or_null(deg(d->alpha));
    p["theta_R_deg"] = number_or_null(deg(d->theta_R));
    const double rowe = rowe_phi_ps(phi_crit, d->A);
    p["flow_rule_phi_ps_deg"] = number_or_null(deg(rowe));
    p["flow_rule_residual_deg"] = number_or_null(deg(s.phi_ps - rowe));
    p["davis_phi_ds_deg"] = number_or_null(deg(davis_phi_ds(s.phi_ps, d->psi)));
  } else {
    for (const char* k : {"window_peak_psi_deg", "peak_delta_deg", "peak_c", "peak_A_deg",
                          "peak_eta_deg", "peak_alpha_deg", "theta_R_deg", "flow_rule_phi_ps_deg",
                          "flow_rule_residual_deg", "davis_phi_ds_deg"})
      p[k] = nullptr;
  }
  if (fabric && w[peak].fabric && w[peak].fabric->contacts >= 3) {
    const Anisotropy& f = *w[peak].fabric;
    p["peak_a"] = f.a;
    p["peak_a_n"] = f.a_n;
    p["peak_a_s"] = f.a_s;
    p["peak_a_w"] = f.a_w;
    const Sym2 e = f.rebuilt_stress - s.sigma;
    const double norm_s = std::hypot(s.sigma.xx, s.sigma.yy, std::sqrt(2.0) * s.sigma.xy);
    p["fabric_stress_error"] =
        std::hypot(e.xx, e.yy, std::sqrt(2.0) * e.xy) / std::max(norm_s, 1e-300);
  }
}

// The contact fabric at the window's peak record (the record window_parameters calls peak): the
// binned data and the fitted coefficients (MODEL.md §7.4), which the rose diagrams draw.
json fabric_json(const std::vector<WindowRecord>& w) {
  std::size_t peak = 0;
  for (std::size_t k = 0; k < w.size(); ++k)
    if (w[k].stress.ratio_ps > w[peak].stress.ratio_ps) peak = k;
  if (w.empty() || !w[peak].fabric || w[peak].fabric->contacts < 3) return nullptr;
  const Anisotropy& f = *w[peak].fabric;
  const std::size_t bins = f.bin_density.size();
  json theta = json::array(), density = json::array(), fn = json::array(), fs = json::array();
  for (std::size_t k = 0; k < bins; ++k) {
    theta.push_back((static_cast<double>(k) + 0.5) * 180.0 / static_cast<double>(bins));
    density.push_back(number_or_null(f.bin_density[k]));
    fn.push_back(number_or_null(f.bin_normal_force[k]));
    fs.push_back(number_or_null(f.bin_shear_force[k]));
  }
  return {{"displacement_mm", w[peak].displacement * 1e3},
          {"contacts", f.contacts},
          {"theta_deg", theta},
          {"contact_density", density},
          {"normal_force_N", fn},
          {"shear_force_N", fs},
          {"fit",
           {{"a", f.a},
            {"theta_a_deg", deg(f.theta_a)},
            {"a_n", f.a_n},
            {"theta_n_deg", deg(f.theta_n)},
            {"a_s", f.a_s},
            {"theta_s_deg", deg(f.theta_s)},
            {"a_w", f.a_w},
            {"f0_N", f.f0}}}};
}

json grid_json(const GridSpec& g) {
  return {{"x0_mm", g.x0 * 1e3},
          {"y0_mm", g.y0 * 1e3},
          {"dx_mm", g.dx * 1e3},
          {"dy_mm", g.dy * 1e3},
          {"nx", g.nx},
          {"ny", g.ny},
          {"order", "row-major: index = j * nx + i, x = x0 + i dx, y = y0 + j dy (reference)"}};
}

json field_json(const StrainFieldSnapshot& f) {
  auto values = [](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(rounded(x));
    return a;
  };
  return {{"displacement_mm", f.displacement * 1e3},
          {"strain_measure", "green_st_venant, compression positive"},
          {"grid", grid_json(f.grid)},
          {"e12", values(f.e12)},
          {"volumetric", values(f.volumetric)},
          {"deviatoric", values(f.deviatoric)}};
}

json band_json(const BandSnapshot& b, double d50) {
  json spans = json::array();
  const auto& c = b.columns;
  for (std::size_t i = 0; i < c.size();) {
    if (!c[i].localised) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < c.size() && c[j + 1].localised) ++j;
    spans.push_back({c[i].x * 1e3, c[j].x * 1e3});
    i = j + 1;
  }
  json x = json::array(), y = json::array();
  for (const BandColumnProfile& col : c)
    if (col.localised) {
      x.push_back(col.x * 1e3);
      y.push_back(col.y_peak * 1e3);
    }
  json j = {{"displacement_mm", b.displacement * 1e3},
            {"localised_fraction", b.localised_fraction},
            {"spans", b.spans},
            {"localised_spans_mm", spans},
            {"peak_line", {{"x_mm", x}, {"y_mm", y}}}};
  j["band_angle_deg"] = b.has_line ? json(deg(b.angle)) : json(nullptr);
  j["intercept_mm"] = b.has_line ? json(b.intercept * 1e3) : json(nullptr);
  j["band_curvature_per_mm"] = b.has_line ? json(b.curvature * 1e-3) : json(nullptr);
  j["band_thickness_d50"] = b.has_line ? json(b.thickness / d50) : json(nullptr);
  return j;
}

json columns_json(const DirectShearResult& run, const ShearSnapshot& snap) {
  json cols = json::array();
  for (int c = 0; c < 16; ++c) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < run.column.size(); ++i)
      if (run.column[i] == c) idx.push_back(i);
    std::sort(idx.begin(), idx.end(),
              [&](std::size_t a, std::size_t b) { return run.y0[a] < run.y0[b]; });
    json x0 = json::array(), y0 = json::array(), x = json::array(), y = json::array();
    for (std::size_t i : idx) {
      x0.push_back(run.x0[i] * 1e3);
      y0.push_back(run.y0[i] * 1e3);
      x.push_back(snap.x[i] * 1e3);
      y.push_back(snap.y[i] * 1e3);
    }
    cols.push_back({{"column", c}, {"x0_mm", x0}, {"y0_mm", y0}, {"x_mm", x}, {"y_mm", y}});
  }
  return {{"displacement_mm", snap.displacement * 1e3}, {"columns", cols}};
}

}  // namespace

JobResult analyse(const JobSpec& spec, const DirectShearResult& run, const WindowRecorder* window) {
  const auto t0 = std::chrono::steady_clock::now();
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
  p["order_psi6"] = run.specimen.order_psi6;
  p["relative_density"] = relative_density_percent(run.specimen.void_ratio,
                                                   density_limits(spec.specimen.dmax_over_dmin));
  p["preparation_version"] = kPreparationVersion;
  p["preparation_growth_friction"] = run.specimen.growth_friction;
  p["preparation_consolidation_friction"] = run.specimen.consolidation_friction;
  p["preparation_tries"] = run.specimen.preparation_tries;
  p["specimen_height_mm"] = run.specimen.height * 1e3;
  p["consolidation_steps"] = run.specimen.consolidation_steps;
  p["consolidation_unbalanced_ratio"] = run.specimen.unbalanced_ratio;
  p["specimen_from_cache"] = run.specimen_from_cache;
  p["peak_stress_ratio"] = b.peak_stress_ratio;
  p["peak_phi_ds_deg"] = b.peak_phi_ds_deg;
  p["peak_displacement_mm"] = b.peak_displacement_mm;
  p["peak_shear_stress_kPa"] = b.peak_shear_stress_kPa;
  p["peak_vertical_displacement_mm"] = b.peak_vertical_displacement_mm;
  p["peak_psi_deg"] = b.peak_psi_deg;
  p["critical_state_reached"] = b.critical_state_reached;
  p["critical_source"] = text_or_null(b.critical_source);
  p["critical_stress_ratio"] = optional_number(b.critical_stress_ratio);
  p["critical_phi_ds_deg"] = optional_number(b.critical_phi_ds_deg);
  p["critical_shear_stress_kPa"] = optional_number(b.critical_shear_stress_kPa);
  p["critical_from_mm"] = optional_number(b.critical_from_mm);
  p["inertial_number"] = inertial_number_of(spec);
  p["shear_velocity_mm_per_min"] = shear_velocity_for(spec) * 1e3 * 60.0;
  p["quasi_static_mismatch"] = b.quasi_static_mismatch;
  // [choice] Quasi-static when the upper and lower box forces agree to 5 % (MODEL.md §6):
  // the criterion for the default inertial number; above it the curves carry inertia.
  p["quasi_static"] = b.quasi_static_mismatch < 0.05;
  p["max_overlap_ratio"] = run.max_overlap_ratio;
  p["energy_balance_error"] = run.energy_balance_error;
  p["time_step_s"] = run.time_step;
  p["steps"] = run.steps;
  p["wall_time_s"] = run.wall_time;
  p["particle_steps_per_s"] = run.particle_steps_per_s;

  const AnalysisSpec& an = spec.analysis;
  add_boundary_columns(r.curves, r.table);
  add_energy_columns(run.records, r.table);
  if (window && window->records().size() == r.curves.size()) {
    r.window = window->records();
    add_window_columns(r.window, an.window, an.anisotropy, r.table);
    if (an.window) window_parameters(r.window, b, an.anisotropy, p);
    if (an.anisotropy) r.fabric = fabric_json(r.window);
  }
  CurveColumn z{"coordination_number", "", {}};
  for (const BoundaryPoint& q : r.curves) z.values.push_back(q.coordination_number);
  r.table.push_back(std::move(z));

  // Snapshots: strain fields (stored when asked for), bands (from the fields), columns.
  const bool need_fields = (an.strain_field || an.bands) && !run.snapshots.empty();
  if (need_fields) {
    const GridSpec g = specimen_grid(run.x0, run.y0, run.radius, setup.box_length,
                                     an.grid_dx_mm * 1e-3, an.grid_dy_mm * 1e-3);
    const StrainGrid grid(g, ParticleState{run.x0, run.y0, run.theta0}, run.radius);
    json fields = json::array();
    for (const ShearSnapshot& snap : run.snapshots) {
      const StrainFieldSnapshot f =
          strain_field_snapshot(grid, ParticleState{snap.x, snap.y, snap.theta}, snap.displacement);
      if (an.strain_field) fields.push_back(field_json(f));
      if (an.bands) r.bands.push_back(detect_band(f, 0.5 * an.window_height_mm * 1e-3));
    }
    if (an.strain_field) r.fields = std::move(fields);
  }
  if (an.bands) {
    json snaps = json::array();
    const BandSnapshot* observed = nullptr;  // the last snapshot with a band across the box
    std::optional<double> onset;
    for (const BandSnapshot& s : r.bands) {
      snaps.push_back(band_json(s, setup.d50));
      if (s.spans && s.has_line) {
        observed = &s;
        if (!onset) onset = s.displacement * 1e3;
      }
    }
    p["band_angle_deg"] = observed ? json(deg(observed->angle)) : json(nullptr);
    p["band_thickness_d50"] = observed ? json(observed->thickness / setup.d50) : json(nullptr);
    p["band_curvature_per_mm"] = observed ? json(observed->curvature * 1e-3) : json(nullptr);
    p["band_onset_mm"] = optional_number(onset);
    r.bands_doc = {{"theta_C_deg", p.value("theta_C_deg", json(nullptr))},
                   {"theta_R_deg", p.value("theta_R_deg", json(nullptr))},
                   {"band_angle_deg", p["band_angle_deg"]},
                   {"band_thickness_d50", p["band_thickness_d50"]},
                   {"band_curvature_per_mm", p["band_curvature_per_mm"]},
                   {"band_onset_mm", p["band_onset_mm"]},
                   {"snapshots", snaps}};
  }
  if (!run.snapshots.empty()) {
    json cols = json::array();
    for (const ShearSnapshot& snap : run.snapshots) cols.push_back(columns_json(run, snap));
    r.columns = std::move(cols);
  }
  // Cost of the analyses: the observer's time during the run plus this post-run pass (the
  // engine's own time is wall_time_s minus the observer's share).
  const double post = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p["analysis_time_s"] = post + (window ? window->busy_seconds() : 0.0);
  return r;
}

json curves_json(const CurveTable& table) {
  json j;
  j["columns"] = json::object();
  j["units"] = json::object();
  for (const CurveColumn& c : table) {
    json values = json::array();
    for (double v : c.values) values.push_back(number_or_null(v));
    j["columns"][c.name] = std::move(values);
    j["units"][c.name] = c.unit;
  }
  return j;
}

void write_curves_csv(std::ostream& out, const CurveTable& table) {
  for (std::size_t c = 0; c < table.size(); ++c)
    out << (c ? "," : "") << table[c].name;  // the unit is the name's suffix (MODEL.md §9)
  out << "\n" << std::setprecision(10);
  const std::size_t rows = table.empty() ? 0 : table.front().values.size();
  for (std::size_t k = 0; k < rows; ++k) {
    for (std::size_t c = 0; c < table.size(); ++c) {
      if (c) out << ",";
      const double v = table[c].values[k];
      if (std::isfinite(v)) out << v;
    }
    out << "\n";
  }
}

}  // namespace shearbox
