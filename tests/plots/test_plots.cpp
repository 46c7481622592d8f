// The SVG plots without a browser: well-formed XML, axes that cover the data, known data drawn
// at known places, switched-off analyses without plots.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <regex>
#include <sstream>
#include <tuple>

#include "plots/axes.hpp"
#include "plots/chart.hpp"
#include "plots/envelope_plot.hpp"
#include "plots/field_plot.hpp"
#include "plots/job_plots.hpp"
#include "plots/rose_plot.hpp"
#include "plots/svg.hpp"
#include "support/xml_check.hpp"

namespace {

using nlohmann::json;
using namespace shearbox::plots;

// The value of attribute `name` in the first element whose markup contains `marker`.
std::string attribute(const std::string& svg, const std::string& marker, const std::string& name) {
  const std::size_t at = svg.find(marker);
  REQUIRE(at != std::string::npos);
  const std::size_t start = svg.rfind('<', at), end = svg.find('>', at);
  const std::string element = svg.substr(start, end - start);
  const std::regex re(" " + name + "=\"([^\"]*)\"");
  std::smatch m;
  REQUIRE(std::regex_search(element, m, re));
  return m[1];
}

std::vector<double> numbers_in(const std::string& text) {
  std::vector<double> v;
  std::istringstream in(text);
  for (double x; in >> x;) v.push_back(x);
  return v;
}

struct Point {
  double x, y;
  bool move;
};
std::vector<Point> path_points(const std::string& d) {
  std::vector<Point> out;
  const std::regex re("([ML]) ?(-?[0-9.]+) (-?[0-9.]+)");
  for (std::sregex_iterator it(d.begin(), d.end(), re), end; it != end; ++it)
    out.push_back({std::stod((*it)[2]), std::stod((*it)[3]), (*it)[1] == "M"});
  return out;
}

// The plot area's map from data to pixels, read from its data attributes.
struct Mapping {
  Scale x, y;
};
Mapping mapping(const std::string& svg, const std::string& cls = "class=\"plot-area\"") {
  const auto xd = numbers_in(attribute(svg, cls, "data-x-domain"));
  const auto yd = numbers_in(attribute(svg, cls, "data-y-domain"));
  const auto xr = numbers_in(attribute(svg, cls, "data-x-range"));
  const auto yr = numbers_in(attribute(svg, cls, "data-y-range"));
  REQUIRE(xd.size() == 2);
  REQUIRE(yr.size() == 2);
  return {{xd[0], xd[1], xr[0], xr[1]}, {yd[0], yd[1], yr[0], yr[1]}};
}

json column(std::initializer_list<double> v) { return json(std::vector<double>(v)); }

// A job with every analysis on: six records, one strain-field snapshot, two marked columns and
// the fabric at peak in six bins.
JobDocuments full_job() {
  JobDocuments d;
  d.spec = {{"test", {{"normal_stress_kPa", 100.0}}}};
  d.curves["columns"] = {{"displacement_mm", column({0, 1, 2, 3, 4, 5})},
                         {"stress_ratio", column({0, 0.4, 0.7, 0.62, 0.58, 0.57})},
                         {"vertical_displacement_mm", column({0, -0.02, 0.05, 0.11, 0.14, 0.15})},
                         {"normal_stress_kPa", column({100, 101, 99.5, 100.2, 100, 99.8})},
                         {"boundary_work_J", column({0, 1, 2.5, 4, 5.5, 7})},
                         {"elastic_energy_J", column({0.1, 0.2, 0.3, 0.3, 0.3, 0.3})},
                         {"kinetic_energy_J", column({0, 0, 0, 0, 0, 0})},
                         {"normal_dissipation_J", column({0, 0.1, 0.2, 0.3, 0.4, 0.5})},
                         {"tangential_dissipation_J", column({0, 0.7, 1.9, 3.3, 4.7, 6.1})},
                         {"rolling_dissipation_J", column({0, 0.05, 0.1, 0.1, 0.1, 0.1})},
                         {"energy_residual_J", column({0, -0.05, 0, 0, 0, 0})},
                         {"window_ratio_ds", column({0, 0.3, 0.55, 0.5, 0.48, 0.47})},
                         {"window_ratio_ps", json::array({nullptr, 0.35, 0.6, 0.52, 0.5, 0.49})}};
  d.fields = json::array(
      {{{"displacement_mm", 2.0},
        {"grid",
         {{"x0_mm", 0.0}, {"y0_mm", -2.0}, {"dx_mm", 2.0}, {"dy_mm", 2.0}, {"nx", 3}, {"ny", 3}}},
        {"e12", column({0, 0, 0, 0.1, 0.3, 0.1, 0, 0, 0})},
        {"volumetric", column({0, 0.01, 0, -0.02, -0.05, -0.02, 0, 0, 0})}}});
  d.bands = {
      {"snapshots",
       json::array({{{"peak_line", {{"x_mm", column({0, 2, 4})}, {"y_mm", column({0, 0, 0.5})}}},
                     {"band_angle_deg", 45.0},
                     {"intercept_mm", -1.0}}})}};
  d.columns = json::array({{{"displacement_mm", 2.0},
                            {"columns", json::array({{{"x0_mm", column({1, 1, 1})},
                                                      {"y0_mm", column({-2, 0, 2})},
                                                      {"x_mm", column({1, 1.5, 3})},
                                                      {"y_mm", column({-2, 0.1, 2.2})}},
                                                     {{"x0_mm", column({3, 3})},
                                                      {"y0_mm", column({-2, 2})},
                                                      {"x_mm", column({3, 5})},
                                                      {"y_mm", column({-2, 2.1})}}})}}});
  d.fabric = {{"displacement_mm", 2.0},
              {"theta_deg", column({15, 45, 75, 105, 135, 165})},
              {"contact_density", column({1.2, 1.4, 1.1, 0.8, 0.6, 0.9})},
              {"normal_force_N", json::array({10.0, 12.0, nullptr, 8.0, 6.0, 9.0})},
              {"shear_force_N", column({1.0, -0.5, 2.0, -1.5, 0.2, 0.4})},
              {"fit",
               {{"a", 0.3},
                {"theta_a_deg", 40.0},
                {"a_n", 0.25},
                {"theta_n_deg", 42.0},
                {"a_s", 0.1},
                {"theta_s_deg", 45.0},
                {"a_w", 0.01},
                {"f0_N", 9.0}}}};
  return d;
}

std::vector<std::string> names_of(const std::vector<PlotInfo>& list) {
  std::vector<std::string> v;
  for (const PlotInfo& p : list) v.push_back(p.name);
  return v;
}

}  // namespace

