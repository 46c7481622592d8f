#include "relative_density.hpp"

#include <algorithm>

namespace shearbox {

const std::vector<DensityLimits>& measured_density_limits() {
  // bench/density_limits.sh BUILD OUT 1.1,2.0,3.0,5.0 1,2 (full size 88 x 56 mm, 100 kPa,
  // shipped material, the means of seeds 1 and 2; docs/SCENE.md "Relative density" has each run).
  static const std::vector<DensityLimits> table = {
      {1.1, 0.0990, 0.2751},
      {2.0, 0.1196, 0.2569},
      {3.0, 0.1170, 0.2709},
      {5.0, 0.1150, 0.2637},
  };
  return table;
}

DensityLimits density_limits(double ratio) {
  const std::vector<DensityLimits>& t = measured_density_limits();
  if (ratio <= t.front().dmax_over_dmin) return t.front();
  if (ratio >= t.back().dmax_over_dmin) return t.back();
  const auto hi = std::find_if(t.begin(), t.end(),
                               [&](const DensityLimits& l) { return l.dmax_over_dmin >= ratio; });
  const DensityLimits& a = *(hi - 1);
  const DensityLimits& b = *hi;
  const double f = (ratio - a.dmax_over_dmin) / (b.dmax_over_dmin - a.dmax_over_dmin);
  return {ratio, a.e_min + f * (b.e_min - a.e_min), a.e_max + f * (b.e_max - a.e_max)};
}

double relative_density_percent(double e, const DensityLimits& l) {
  return 100.0 * (l.e_max - e) / (l.e_max - l.e_min);
}

double void_ratio_for(double dr, const DensityLimits& l) {
  return l.e_max - 0.01 * dr * (l.e_max - l.e_min);
}

}  // namespace shearbox
