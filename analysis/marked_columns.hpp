// The marked columns' profiles at a snapshot (MODEL.md §5.4, §7.5): the particles the engine
// marked in each of its sixteen columns at the start of shearing, bottom to top, with their
// reference and current positions; the columns' bending shows the shear band.
#pragma once

#include <vector>

#include "engine/direct_shear.hpp"

namespace shearbox {

// The engine marks columns 0..15 (DirectShearResult::column).
inline constexpr int kMarkedColumns = 16;

struct MarkedColumnProfile {
  int column = 0;
  std::vector<double> x0, y0, x, y;  // reference and current positions (unit: m), by y0
};

struct MarkedColumns {
  double displacement = 0.0;                 // of the snapshot, u (unit: m)
  std::vector<MarkedColumnProfile> columns;  // all kMarkedColumns (one without particles empty)
};

MarkedColumns marked_columns(const DirectShearResult& run, const ShearSnapshot& snapshot);

}  // namespace shearbox