TEST_CASE("nice ticks are whole steps of 1, 2 or 5 and cover the range") {
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {0.0, 1.5000018}, {-0.37, 0.81}, {98.7, 101.2}, {0.0, 10.0}, {-3e-4, 2e-3}}) {
    const Ticks t = nice_ticks(lo, hi, 5);
    CAPTURE(lo);
    CAPTURE(hi);
    CHECK(t.lo <= lo);
    CHECK(t.hi >= hi);
    CHECK(t.values.size() >= 3);
    CHECK(t.values.size() <= 12);
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step)));
    CHECK((std::fabs(mantissa - 1) < 1e-9 || std::fabs(mantissa - 2) < 1e-9 ||
           std::fabs(mantissa - 5) < 1e-9));
    for (const double v : t.values) CHECK(std::fabs(v / t.step - std::round(v / t.step)) < 1e-6);
  }
  CHECK(nice_ticks(0.0, 1.5000018, 6).values.back() == doctest::Approx(1.5));  // no extra step
  const Ticks flat = nice_ticks(100.0, 100.0, 5);  // a constant series still gets an axis
  CHECK(flat.lo < 100.0);
  CHECK(flat.hi > 100.0);
  CHECK(tick_label(-0.0001, 2) == "0.00");
  CHECK(tick_label(-0.5, 1) == "\u22120.5");
}

