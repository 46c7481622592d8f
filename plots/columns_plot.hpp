// The deformed marked columns (the paper's Fig. 5; MODEL.md §5.4 and §7.5): the particles
// of sixteen vertical columns marked at the start of shearing, at their reference and at their
// current positions, drawn to scale.
#pragma once

#include <string>
#include <vector>

namespace shearbox::plots {

struct MarkedColumn {
  std::vector<double> x0_mm, y0_mm;  // reference positions, bottom to top
  std::vector<double> x_mm, y_mm;    // positions at the snapshot
};

struct ColumnsPlotSpec {
  std::string title;
  std::vector<MarkedColumn> columns;
};

std::string draw_columns(const ColumnsPlotSpec& spec);

}  // namespace shearbox::plots
