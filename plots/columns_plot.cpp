#include "plots/columns_plot.hpp"

#include <algorithm>

#include "plots/axes.hpp"
#include "plots/svg.hpp"

namespace shearbox::plots {

std::string draw_columns(const ColumnsPlotSpec& s) {
  Extent ex, ey;
  for (const MarkedColumn& c : s.columns) {
    for (const double v : c.x0_mm) ex.add(v);
    for (const double v : c.x_mm) ex.add(v);
    for (const double v : c.y0_mm) ey.add(v);
    for (const double v : c.y_mm) ey.add(v);
  }
  const Ticks tx = nice_ticks(ex.lo, ex.hi, 10), ty = nice_ticks(ey.lo, ey.hi, 8);
  const double W = 640.0, left = 64.0, right = W - 18.0, top = 64.0;
  const double mm = std::min((right - left) / (tx.hi - tx.lo), 420.0 / (ty.hi - ty.lo));
  const double map_w = (tx.hi - tx.lo) * mm, map_h = (ty.hi - ty.lo) * mm;
  const double bottom = top + map_h, H = bottom + 48.0;
  const Scale sx{tx.lo, tx.hi, left, left + map_w}, sy{ty.lo, ty.hi, bottom, top};
  Svg svg(W, H, s.title);
  svg.text(W / 2.0, 22.0, s.title, "font-size=\"15\" font-weight=\"bold\"", "middle");
  // Legend: reference (light, thin) and deformed (dark, with the particles as dots).
  svg.line(left, 44.0, left + 28.0, 44.0, "stroke=\"#9a9a9a\" stroke-width=\"1.2\"");
  svg.text(left + 34.0, 48.5, "reference, start of shearing", "font-size=\"12\"");
  svg.line(left + 250.0, 44.0, left + 278.0, 44.0, "stroke=\"#08306b\" stroke-width=\"1.6\"");
  svg.circle(left + 264.0, 44.0, 2.2, "fill=\"#08306b\"");
  svg.text(left + 284.0, 48.5, "at this snapshot (dots: particle centres)", "font-size=\"12\"");

  for (const double v : tx.values) {
    svg.line(sx(v), top, sx(v), bottom, "stroke=\"#eeeeee\"");
    svg.line(sx(v), bottom, sx(v), bottom + 5.0, "stroke=\"#000000\"");
    svg.text(sx(v), bottom + 18.0, tick_label(v, tx.decimals), "font-size=\"12\"", "middle");
  }
  for (const double v : ty.values) {
    svg.line(left, sy(v), left + map_w, sy(v), "stroke=\"#eeeeee\"");
    svg.line(left - 5.0, sy(v), left, sy(v), "stroke=\"#000000\"");
    svg.text(left - 8.0, sy(v) + 4.0, tick_label(v, ty.decimals), "font-size=\"12\"", "end");
  }
  svg.rect(left, top, map_w, map_h, "fill=\"none\" stroke=\"#000000\"");
  svg.open_group("class=\"plot-area\" data-x-domain=\"" + exact(tx.lo) + " " + exact(tx.hi) +
                 "\" data-y-domain=\"" + exact(ty.lo) + " " + exact(ty.hi) + "\" data-x-range=\"" +
                 exact(sx.p0) + " " + exact(sx.p1) + "\" data-y-range=\"" + exact(sy.p0) + " " +
                 exact(sy.p1) + "\"");
  for (const MarkedColumn& c : s.columns) {
    std::string ref, now, dots;
    for (std::size_t k = 0; k < c.x0_mm.size() && k < c.y0_mm.size(); ++k)
      path_point(ref, k == 0, sx(c.x0_mm[k]), sy(c.y0_mm[k]));
    for (std::size_t k = 0; k < c.x_mm.size() && k < c.y_mm.size(); ++k) {
      path_point(now, k == 0, sx(c.x_mm[k]), sy(c.y_mm[k]));
      // A dot as a zero-length segment with round caps: one path for the whole column.
      path_point(dots, true, sx(c.x_mm[k]), sy(c.y_mm[k]));
      dots += " h0";
    }
    svg.path(ref, "fill=\"none\" stroke=\"#9a9a9a\" stroke-width=\"1.2\"");
    svg.path(now, "class=\"column\" fill=\"none\" stroke=\"#08306b\" stroke-width=\"1.6\"");
    svg.path(dots, "fill=\"none\" stroke=\"#08306b\" stroke-width=\"4\" stroke-linecap=\"round\"");
  }
  svg.close_group();
  svg.text(left + map_w / 2.0, H - 12.0, "x (mm)", "", "middle");
  svg.text(16.0, top + map_h / 2.0, "y (mm)", "", "middle", -90.0);
  return svg.finish();
}

}  // namespace shearbox::plots