TEST_CASE("a chart of known data puts the points where they belong") {
  ChartSpec c;
  c.title = "known";
  c.series.push_back({"line", "line", {0.0, 2.5, 10.0}, {0.0, 0.5, 1.0}, false});
  const std::string svg = draw_chart(c);
  CHECK(shearbox::test::xml_problem(svg) == "");
  const Mapping m = mapping(svg);
  CHECK(m.x.d0 == 0.0);
  CHECK(m.x.d1 == 10.0);
  CHECK(m.y.d0 == 0.0);
  CHECK(m.y.d1 == 1.0);
  const std::vector<Point> p = path_points(attribute(svg, "data-series=\"line\"", "d"));
  REQUIRE(p.size() == 3);
  // First point at the plot area's bottom-left corner, the last at its top-right corner, the
  // middle one a quarter across and half way up.
  CHECK(p[0].x == doctest::Approx(m.x.p0).epsilon(1e-4));
  CHECK(p[0].y == doctest::Approx(m.y.p0).epsilon(1e-4));
  CHECK(p[2].x == doctest::Approx(m.x.p1).epsilon(1e-4));
  CHECK(p[2].y == doctest::Approx(m.y.p1).epsilon(1e-4));
  CHECK(p[1].x == doctest::Approx(m.x.p0 + 0.25 * (m.x.p1 - m.x.p0)).epsilon(1e-4));
  CHECK(p[1].y == doctest::Approx(0.5 * (m.y.p0 + m.y.p1)).epsilon(1e-4));
  CHECK(m.x.p1 - m.x.p0 > 400.0);  // a plot area most of the 640 px width
  CHECK(m.y.p0 > m.y.p1);          // y grows upwards on the page
}

TEST_CASE("a missing value breaks the line and markers mark each point") {
  ChartSpec c;
  c.series.push_back({"gappy", "gappy", {0, 1, 2, 3}, {1.0, std::nan(""), 2.0, 3.0}, false});
  c.series.push_back({"points", "points", {0, 1}, {1, 2}, true});
  const std::string svg = draw_chart(c);
  CHECK(shearbox::test::xml_problem(svg) == "");
  const std::vector<Point> p = path_points(attribute(svg, "data-series=\"gappy\"", "d"));
  REQUIRE(p.size() == 3);
  CHECK(p[0].move);
  CHECK(p[1].move);  // the NaN lifted the pen
  CHECK_FALSE(p[2].move);
  const std::size_t group = svg.find("data-series=\"points\"");
  REQUIRE(group != std::string::npos);
  const std::size_t end = svg.find("</g>", group);
  int markers = 0;
  for (std::size_t k = svg.find("class=\"marker\"", group); k < end;
       k = svg.find("class=\"marker\"", k + 1))
    ++markers;
  CHECK(markers == 2);
}

TEST_CASE("text from outside is escaped") {
  ChartSpec c;
  c.title = "<script>alert(1)</script> & \"quotes\"";
  c.series.push_back({"a\"b", "<b>legend</b>", {0, 1}, {0, 1}, false});
  const std::string svg = draw_chart(c);
  CHECK(shearbox::test::xml_problem(svg) == "");
  CHECK(svg.find("<script>") == std::string::npos);
  CHECK(svg.find("<b>") == std::string::npos);
  CHECK(svg.find("&lt;script&gt;") != std::string::npos);
  CHECK(shearbox::test::xml_problem("<svg><a></svg>") != "");  // the checker can fail
  CHECK(shearbox::test::xml_problem("<svg a=\"&\"/>") != "");
}

