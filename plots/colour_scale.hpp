// The colour scale of the strain-field plots: viridis (van der Walt & Smith), whose lightness
// rises monotonically from dark violet to light yellow, so the levels keep their order when the
// plot is printed in greyscale.
#pragma once

#include <string>

namespace shearbox::plots {

// "#rrggbb" at t in [0, 1] (clamped), linear between nine anchors of the published map.
std::string viridis(double t);

}  // namespace shearbox::plots
