#include "plots/field_plot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "plots/axes.hpp"
#include "plots/colour_scale.hpp"
#include "plots/svg.hpp"

namespace shearbox::plots {

namespace {

// The level band of v: edges lo + k step, k = 0..bands.
int band_of(double v, const Ticks& levels, int bands) {
  const int b = static_cast<int>(std::floor((v - levels.lo) / levels.step));
  return std::clamp(b, 0, bands - 1);
}

// The range the colour levels span: the 0.5th to the 99.5th percentile of the finite values. A
// DEM strain field has grain-scale outliers (a rattler's cell at e12 = 7 beside a band at 0.3);
// over the full range every level but one would be empty. Values beyond fall in the end levels,
// whose colour-bar labels say so (<= and >=).
Extent level_range(const std::vector<double>& values) {
  std::vector<double> v;
  for (const double x : values)
    if (std::isfinite(x)) v.push_back(x);
  Extent e;
  if (v.empty()) return e;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
  };
  e.add(at(0.005));
  e.add(at(0.995));
  return e;
}

struct BarBox {
  double x, top, height;
};

// The colour bar: one box per level band, bottom to top, its edges labelled (the end ones with
// <= and >= when values beyond them were folded in), the quantity along the right edge.
void colour_bar(Svg& svg, const BarBox& box, const Ticks& levels, bool clipped_lo, bool clipped_hi,
                const std::string& quantity) {
  const int bands = std::max(1, static_cast<int>(levels.values.size()) - 1);
  const double bw = 16.0, band_h = box.height / bands, bottom = box.top + box.height;
  for (int b = 0; b < bands; ++b)
    svg.rect(box.x, bottom - (b + 1) * band_h, bw, band_h,
             "fill=\"" + viridis((b + 0.5) / bands) + "\"");
  svg.rect(box.x, box.top, bw, box.height, "fill=\"none\" stroke=\"#000000\"");
  const int every = bands > 10 ? 2 : 1;
  for (int k = 0; k <= bands; k += every) {
    std::string label = tick_label(levels.values[static_cast<std::size_t>(k)], levels.decimals);
    if (k == 0 && clipped_lo) label = "\u2264 " + label;
    if (k == bands && clipped_hi) label = "\u2265 " + label;
    svg.text(box.x + bw + 5.0, bottom - k * band_h + 4.0, label, "font-size=\"11\"");
  }
  svg.text(box.x + bw + 74.0, box.top + box.height / 2.0, quantity, "font-size=\"12\"", "middle",
           -90.0);
}

}  // namespace