TEST_CASE("every plot of a job is well-formed and its axes cover its data") {
  const JobDocuments d = full_job();
  const std::vector<std::string> names = names_of(list_plots(d));
  CHECK(names == std::vector<std::string>{"stress_ratio", "vertical_displacement", "normal_stress",
                                          "energy", "field_e12_0", "field_volumetric_0",
                                          "columns_0", "rose_contact_normals", "rose_normal_force",
                                          "rose_shear_force"});
  for (const std::string& name : names) {
    CAPTURE(name);
    const std::optional<std::string> svg = draw_plot(d, name);
    REQUIRE(svg);
    CHECK(shearbox::test::xml_problem(*svg) == "");
  }
  // The curve plots: every value of every series inside the axes.
  for (const char* name : {"stress_ratio", "vertical_displacement", "normal_stress", "energy"}) {
    CAPTURE(name);
    const std::string svg = *draw_plot(d, name);
    const Mapping m = mapping(svg);
    for (const auto& [key, values] : d.curves["columns"].items()) {
      if (svg.find("data-series=\"" + key + "\"") == std::string::npos) continue;
      for (const json& v : values)
        if (v.is_number()) {
          CHECK(v.get<double>() >= m.y.d0);
          CHECK(v.get<double>() <= m.y.d1);
        }
      const std::vector<Point> p = path_points(attribute(svg, "data-series=\"" + key + "\"", "d"));
      for (const Point& q : p) {
        CHECK(q.x >= m.x.p0 - 0.01);
        CHECK(q.x <= m.x.p1 + 0.01);
      }
    }
  }
  // The stress-ratio plot draws the boundary and both window ratios; the window ps ratio's
  // missing first value leaves five points.
  const std::string sr = *draw_plot(d, "stress_ratio");
  CHECK(path_points(attribute(sr, "data-series=\"window_ratio_ps\"", "d")).size() == 5);
  const std::string ns = *draw_plot(d, "normal_stress");
  const Mapping m = mapping(ns);
  const std::vector<Point> target = path_points(attribute(ns, "data-series=\"target\"", "d"));
  REQUIRE(target.size() == 2);
  CHECK(target[0].y == doctest::Approx(m.y(100.0)).epsilon(1e-4));  // the spec's 100 kPa
  CHECK(m.y.d0 == 0.0);                                             // a stress is read against zero
}

TEST_CASE("a plot drawn from only the sections it names is the same plot") {
  const JobDocuments all = full_job();
  for (const PlotInfo& p : list_plots(all)) {
    CAPTURE(p.name);
    JobDocuments some;
    some.spec = all.spec;
    const std::vector<std::string> sections = sections_of_plot(p.name);
    CHECK_FALSE(sections.empty());
    for (const std::string& s : sections) {
      if (s == "curves") some.curves = all.curves;
      if (s == "fields") some.fields = all.fields;
      if (s == "bands") some.bands = all.bands;
      if (s == "columns") some.columns = all.columns;
      if (s == "fabric") some.fabric = all.fabric;
    }
    CHECK(draw_plot(some, p.name) == draw_plot(all, p.name));
  }
  CHECK(sections_of_plot("nothing").empty());
}

