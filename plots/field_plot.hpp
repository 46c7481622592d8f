// Strain-field contour plots (MODEL.md §7.2): filled contours of one strain component on the
// reference grid (each node's cell in the colour of its level; no iso-lines, which on a DEM
// field outline every grain-scale speck and add megabytes), a colour bar, and the band centre line
// (§5.5) drawn over them. The specimen is drawn to scale (one mm is the same length across and up).
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace shearbox::plots {

struct FieldGrid {
  double x0_mm = 0.0, y0_mm = 0.0, dx_mm = 1.0, dy_mm = 1.0;
  int nx = 0, ny = 0;
  std::vector<double> values;  // row-major, index j * nx + i
};

struct FieldPlotSpec {
  std::string title;
  std::string quantity;  // the colour bar's label, e.g. "shear strain e12 (–)"
  FieldGrid grid;
  std::vector<double> band_x_mm, band_y_mm;  // the band centre line; empty when none
  // The straight line fitted to it (MODEL.md §7.5): y = intercept + tan(angle) x; NaN if none.
  double band_angle_deg = std::nan("");
  double band_intercept_mm = std::nan("");
};

std::string draw_field(const FieldPlotSpec& spec);

}  // namespace shearbox::plots