std::string draw_field(const FieldPlotSpec& spec) {
  FieldPlotSpec s = spec;
  FieldGrid& g = s.grid;
  g.nx = std::max(g.nx, 1);
  g.ny = std::max(g.ny, 1);
  // A grid short of values (a damaged document) shows the missing nodes as blank.
  g.values.resize(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), std::nan(""));
  const double W = 640.0, left = 64.0, right = W - 120.0, top = 40.0;
  const double x_lo = g.x0_mm - 0.5 * g.dx_mm, x_hi = g.x0_mm + (g.nx - 0.5) * g.dx_mm;
  const double y_lo = g.y0_mm - 0.5 * g.dy_mm, y_hi = g.y0_mm + (g.ny - 0.5) * g.dy_mm;
  const double mm = std::min((right - left) / (x_hi - x_lo), 380.0 / (y_hi - y_lo));
  const double map_w = (x_hi - x_lo) * mm, map_h = (y_hi - y_lo) * mm;
  const double bottom = top + map_h, H = std::max(bottom, top + 120.0) + 56.0;
  const Scale sx{x_lo, x_hi, left, left + map_w}, sy{y_lo, y_hi, bottom, top};
  Svg svg(W, H, s.title);
  svg.text(W / 2.0, 22.0, s.title, "font-size=\"15\" font-weight=\"bold\"", "middle");

  const Extent all = extent_of(g.values), e = level_range(g.values);
  const Ticks levels = nice_ticks(e.lo, e.hi, 8);
  const bool clipped_lo = all.lo<levels.lo, clipped_hi = all.hi> levels.hi;
  const int bands = std::max(1, static_cast<int>(levels.values.size()) - 1);

  // Filled contours: each node's cell in the colour of its level band, runs along a row merged.
  svg.open_group("class=\"field\" shape-rendering=\"crispEdges\" data-x-domain=\"" + exact(x_lo) +
                 " " + exact(x_hi) + "\" data-y-domain=\"" + exact(y_lo) + " " + exact(y_hi) +
                 "\" data-x-range=\"" + exact(sx.p0) + " " + exact(sx.p1) + "\" data-y-range=\"" +
                 exact(sy.p0) + " " + exact(sy.p1) + "\"");
  for (int j = 0; j < g.ny; ++j) {
    int i = 0;
    while (i < g.nx) {
      const double v = g.values[static_cast<std::size_t>(j * g.nx + i)];
      if (!std::isfinite(v)) {
        ++i;
        continue;
      }
      const int b = band_of(v, levels, bands);
      int k = i + 1;
      while (k < g.nx) {
        const double w = g.values[static_cast<std::size_t>(j * g.nx + k)];
        if (!std::isfinite(w) || band_of(w, levels, bands) != b) break;
        ++k;
      }
      const double xa = sx(g.x0_mm + (i - 0.5) * g.dx_mm), xb = sx(g.x0_mm + (k - 0.5) * g.dx_mm);
      const double ya = sy(g.y0_mm + (j + 0.5) * g.dy_mm), yb = sy(g.y0_mm + (j - 0.5) * g.dy_mm);
      svg.rect(
          xa, ya, xb - xa, yb - ya,
          "fill=\"" + viridis((b + 0.5) / bands) + "\" data-level=\"" + std::to_string(b) + "\"");
      i = k;
    }
  }
  svg.close_group();

  // The band centre line over the field: black under white, visible on dark and light levels.
  if (!s.band_x_mm.empty()) {
    std::string d;
    for (std::size_t k = 0; k < s.band_x_mm.size() && k < s.band_y_mm.size(); ++k)
      path_point(d, k == 0, sx(s.band_x_mm[k]), sy(s.band_y_mm[k]));
    svg.path(d, "fill=\"none\" stroke=\"#000000\" stroke-width=\"4\" stroke-linejoin=\"round\"");
    svg.path(d,
             "class=\"band-line\" fill=\"none\" stroke=\"#ffffff\" stroke-width=\"1.8\" "
             "stroke-dasharray=\"6 3\" stroke-linejoin=\"round\"");
  }
  // The fitted straight band line over the span of the centre line: solid, black on white.
  const Extent span = extent_of(s.band_x_mm);
  if (std::isfinite(s.band_angle_deg) && std::isfinite(s.band_intercept_mm) && !span.empty()) {
    const double slope = std::tan(s.band_angle_deg * std::numbers::pi / 180.0);
    std::string d;
    path_point(d, true, sx(span.lo), sy(s.band_intercept_mm + slope * span.lo));
    path_point(d, false, sx(span.hi), sy(s.band_intercept_mm + slope * span.hi));
    svg.path(d, "fill=\"none\" stroke=\"#ffffff\" stroke-width=\"4.5\"");
    svg.path(d, "class=\"band-fit\" fill=\"none\" stroke=\"#000000\" stroke-width=\"2\"");
  }
  svg.rect(left, top, map_w, map_h, "fill=\"none\" stroke=\"#000000\"");

  // Axes in mm.
  const Ticks tx = nice_ticks(x_lo, x_hi, 6), ty = nice_ticks(y_lo, y_hi, 4);
  for (const double v : tx.values) {
    if (v < x_lo - 0.01 * tx.step || v > x_hi + 0.01 * tx.step) continue;  // 0 at a cell edge
    svg.line(sx(v), bottom, sx(v), bottom + 5.0, "stroke=\"#000000\"");
    svg.text(sx(v), bottom + 18.0, tick_label(v, tx.decimals), "font-size=\"12\"", "middle");
  }
  for (const double v : ty.values) {
    if (v < y_lo - 0.01 * ty.step || v > y_hi + 0.01 * ty.step) continue;
    svg.line(left - 5.0, sy(v), left, sy(v), "stroke=\"#000000\"");
    svg.text(left - 8.0, sy(v) + 4.0, tick_label(v, ty.decimals), "font-size=\"12\"", "end");
  }
  svg.text(left + map_w / 2.0, H - 20.0, "x, reference position (mm)", "", "middle");
  svg.text(16.0, top + map_h / 2.0, "y (mm)", "", "middle", -90.0);
  if (!s.band_x_mm.empty())
    svg.text(left, H - 4.0,
             "dashed: band centre line (height of the largest shear strain per column); "
             "solid: its straight fit",
             "font-size=\"11\"");

  colour_bar(svg, {right + 22.0, top, std::max(120.0, map_h)}, levels, clipped_lo, clipped_hi,
             s.quantity);
  return svg.finish();
}

}  // namespace shearbox::plots