TEST_CASE("plots of switched-off analyses are absent, not empty") {
  JobDocuments d = full_job();
  d.fields = nullptr;
  d.columns = nullptr;
  d.fabric = nullptr;
  for (const char* k : {"window_ratio_ds", "window_ratio_ps"}) d.curves["columns"].erase(k);
  CHECK(names_of(list_plots(d)) == std::vector<std::string>{"stress_ratio", "vertical_displacement",
                                                            "normal_stress", "energy"});
  CHECK_FALSE(draw_plot(d, "field_e12_0"));
  CHECK_FALSE(draw_plot(d, "columns_0"));
  CHECK_FALSE(draw_plot(d, "rose_contact_normals"));
  CHECK_FALSE(draw_plot(d, "no_such_plot"));
  const std::string sr = *draw_plot(d, "stress_ratio");
  CHECK(sr.find("window_ratio") == std::string::npos);
  // Snapshot names are exact: no index past the snapshots, no leading zeros or signs.
  const JobDocuments full = full_job();
  CHECK_FALSE(draw_plot(full, "field_e12_1"));
  CHECK_FALSE(draw_plot(full, "field_e12_00"));
  CHECK_FALSE(draw_plot(full, "field_e12_"));
  CHECK_FALSE(draw_plot(full, "columns_+0"));
  CHECK(names_of(list_plots(full, PlotSet::boundary)).size() == 4);
  // A result without the vertical displacement or the energy terms has no such plots.
  JobDocuments partial = full_job();
  partial.curves["columns"].erase("vertical_displacement_mm");
  partial.curves["columns"].erase("boundary_work_J");
  CHECK(names_of(list_plots(partial, PlotSet::boundary)) ==
        std::vector<std::string>{"stress_ratio", "normal_stress"});
  CHECK_FALSE(draw_plot(partial, "energy"));
  CHECK(list_plots(full, PlotSet::none).empty());
  CHECK(plot_set_named("boundary") == PlotSet::boundary);
  CHECK_FALSE(plot_set_named("some"));
}

TEST_CASE("a strain field colours its largest value with the top level, at its node") {
  const JobDocuments d = full_job();
  const std::string svg = *draw_plot(d, "field_e12_0");
  const Mapping m = mapping(svg, "class=\"field\"");
  // Node (1, 1) holds the maximum 0.3: its cell spans x 1..3 mm and y -1..1 mm.
  CHECK(m.x.d0 == doctest::Approx(-1.0));
  CHECK(m.x.d1 == doctest::Approx(5.0));
  const Ticks levels = nice_ticks(0.0, 0.3, 8);
  const int top = static_cast<int>(levels.values.size()) - 2;
  const std::string cell = "data-level=\"" + std::to_string(top) + "\"";
  REQUIRE(svg.find(cell) != std::string::npos);
  CHECK(svg.find(cell, svg.find(cell) + 1) == std::string::npos);  // only that node
  CHECK(std::stod(attribute(svg, cell, "x")) == doctest::Approx(m.x(1.0)).epsilon(1e-4));
  CHECK(std::stod(attribute(svg, cell, "width")) ==
        doctest::Approx(m.x(3.0) - m.x(1.0)).epsilon(1e-3));
  CHECK(std::stod(attribute(svg, cell, "y")) == doctest::Approx(m.y(1.0)).epsilon(1e-4));
  // Drawn to scale: a mm is as long across as up.
  CHECK((m.x.p1 - m.x.p0) / (m.x.d1 - m.x.d0) ==
        doctest::Approx((m.y.p0 - m.y.p1) / (m.y.d1 - m.y.d0)).epsilon(1e-6));
  // The band centre line passes through its points.
  const std::vector<Point> band = path_points(attribute(svg, "class=\"band-line\"", "d"));
  REQUIRE(band.size() == 3);
  CHECK(band[2].x == doctest::Approx(m.x(4.0)).epsilon(1e-4));
  CHECK(band[2].y == doctest::Approx(m.y(0.5)).epsilon(1e-4));
  // Its straight fit, y = -1 + x at 45 degrees, over the centre line's span x = 0..4 mm.
  const std::vector<Point> fit = path_points(attribute(svg, "class=\"band-fit\"", "d"));
  REQUIRE(fit.size() == 2);
  CHECK(fit[0].x == doctest::Approx(m.x(0.0)).epsilon(1e-4));
  CHECK(fit[0].y == doctest::Approx(m.y(-1.0)).epsilon(1e-4));
  CHECK(fit[1].x == doctest::Approx(m.x(4.0)).epsilon(1e-4));
  CHECK(fit[1].y == doctest::Approx(m.y(3.0)).epsilon(1e-4));
}

