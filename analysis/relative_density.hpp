// Relative density of the engine's 2D material (MODEL.md §5.5, docs/SCENE.md "Relative
// density"): Dr = (e_max - e) / (e_max - e_min), with e_min and e_max the void ratios of the
// engine's densest and loosest reproducible preparations at a reference stress, measured per
// size ratio by bench/density_limits.sh on the shipped material and box.
#pragma once

#include <vector>

namespace shearbox {

// [choice] The limits are taken at 100 kPa, the calibration stress (docs/SCENE.md says why).
inline constexpr double kDensityReferenceStress_kPa = 100.0;

struct DensityLimits {
  double dmax_over_dmin;
  double e_min, e_max;  // void ratios: preparation friction 0 and kMaxPreparationFriction
};

// The measured limits, by size ratio (ascending).
const std::vector<DensityLimits>& measured_density_limits();

// The limits at a size ratio: linear between the measured ratios, the nearest end outside them.
DensityLimits density_limits(double dmax_over_dmin);

// In percent, as laboratories and the paper's Table 1 give it: above 100 for a specimen denser
// than the densest preparation at the reference stress (a higher stress compresses past it).
double relative_density_percent(double void_ratio, const DensityLimits& limits);
double void_ratio_for(double relative_density_percent, const DensityLimits& limits);

}  // namespace shearbox
