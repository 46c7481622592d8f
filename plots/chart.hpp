// The x-y chart every curve plot is drawn with: lines (a NaN breaks a line) and point markers,
// axes with nice ticks, labels with units, and a legend. A failure envelope (issue 25's series)
// is one ChartSpec: the measured points as a markers series, each fitted line as a two-point
// line series.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace shearbox::plots {

struct Series {
  std::string key;   // machine name (the curves column), the path's data-series attribute
  std::string name;  // legend text
  std::vector<double> x, y;
  bool markers = false;  // points (scatter) instead of a line
  // The tone and marker shape to draw with (tone(style), shape style % 3); by default the
  // series' index, so that related series (a state's points and its fitted line) can share one.
  std::optional<std::size_t> style = std::nullopt;
};

struct ChartSpec {
  std::string title;
  std::string x_label, y_label;  // with the unit, e.g. "shear displacement u (mm)"
  std::vector<Series> series;
  bool y_includes_zero = false;  // e.g. stresses and energies, read against zero
  bool x_includes_zero = true;
};

// Page size of a chart, in pixels at 100 % (readable at 600 px wide).
inline constexpr double kChartWidth = 640.0;
inline constexpr double kChartHeight = 420.0;

// The SVG document. The plot area is a <g class="plot-area"> carrying data-x-domain,
// data-y-domain (data units) and data-x-range, data-y-range (pixels), so a reader can map the
// path points back to data.
std::string draw_chart(const ChartSpec& chart);

// Stroke and marker of series k: colours that differ in lightness as well as hue, each with its
// own dash pattern, so lines stay apart in greyscale print.
struct Tone {
  const char* colour;
  const char* dash;  // stroke-dasharray, "" for solid
  double width;
};
const Tone& tone(std::size_t k);

}  // namespace shearbox::plots