TEST_CASE("a rose sector reaches the radius of its bin's value, in both halves") {
  const JobDocuments d = full_job();
  const std::string svg = *draw_plot(d, "rose_contact_normals");
  const auto centre = numbers_in(attribute(svg, "class=\"rose-bins\"", "data-centre"));
  const auto rd = numbers_in(attribute(svg, "class=\"rose-bins\"", "data-r-domain"));
  const auto rr = numbers_in(attribute(svg, "class=\"rose-bins\"", "data-r-range"));
  CHECK(rd[1] >= 1.4);  // covers the largest bin
  const std::string bin = "data-value=\"1.4\"";
  const std::size_t first = svg.find(bin);
  REQUIRE(first != std::string::npos);
  for (const std::size_t at : {first, svg.find(bin, first + 1)}) {
    REQUIRE(at != std::string::npos);
    const std::size_t start = svg.rfind("<path", at);
    const std::string d_attr = svg.substr(svg.find("d=\"", start) + 3);
    const std::vector<Point> p = path_points(d_attr.substr(0, d_attr.find('"')));
    REQUIRE(p.size() >= 2);
    CHECK(p[0].x == doctest::Approx(centre[0]));
    const double r = std::hypot(p[1].x - centre[0], p[1].y - centre[1]);
    CHECK(r == doctest::Approx(1.4 / rd[1] * rr[1]).epsilon(1e-3));
  }
  // The empty bin of the normal forces has no sector; the shear force shows its negative bins.
  const std::string fn = *draw_plot(d, "rose_normal_force");
  CHECK(fn.find("data-value=\"null\"") == std::string::npos);
  CHECK(shearbox::test::xml_problem(*draw_plot(d, "rose_shear_force")) == "");
  CHECK(draw_plot(d, "rose_shear_force")->find("data-value=\"-1.5\"") != std::string::npos);
}

