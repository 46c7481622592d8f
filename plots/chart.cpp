#include "plots/chart.hpp"

#include <algorithm>
#include <cmath>

#include "plots/axes.hpp"
#include "plots/svg.hpp"

namespace shearbox::plots {

namespace {

constexpr Tone kTones[] = {
    {"#08306b", "", 2.0},          // dark blue, solid
    {"#d95f02", "7 4", 2.0},       // orange, dashed
    {"#1b9e77", "2 3", 2.2},       // green, dotted
    {"#7a0177", "10 3 2 3", 1.8},  // purple, dash-dot
    {"#666666", "4 2", 1.6},       // grey, short dash
    {"#a6761d", "12 4", 1.6},      // brown, long dash
    {"#000000", "1 2", 1.4},       // black, fine dots
    {"#e7298a", "6 2 1 2", 1.6},   // pink, dash-dot
};

std::string stroke_attrs(const Tone& t) {
  std::string a = "fill=\"none\" stroke=\"";
  a += t.colour;
  a += "\" stroke-width=\"" + fixed(t.width) + "\" stroke-linejoin=\"round\"";
  if (*t.dash != '\0') {
    a += " stroke-dasharray=\"";
    a += t.dash;
    a += "\"";
  }
  return a;
}

// A marker of series k: a different shape per series (circle, square, triangle), as colour
// alone does not survive greyscale.
void marker(Svg& svg, std::size_t k, double x, double y, const Tone& t) {
  std::string fill = "fill=\"";
  fill += t.colour;
  fill += "\" stroke=\"#ffffff\" stroke-width=\"0.8\"";
  switch (k % 3) {
    case 0:
      svg.circle(x, y, 4.0, fill + " class=\"marker\"");
      break;
    case 1:
      svg.rect(x - 3.6, y - 3.6, 7.2, 7.2, fill + " class=\"marker\"");
      break;
    default: {
      std::string d;
      path_point(d, true, x, y - 4.6);
      path_point(d, false, x + 4.2, y + 3.2);
      path_point(d, false, x - 4.2, y + 3.2);
      svg.path(d + " Z", fill + " class=\"marker\"");
    }
  }
}

// Legend entries in rows across the top; returns the rows' height.
double legend(Svg& svg, const ChartSpec& c, double left, double right, double top, bool draw) {
  double x = left, y = top;
  bool any = false;
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const Series& s = c.series[k];
    const double w = 34.0 + 7.0 * static_cast<double>(s.name.size()) + 16.0;
    if (x + w > right && x > left) {
      x = left;
      y += 18.0;
    }
    if (draw) {
      const std::size_t style = s.style.value_or(k);
      const Tone& t = tone(style);
      if (s.markers) {
        marker(svg, style, x + 14.0, y, t);
      } else {
        svg.line(x, y, x + 28.0, y, stroke_attrs(t));
      }
      svg.text(x + 34.0, y + 4.5, s.name, "font-size=\"12\"");
    }
    x += w;
    any = true;
  }
  return any ? y - top + 18.0 : 0.0;
}

}  // namespace

const Tone& tone(std::size_t k) { return kTones[k % (sizeof kTones / sizeof kTones[0])]; }

std::string draw_chart(const ChartSpec& c) {
  const double W = kChartWidth, H = kChartHeight;
  const double left = 78.0, right = W - 18.0, bottom = H - 52.0;
  Svg svg(W, H, c.title);
  svg.text(W / 2.0, 22.0, c.title, "font-size=\"15\" font-weight=\"bold\"", "middle");
  const double top = 40.0 + legend(svg, c, left, right, 40.0, false) + 6.0;
  legend(svg, c, left, right, 40.0, true);

  Extent ex, ey;
  for (const Series& s : c.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        ex.add(s.x[i]);
        ey.add(s.y[i]);
      }
  }
  if (c.x_includes_zero) ex.add(0.0);
  if (c.y_includes_zero) ey.add(0.0);
  const Ticks tx = nice_ticks(ex.lo, ex.hi, 6), ty = nice_ticks(ey.lo, ey.hi, 5);
  const Scale sx{tx.lo, tx.hi, left, right}, sy{ty.lo, ty.hi, bottom, top};

  // Grid, frame and ticks.
  for (const double v : tx.values) {
    const double px = sx(v);
    svg.line(px, top, px, bottom, "stroke=\"#e3e3e3\" stroke-width=\"1\"");
    svg.line(px, bottom, px, bottom + 5.0, "stroke=\"#000000\"");
    svg.text(px, bottom + 19.0, tick_label(v, tx.decimals), "font-size=\"12\"", "middle");
  }
  for (const double v : ty.values) {
    const double py = sy(v);
    svg.line(left, py, right, py, "stroke=\"#e3e3e3\" stroke-width=\"1\"");
    svg.line(left - 5.0, py, left, py, "stroke=\"#000000\"");
    svg.text(left - 8.0, py + 4.0, tick_label(v, ty.decimals), "font-size=\"12\"", "end");
  }
  if (ty.lo < 0.0 && ty.hi > 0.0)
    svg.line(left, sy(0.0), right, sy(0.0), "stroke=\"#9a9a9a\" stroke-width=\"1\"");
  svg.rect(left, top, right - left, bottom - top, "fill=\"none\" stroke=\"#000000\"");
  svg.text((left + right) / 2.0, H - 12.0, c.x_label, "", "middle");
  svg.text(18.0, (top + bottom) / 2.0, c.y_label, "", "middle", -90.0);

  svg.open_group("class=\"plot-area\" data-x-domain=\"" + exact(tx.lo) + " " + exact(tx.hi) +
                 "\" data-y-domain=\"" + exact(ty.lo) + " " + exact(ty.hi) + "\" data-x-range=\"" +
                 exact(left) + " " + exact(right) + "\" data-y-range=\"" + exact(bottom) + " " +
                 exact(top) + "\"");
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const Series& s = c.series[k];
    const std::size_t style = s.style.value_or(k);
    const std::size_t n = std::min(s.x.size(), s.y.size());
    const std::string key = "data-series=\"" + escape_xml(s.key) + "\"";
    if (s.markers) {
      svg.open_group(key + " class=\"markers\"");
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          marker(svg, style, sx(s.x[i]), sy(s.y[i]), tone(style));
      svg.close_group();
      continue;
    }
    std::string d;
    bool pen_up = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen_up = true;
        continue;
      }
      path_point(d, pen_up, sx(s.x[i]), sy(s.y[i]));
      pen_up = false;
    }
    svg.path(d, key + " class=\"series\" " + stroke_attrs(tone(style)));
  }
  svg.close_group();
  return svg.finish();
}

}  // namespace shearbox::plots
