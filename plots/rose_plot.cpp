#include "plots/rose_plot.hpp"

#include <cmath>
#include <numbers>

#include "plots/axes.hpp"
#include "plots/svg.hpp"

namespace shearbox::plots {

std::string draw_rose(const RosePlotSpec& s) {
  const double pi = std::numbers::pi;
  const double W = 640.0, H = 600.0, cx = 320.0, cy = 290.0, R = 205.0;
  Svg svg(W, H, s.title);
  svg.text(W / 2.0, 22.0, s.title, "font-size=\"15\" font-weight=\"bold\"", "middle");

  Extent e;
  for (const double v : s.values) e.add(std::fabs(v));
  if (s.fit)
    for (int k = 0; k < 360; ++k) e.add(std::fabs(s.fit(k * pi / 180.0)));
  const Ticks rt = nice_ticks(0.0, e.empty() ? 1.0 : e.hi, 4);
  const Scale sr{0.0, rt.hi, 0.0, R};
  auto px = [&](double r, double th) { return cx + sr(r) * std::cos(th); };
  auto py = [&](double r, double th) { return cy - sr(r) * std::sin(th); };

  // Polar grid: circles at the radial ticks, spokes every 30 degrees.
  for (const double v : rt.values)
    if (v > 0.0) svg.circle(cx, cy, sr(v), "fill=\"none\" stroke=\"#d0d0d0\"");
  for (int a = 0; a < 360; a += 30) {
    const double th = a * pi / 180.0;
    svg.line(cx, cy, px(rt.hi, th), py(rt.hi, th), "stroke=\"#d0d0d0\"");
    svg.text(cx + (R + 18.0) * std::cos(th), cy - (R + 18.0) * std::sin(th) + 4.0,
             std::to_string(a) + "\u00b0", "font-size=\"12\"", "middle");
  }

  // Sectors: one per bin and per half of the rose.
  const std::size_t n = std::min(s.theta_deg.size(), s.values.size());
  const double half = n > 0 ? 0.5 * pi / static_cast<double>(n) : 0.0;
  svg.open_group("class=\"rose-bins\" data-r-domain=\"0 " + exact(rt.hi) + "\" data-r-range=\"0 " +
                 exact(R) + "\" data-centre=\"" + exact(cx) + " " + exact(cy) + "\"");
  for (std::size_t k = 0; k < n; ++k) {
    const double v = s.values[k];
    if (!std::isfinite(v)) continue;
    const double r = std::fabs(v);
    const bool negative = s.signed_values && v < 0.0;
    const std::string fill = negative
                                 ? "fill=\"#ffffff\" stroke=\"#5a5a5a\" stroke-dasharray=\"3 2\""
                                 : "fill=\"#9ecae1\" stroke=\"#3a6d8c\"";
    for (const double offset : {0.0, pi}) {
      const double th = s.theta_deg[k] * pi / 180.0 + offset;
      std::string d;
      path_point(d, true, cx, cy);
      path_point(d, false, px(r, th - half), py(r, th - half));
      d += " A " + fixed(sr(r)) + " " + fixed(sr(r)) + " 0 0 0 " + fixed(px(r, th + half)) + " " +
           fixed(py(r, th + half)) + " Z";
      svg.path(d, fill + " stroke-width=\"0.7\" data-value=\"" + exact(v) + "\"");
    }
  }
  svg.close_group();

  if (s.fit) {
    std::string d;
    for (int k = 0; k <= 360; ++k) {
      const double th = k * pi / 180.0;
      path_point(d, k == 0, px(std::fabs(s.fit(th)), th), py(std::fabs(s.fit(th)), th));
    }
    svg.path(d, "class=\"fit\" fill=\"none\" stroke=\"#b2182b\" stroke-width=\"2.2\"");
  }

  // The radial tick labels on top of the sectors, with a white halo, along the 80-degree line.
  for (const double v : rt.values) {
    if (v <= 0.0) continue;
    const double th = 80.0 * pi / 180.0;
    svg.circle(cx, cy, sr(v),
               "fill=\"none\" stroke=\"#707070\" stroke-width=\"0.6\" "
               "stroke-dasharray=\"2 3\"");
    svg.text(px(v, th) + 3.0, py(v, th) - 3.0, tick_label(v, rt.decimals),
             "font-size=\"11\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"");
  }

  // Legend under the rose.
  double y = H - 34.0;
  svg.rect(40.0, y - 7.0, 14.0, 12.0, "fill=\"#9ecae1\" stroke=\"#3a6d8c\"");
  svg.text(60.0, y + 4.0, s.signed_values ? "binned mean, positive" : "binned data",
           "font-size=\"12\"");
  double x = 60.0 + (s.signed_values ? 150.0 : 90.0);
  if (s.signed_values) {
    svg.rect(x, y - 7.0, 14.0, 12.0,
             "fill=\"#ffffff\" stroke=\"#5a5a5a\" stroke-dasharray=\"3 2\"");
    svg.text(x + 20.0, y + 4.0, "negative (radius = magnitude)", "font-size=\"12\"");
    x += 220.0;
  }
  if (s.fit) {
    svg.line(x, y, x + 28.0, y, "stroke=\"#b2182b\" stroke-width=\"2.2\"");
    svg.text(x + 34.0, y + 4.0, s.fit_name, "font-size=\"12\"");
  }
  svg.text(40.0, H - 10.0,
           "radius: " + s.quantity + "; angle: contact normal from the shear direction (x)",
           "font-size=\"12\"");
  return svg.finish();
}

}  // namespace shearbox::plots
