#include "plots/job_plots.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

#include "plots/chart.hpp"
#include "plots/columns_plot.hpp"
#include "plots/field_plot.hpp"
#include "plots/rose_plot.hpp"
#include "plots/svg.hpp"

namespace shearbox::plots {

namespace {

using json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kShearDisplacement = "shear displacement u (mm)";

std::vector<double> numbers(const json& a) {
  std::vector<double> v;
  if (!a.is_array()) return v;
  v.reserve(a.size());
  for (const json& x : a) v.push_back(x.is_number() ? x.get<double>() : kNaN);
  return v;
}

bool has_column(const JobDocuments& d, const char* name) {
  return d.curves.is_object() && d.curves.contains("columns") && d.curves["columns"].contains(name);
}

std::vector<double> column(const JobDocuments& d, const char* name) {
  return has_column(d, name) ? numbers(d.curves["columns"][name]) : std::vector<double>{};
}

Series curve(const JobDocuments& d, const char* key, std::string legend) {
  return {key, std::move(legend), column(d, "displacement_mm"), column(d, key), false};
}

double number_at(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

std::string at_u(double u_mm) { return "u = " + fixed(u_mm, 2) + " mm"; }

// The curve column each curve plot is about: without it (an older or partial result) the plot
// does not exist.
const char* primary_column(const std::string& name) {
  if (name == "stress_ratio") return "stress_ratio";
  if (name == "vertical_displacement") return "vertical_displacement_mm";
  if (name == "normal_stress") return "normal_stress_kPa";
  if (name == "energy") return "boundary_work_J";
  return nullptr;
}

// The curve plots of the boundary measurements (and the window's where it was computed).
std::optional<ChartSpec> curve_chart(const JobDocuments& d, const std::string& name) {
  const char* primary = primary_column(name);
  if (!primary || !has_column(d, "displacement_mm") || !has_column(d, primary)) return std::nullopt;
  ChartSpec c;
  c.x_label = kShearDisplacement;
  if (name == "stress_ratio") {
    c.title = "Stress ratio against shear displacement";
    c.y_label = "stress ratio \u03c4/\u03c3n (\u2013)";
    c.y_includes_zero = true;
    c.series.push_back(curve(d, "stress_ratio", "boundary \u03c4/\u03c3n"));
    if (has_column(d, "window_ratio_ds"))
      c.series.push_back(curve(d, "window_ratio_ds", "window (\u03c4/\u03c3)ds"));
    if (has_column(d, "window_ratio_ps"))
      c.series.push_back(curve(d, "window_ratio_ps", "window (\u03c4/\u03c3)ps"));
  } else if (name == "vertical_displacement") {
    c.title = "Vertical displacement of the top platen";
    c.y_label = "vertical displacement v (mm), + dilation";
    c.series.push_back(curve(d, "vertical_displacement_mm", "v"));
  } else if (name == "normal_stress") {
    c.title = "Normal stress held by the servo";
    c.y_label = "normal stress \u03c3n (kPa)";
    c.y_includes_zero = true;
    c.series.push_back(curve(d, "normal_stress_kPa", "measured \u03c3n"));
    const json& t = d.spec.is_object() ? d.spec.value("test", json::object()) : json::object();
    const double target = number_at(t, "normal_stress_kPa");
    const std::vector<double> u = column(d, "displacement_mm");
    if (std::isfinite(target) && !u.empty())
      c.series.push_back({"target", "target \u03c3n", {u.front(), u.back()}, {target, target}});
  } else if (name == "energy") {
    c.title = "Energy balance of the shearing stage";
    c.y_label = "energy (J): work, dissipation from start of shear";
    c.y_includes_zero = true;
    c.series.push_back(curve(d, "boundary_work_J", "boundary work"));
    for (const auto& [key, legend] : {std::pair{"elastic_energy_J", "elastic"},
                                      {"kinetic_energy_J", "kinetic"},
                                      {"normal_dissipation_J", "normal damping"},
                                      {"tangential_dissipation_J", "friction"},
                                      {"rolling_dissipation_J", "rolling"},
                                      {"energy_residual_J", "residual"}})
      if (has_column(d, key)) c.series.push_back(curve(d, key, legend));
  }
  return c;
}

// "field_e12_3" -> 3 for prefix "field_e12_"; nothing when name is not prefix + index.
std::optional<std::size_t> snapshot_index(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) return std::nullopt;
  std::size_t k = 0;
  const char* b = name.data() + prefix.size();
  const char* e = name.data() + name.size();
  const auto [p, ec] = std::from_chars(b, e, k);
  if (ec != std::errc() || p != e || (*b == '0' && e - b > 1)) return std::nullopt;
  return k;
}

std::optional<std::string> field_plot(const JobDocuments& d, std::size_t k, const char* component) {
  if (!d.fields.is_array() || k >= d.fields.size() || !d.fields[k].contains("grid"))
    return std::nullopt;
  const json& f = d.fields[k];
  const json& g = f.value("grid", json::object());
  FieldPlotSpec s;
  const bool shear = std::string_view(component) == "e12";
  s.title = std::string(shear ? "Shear strain e12" : "Volumetric strain") + " at " +
            at_u(number_at(f, "displacement_mm")) + " (snapshot " + std::to_string(k) + ")";
  s.quantity = shear ? "shear strain e12 (\u2013)" : "volumetric strain (\u2013), + compression";
  s.grid = {number_at(g, "x0_mm"),
            number_at(g, "y0_mm"),
            number_at(g, "dx_mm"),
            number_at(g, "dy_mm"),
            g.value("nx", 0),
            g.value("ny", 0),
            numbers(f.value(component, json::array()))};
  if (d.bands.is_object() && d.bands.contains("snapshots") && k < d.bands["snapshots"].size()) {
    const json& line = d.bands["snapshots"][k].value("peak_line", json::object());
    s.band_x_mm = numbers(line.value("x_mm", json::array()));
    s.band_y_mm = numbers(line.value("y_mm", json::array()));
    s.band_angle_deg = number_at(d.bands["snapshots"][k], "band_angle_deg");
    s.band_intercept_mm = number_at(d.bands["snapshots"][k], "intercept_mm");
  }
  return draw_field(s);
}

std::optional<std::string> columns_plot(const JobDocuments& d, std::size_t k) {
  if (!d.columns.is_array() || k >= d.columns.size() || !d.columns[k].contains("columns"))
    return std::nullopt;
  const json& snap = d.columns[k];
  ColumnsPlotSpec s;
  s.title = "Marked columns at " + at_u(number_at(snap, "displacement_mm")) + " (snapshot " +
            std::to_string(k) + ")";
  for (const json& c : snap.value("columns", json::array()))
    s.columns.push_back(
        {numbers(c.value("x0_mm", json::array())), numbers(c.value("y0_mm", json::array())),
         numbers(c.value("x_mm", json::array())), numbers(c.value("y_mm", json::array()))});
  return draw_columns(s);
}

std::optional<std::string> rose_plot(const JobDocuments& d, const std::string& name) {
  if (!d.fabric.is_object()) return std::nullopt;
  const json& fit = d.fabric.value("fit", json::object());
  const double deg = std::numbers::pi / 180.0;
  RosePlotSpec s;
  s.theta_deg = numbers(d.fabric.value("theta_deg", json::array()));
  const std::string where = " at peak (" + at_u(number_at(d.fabric, "displacement_mm")) + ")";
  const double f0 = number_at(fit, "f0_N");
  if (name == "rose_contact_normals") {
    const double a = number_at(fit, "a"), ta = number_at(fit, "theta_a_deg") * deg;
    s.title = "Contact normals" + where;
    s.quantity = "density 2\u03c0E(\u03b8) (\u2013)";
    s.values = numbers(d.fabric.value("contact_density", json::array()));
    s.fit = [a, ta](double th) { return 1.0 + a * std::cos(2.0 * (th - ta)); };
    s.fit_name = "fit 1 + a cos 2(\u03b8 \u2212 \u03b8a), a = " + fixed(a, 3);
  } else if (name == "rose_normal_force") {
    const double an = number_at(fit, "a_n"), tn = number_at(fit, "theta_n_deg") * deg;
    s.title = "Mean normal contact force" + where;
    s.quantity = "normal force fn (N)";
    s.values = numbers(d.fabric.value("normal_force_N", json::array()));
    s.fit = [f0, an, tn](double th) { return f0 * (1.0 + an * std::cos(2.0 * (th - tn))); };
    s.fit_name = "fit f0[1 + an cos 2(\u03b8 \u2212 \u03b8n)], an = " + fixed(an, 3);
  } else if (name == "rose_shear_force") {
    const double as = number_at(fit, "a_s"), aw = number_at(fit, "a_w");
    const double ts = number_at(fit, "theta_s_deg") * deg;
    s.title = "Mean shear contact force" + where;
    s.quantity = "shear force |fs| (N)";
    s.values = numbers(d.fabric.value("shear_force_N", json::array()));
    s.signed_values = true;
    s.fit = [f0, as, aw, ts](double th) { return f0 * (aw - as * std::sin(2.0 * (th - ts))); };
    s.fit_name = "fit, as = " + fixed(as, 3);
  } else {
    return std::nullopt;
  }
  return draw_rose(s);
}

std::string snapshot_title(const char* what, const json& snaps, std::size_t k) {
  return std::string(what) + " at " + at_u(number_at(snaps[k], "displacement_mm"));
}

}  // namespace

JobDocuments documents_of_result(const json& r) {
  auto section = [&r](const char* key) { return r.value(key, json(nullptr)); };
  return {section("spec"),  section("curves"),  section("fields"),
          section("bands"), section("columns"), section("fabric")};
}

std::vector<std::string> sections_of_plot(const std::string& name) {
  if (primary_column(name)) return {"curves"};
  if (snapshot_index(name, "field_e12_") || snapshot_index(name, "field_volumetric_"))
    return {"fields", "bands"};
  if (snapshot_index(name, "columns_")) return {"columns"};
  if (name.rfind("rose_", 0) == 0) return {"fabric"};
  return {};
}

std::optional<PlotSet> plot_set_named(const std::string& name) {
  if (name == "none") return PlotSet::none;
  if (name == "boundary") return PlotSet::boundary;
  if (name == "all") return PlotSet::all;
  return std::nullopt;
}

std::vector<PlotInfo> list_plots(const JobDocuments& d, PlotSet set) {
  std::vector<PlotInfo> out;
  if (set == PlotSet::none) return out;
  for (const char* name : {"stress_ratio", "vertical_displacement", "normal_stress", "energy"})
    if (const std::optional<ChartSpec> c = curve_chart(d, name)) out.push_back({name, c->title});
  if (set == PlotSet::boundary) return out;
  if (d.fields.is_array())
    for (std::size_t k = 0; k < d.fields.size(); ++k) {
      if (!d.fields[k].contains("grid")) continue;  // no geometry, nothing to draw on
      out.push_back(
          {"field_e12_" + std::to_string(k), snapshot_title("Shear strain", d.fields, k)});
      out.push_back({"field_volumetric_" + std::to_string(k),
                     snapshot_title("Volumetric strain", d.fields, k)});
    }
  if (d.columns.is_array())
    for (std::size_t k = 0; k < d.columns.size(); ++k)
      if (d.columns[k].contains("columns"))
        out.push_back(
            {"columns_" + std::to_string(k), snapshot_title("Marked columns", d.columns, k)});
  if (d.fabric.is_object()) {
    out.push_back({"rose_contact_normals", "Contact normals at peak"});
    out.push_back({"rose_normal_force", "Mean normal contact force at peak"});
    out.push_back({"rose_shear_force", "Mean shear contact force at peak"});
  }
  return out;
}

std::optional<std::string> draw_plot(const JobDocuments& d, const std::string& name) {
  if (const std::optional<ChartSpec> c = curve_chart(d, name)) return draw_chart(*c);
  if (const auto k = snapshot_index(name, "field_e12_")) return field_plot(d, *k, "e12");
  if (const auto k = snapshot_index(name, "field_volumetric_"))
    return field_plot(d, *k, "volumetric");
  if (const auto k = snapshot_index(name, "columns_")) return columns_plot(d, *k);
  if (name.rfind("rose_", 0) == 0) return rose_plot(d, name);
  return std::nullopt;
}

}  // namespace shearbox::plots