namespace {

// An envelope document as api/series_envelope.hpp writes it: peak on tau = 10 + 0.5 sigma_n,
// critical state through the origin at 0.4.
json known_envelope() {
  auto state = [](double c, double b, double origin_b) {
    json points = json::array();
    for (const double x : {100.0, 200.0, 300.0})
      points.push_back({{"normal_stress_kPa", x}, {"shear_stress_kPa", c + b * x}});
    return json{{"phi_deg", std::atan(b) * 180.0 / std::numbers::pi},
                {"cohesion_kPa", c},
                {"r2", 1.0},
                {"through_origin", {{"phi_deg", std::atan(origin_b) * 180.0 / std::numbers::pi}}},
                {"points", points}};
  };
  // Through the origin, sum(x tau) / sum(x^2) = 0.5 + 10 * 600 / 140000 for the peak.
  return {{"peak", state(10.0, 0.5, 0.5 + 6000.0 / 140000.0)}, {"critical", state(0.0, 0.4, 0.4)}};
}

// The centres of the markers in the group of series `key`: circles by cx, cy; squares by their
// corner plus half the 7.2 px side.
std::vector<std::pair<double, double>> marker_centres(const std::string& svg,
                                                      const std::string& key) {
  const std::size_t group = svg.find("data-series=\"" + key + "\"");
  REQUIRE(group != std::string::npos);
  const std::string g = svg.substr(group, svg.find("</g>", group) - group);
  std::vector<std::pair<double, double>> out;
  const std::regex circle("<circle cx=\"(-?[0-9.]+)\" cy=\"(-?[0-9.]+)\"");
  const std::regex square("<rect x=\"(-?[0-9.]+)\" y=\"(-?[0-9.]+)\" width=\"7.2");
  for (std::sregex_iterator it(g.begin(), g.end(), circle), end; it != end; ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  for (std::sregex_iterator it(g.begin(), g.end(), square), end; it != end; ++it)
    out.push_back({std::stod((*it)[1]) + 3.6, std::stod((*it)[2]) + 3.6});
  return out;
}

}  // namespace

TEST_CASE("an envelope plot puts its points and fitted lines at their pixels, axes from 0") {
  const json env = known_envelope();
  const std::optional<std::string> svg = draw_envelope(env);
  REQUIRE(svg);
  CHECK(shearbox::test::xml_problem(*svg) == "");
  const Mapping m = mapping(*svg);
  CHECK(m.x.d0 == 0.0);  // both axes from 0, so the intercept c' shows
  CHECK(m.y.d0 == 0.0);
  CHECK(m.x.d1 >= 300.0);
  CHECK(m.y.d1 >= 160.0);
  // Peak points are circles, critical-state points squares (shapes that survive greyscale).
  for (const auto& [key, b, c] :
       {std::tuple{"peak", 0.5, 10.0}, std::tuple{"critical", 0.4, 0.0}}) {
    CAPTURE(key);
    const auto centres = marker_centres(*svg, std::string(key) + "_points");
    REQUIRE(centres.size() == 3);
    for (std::size_t k = 0; k < 3; ++k) {
      const double x = 100.0 * static_cast<double>(k + 1);
      CHECK(centres[k].first == doctest::Approx(m.x(x)).epsilon(1e-4));
      CHECK(centres[k].second == doctest::Approx(m.y(c + b * x)).epsilon(1e-4));
    }
    // The least-squares line starts at (0, c') and keeps the slope tan(phi').
    const auto fit =
        path_points(attribute(*svg, "data-series=\"" + std::string(key) + "_fit\"", "d"));
    REQUIRE(fit.size() == 2);
    CHECK(fit[0].x == doctest::Approx(m.x(0.0)).epsilon(1e-4));
    CHECK(fit[0].y == doctest::Approx(m.y(c)).epsilon(1e-4));
    const double x_end = m.x.d0 + (fit[1].x - m.x.p0) / (m.x.p1 - m.x.p0) * (m.x.d1 - m.x.d0);
    CHECK(x_end == doctest::Approx(m.x.d1));  // across the plot, to the axis' end
    CHECK(x_end >= 300.0);
    CHECK(fit[1].y == doctest::Approx(m.y(c + b * x_end)).epsilon(1e-4));
    const auto origin = path_points(
        attribute(*svg, "data-series=\"" + std::string(key) + "_through_origin\"", "d"));
    REQUIRE(origin.size() == 2);
    CHECK(origin[0].y == doctest::Approx(m.y(0.0)).epsilon(1e-4));
  }
  auto group_of = [&](const std::string& key) {
    const std::size_t at = svg->find("data-series=\"" + key + "\"");
    return svg->substr(at, svg->find("</g>", at) - at);
  };
  CHECK(group_of("peak_points").find("<rect") == std::string::npos);
  CHECK(group_of("critical_points").find("<circle") == std::string::npos);
  // The legend names phi' and c' of each fit: atan(0.5) = 26.57 deg.
  CHECK(svg->find("peak: \u03c6\u2032 = 26.6\u00b0, c\u2032 = 10.0 kPa") != std::string::npos);
  CHECK(svg->find("critical: \u03c6\u2032 = 21.8\u00b0, c\u2032 = 0.0 kPa") != std::string::npos);
  // Through the origin: atan(0.5 + 6000 / 140000) = 28.5 deg.
  CHECK(svg->find("peak, through 0: \u03c6\u2032 = 28.5\u00b0") != std::string::npos);
  CHECK(list_series_plots(env).size() == 1);
}

TEST_CASE("no envelope plot without a fitted envelope") {
  CHECK_FALSE(draw_envelope(nullptr));
  CHECK_FALSE(draw_envelope({{"error", "an envelope needs at least 3 specimens"}}));
  CHECK(list_series_plots(nullptr).empty());
  json only_peak = known_envelope();
  only_peak["critical"] = nullptr;  // a job without a critical value: the peak is still drawn
  const std::optional<std::string> svg = draw_envelope(only_peak);
  REQUIRE(svg);
  CHECK(svg->find("critical_points") == std::string::npos);
  CHECK(svg->find("peak_points") != std::string::npos);
}
