#include "plots/envelope_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "plots/axes.hpp"
#include "plots/chart.hpp"

namespace shearbox::plots {

namespace {

using json = nlohmann::json;

bool fitted(const json& state) {
  return state.is_object() && state.contains("points") && state["points"].is_array() &&
         state.contains("phi_deg") && state["phi_deg"].is_number() &&
         state.contains("cohesion_kPa") && state["cohesion_kPa"].is_number();
}

double tan_deg(double deg) { return std::tan(deg * std::numbers::pi / 180.0); }

// Tones (plots/chart.hpp): a state's points and its least-squares line share one (peak dark blue
// solid with circles, critical orange dashed with squares); the lines through the origin are
// black dotted (peak) and grey dashed (critical), told apart by their dashes in print.
struct StateStyle {
  const char* key;
  const char* name;
  std::size_t points, origin;
};
constexpr StateStyle kStates[] = {{"peak", "peak", 0, 6}, {"critical", "critical", 1, 4}};

// One decimal, kept (plots/svg.hpp's fixed drops trailing zeros): "10.0 kPa" beside "26.6°".
std::string one_decimal(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", v);
  return text;
}

}  // namespace

std::vector<PlotInfo> list_series_plots(const json& envelope) {
  if (!envelope.is_object() || !fitted(envelope.value("peak", json(nullptr)))) return {};
  return {{"envelope", "Failure envelope: shear strength against normal stress"}};
}

std::optional<std::string> draw_envelope(const json& envelope) {
  if (list_series_plots(envelope).empty()) return std::nullopt;
  double x_max = 0.0;
  for (const StateStyle& st : kStates) {
    const json& s = envelope.value(st.key, json(nullptr));
    if (!fitted(s)) continue;
    for (const json& p : s["points"]) x_max = std::max(x_max, p.value("normal_stress_kPa", 0.0));
  }
  // The lines run from sigma_n = 0 (where the least-squares line reads c') across the plot, to
  // the end of the sigma_n axis the chart will draw (the same nice ticks over [0, x_max]).
  const double line_end = nice_ticks(0.0, x_max, 6).hi;
  ChartSpec c;
  c.title = "Failure envelope";
  c.x_label = "normal stress \u03c3n (kPa)";
  c.y_label = "shear stress \u03c4 (kPa)";
  c.x_includes_zero = true;
  c.y_includes_zero = true;
  std::vector<Series> lines;
  for (const StateStyle& st : kStates) {
    const json& s = envelope.value(st.key, json(nullptr));
    if (!fitted(s)) continue;
    Series points{std::string(st.key) + "_points", st.name, {}, {}, true, st.points};
    for (const json& p : s["points"]) {
      points.x.push_back(p.value("normal_stress_kPa", std::nan("")));
      points.y.push_back(p.value("shear_stress_kPa", std::nan("")));
    }
    c.series.push_back(std::move(points));
    const double phi = s["phi_deg"].get<double>(), coh = s["cohesion_kPa"].get<double>();
    lines.push_back({std::string(st.key) + "_fit",
                     std::string(st.name) + ": \u03c6\u2032 = " + one_decimal(phi) +
                         "\u00b0, c\u2032 = " + one_decimal(coh) + " kPa",
                     {0.0, line_end},
                     {coh, coh + line_end * tan_deg(phi)},
                     false,
                     st.points});
    const json origin = s.value("through_origin", json::object());
    if (origin.contains("phi_deg") && origin["phi_deg"].is_number()) {
      const double phi0 = origin["phi_deg"].get<double>();
      lines.push_back(
          {std::string(st.key) + "_through_origin",
           std::string(st.name) + ", through 0: \u03c6\u2032 = " + one_decimal(phi0) + "\u00b0",
           {0.0, line_end},
           {0.0, line_end * tan_deg(phi0)},
           false,
           st.origin});
    }
  }
  for (Series& l : lines) c.series.push_back(std::move(l));
  return draw_chart(c);
}

}  // namespace shearbox::plots
