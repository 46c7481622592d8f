#include "result_json.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>

#include "analysis/evaluation.hpp"
#include "api/parameter_list.hpp"

namespace shearbox {

namespace {
using json = nlohmann::json;

// A curve column read from one member of a per-record value.
template <class Point>
struct Column {
  const char* name;
  const char* unit;
  double Point::*member;
};
// MODEL.md §9 `curves` columns that the boundary analysis produces, in its order, plus the
// area-corrected stresses (MODEL.md §6). Window and fabric columns arrive with that analysis.
constexpr Column<BoundaryPoint> kColumns[] = {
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
};
// The last column, after the window and fabric ones, as in MODEL.md §9.
constexpr Column<BoundaryPoint> kLastColumns[] = {
    {"coordination_number", "", &BoundaryPoint::coordination_number},
};
// MODEL.md §9's energy columns (MODEL.md §8), in its order.
constexpr Column<EnergyPoint> kEnergyColumns[] = {
    {"boundary_work_J", "J", &EnergyPoint::boundary_work_J},
    {"kinetic_energy_J", "J", &EnergyPoint::kinetic_energy_J},
    {"elastic_energy_J", "J", &EnergyPoint::elastic_energy_J},
    {"normal_dissipation_J", "J", &EnergyPoint::normal_dissipation_J},
    {"tangential_dissipation_J", "J", &EnergyPoint::tangential_dissipation_J},
    {"rolling_dissipation_J", "J", &EnergyPoint::rolling_dissipation_J},
    {"energy_residual_J", "J", &EnergyPoint::energy_residual_J},
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
// Field values rounded to 1e-6 (strain resolution far below the grid's noise) keep field
// documents small: the shortest round-trip form of a rounded double has few digits.
double rounded(double v) { return std::round(v * 1e6) / 1e6; }

template <class Point, std::size_t N>
void add_columns(const std::vector<Point>& points, const Column<Point> (&columns)[N],
                 CurveTable& t) {
  for (const Column<Point>& c : columns) {
    CurveColumn col{c.name, c.unit, {}};
    for (const Point& p : points) col.values.push_back(p.*(c.member));
    t.push_back(std::move(col));
  }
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
      if (!fabric_fitted(r.fabric)) return kNaN;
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

// The contact fabric at the window's peak record (window_peak_record): the binned data and the
// fitted coefficients (MODEL.md §7.4), which the rose diagrams draw.
json fabric_json(const std::vector<WindowRecord>& w) {
  if (w.empty()) return nullptr;
  const std::size_t peak = window_peak_record(w);
  if (!fabric_fitted(w[peak].fabric)) return nullptr;
  const Anisotropy& f = *w[peak].fabric;
  const std::size_t bins = f.bin_density.size();
  json theta = json::array(), density = json::array(), fn = json::array(), fs = json::array();
  for (std::size_t k = 0; k < bins; ++k) {
    theta.push_back(bin_centre_deg(k, bins));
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
  for (const auto& [first, last] : localised_spans(b)) spans.push_back({first * 1e3, last * 1e3});
  json x = json::array(), y = json::array();
  for (const BandColumnProfile& col : b.columns)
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

json columns_json(const MarkedColumns& snapshot) {
  auto mm = [](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(x * 1e3);
    return a;
  };
  json cols = json::array();
  for (const MarkedColumnProfile& c : snapshot.columns)
    cols.push_back({{"column", c.column},
                    {"x0_mm", mm(c.x0)},
                    {"y0_mm", mm(c.y0)},
                    {"x_mm", mm(c.x)},
                    {"y_mm", mm(c.y)}});
  return {{"displacement_mm", snapshot.displacement * 1e3}, {"columns", cols}};
}

}  // namespace

namespace {

EvaluationOptions evaluation_options(const JobSpec& spec, const DirectShearSetup& setup) {
  const AnalysisSpec& an = spec.analysis;
  EvaluationOptions o;
  o.box_length = setup.box_length;
  o.thickness = setup.thickness;
  o.d50 = setup.d50;
  o.window = an.window;
  o.anisotropy = an.anisotropy;
  o.strain_field = an.strain_field;
  o.bands = an.bands;
  o.grid_dx = an.grid_dx_mm * 1e-3;
  o.grid_dy = an.grid_dy_mm * 1e-3;
  o.window_height = an.window_height_mm * 1e-3;
  return o;
}

// The curves in MODEL.md §9's order: boundary, energy, window and fabric, coordination number.
CurveTable curve_table(const Evaluation& e, const AnalysisSpec& an) {
  CurveTable t;
  add_columns(e.curves, kColumns, t);
  if (!e.energy.empty()) add_columns(e.energy, kEnergyColumns, t);  // none without records
  if (e.window) add_window_columns(*e.window, an.window, an.anisotropy, t);
  add_columns(e.curves, kLastColumns, t);
  return t;
}

// The bands document: the parameters the list marks for it, then every snapshot's band.
json bands_document(const json& parameters, json snapshots) {
  json doc = json::object();
  for (const ParameterInfo& info : parameter_list())
    if (info.shown == ParameterShown::bands_document)
      doc[info.name] = parameters.value(info.name, json(nullptr));
  doc["snapshots"] = std::move(snapshots);
  return doc;
}

}  // namespace

JobResult analyse(const JobSpec& spec, const DirectShearResult& run, const WindowRecorder* window,
                  std::optional<int> threads) {
  const auto t0 = std::chrono::steady_clock::now();
  const DirectShearSetup setup = to_setup(spec);
  const AnalysisSpec& an = spec.analysis;
  Evaluation e =
      evaluate(run, evaluation_options(spec, setup), window ? &window->records() : nullptr);
  JobResult r;
  r.table = curve_table(e, an);
  if (an.anisotropy && e.window) r.fabric = fabric_json(*e.window);
  if (!e.fields.empty()) {
    r.fields = json::array();
    for (const StrainFieldSnapshot& f : e.fields) r.fields.push_back(field_json(f));
  }
  json band_snapshots = json::array();
  for (const BandSnapshot& b : e.bands) band_snapshots.push_back(band_json(b, setup.d50));
  if (!e.columns.empty()) {
    r.columns = json::array();
    for (const MarkedColumns& c : e.columns) r.columns.push_back(columns_json(c));
  }
  // Cost of the analyses: the observer's time during the run plus this post-run pass (the
  // engine's own time is wall_time_s minus the observer's share).
  const double post = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.parameters = parameters_json({.spec = spec,
                                  .run = run,
                                  .boundary = e.boundary,
                                  .window = e.window_parameters ? &*e.window_parameters : nullptr,
                                  .bands = e.band_summary ? &*e.band_summary : nullptr,
                                  .analysis_time_s = post + (window ? window->busy_seconds() : 0.0),
                                  .threads = threads});
  if (e.band_summary) r.bands_doc = bands_document(r.parameters, std::move(band_snapshots));
  r.curves = std::move(e.curves);
  r.boundary = e.boundary;
  if (e.window) r.window = std::move(*e.window);
  r.window_parameters = e.window_parameters;
  r.bands = std::move(e.bands);
  r.band_summary = e.band_summary;
  return r;
}

const json& parameter_units() {
  static const json units = [] {
    json u = json::object();
    for (const ParameterInfo& info : parameter_list()) u[info.name] = info.unit;
    return u;
  }();
  return units;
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
