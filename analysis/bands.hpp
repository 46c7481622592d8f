// Strain-field snapshots and shear bands (MODEL.md §7.2, §7.5).
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "analysis/strain_grid.hpp"

namespace shearbox {

// Green-St Venant strain of the whole grid at one snapshot (compression positive): the finite
// measure, because inside a band the shear reaches order one after a few millimetres.
struct StrainFieldSnapshot {
  double displacement = 0.0;                        // shear displacement u (unit: m)
  GridSpec grid;                                    // reference configuration
  std::vector<double> e12, volumetric, deviatoric;  // deviatoric = e_1 - e_2 (max shear)
};

StrainFieldSnapshot strain_field_snapshot(const StrainGrid& grid, const ParticleState& current,
                                          double displacement);

// The band seen in one snapshot.
struct BandColumnProfile {
  double x = 0.0;          // grid column (unit: m)
  double y_peak = 0.0;     // height of the column's largest shear strain (unit: m)
  double width = 0.0;      // vertical width where the strain exceeds half that peak (unit: m)
  double peak = 0.0;       // the peak shear strain
  bool localised = false;  // peak >= kLocalisationRatio x the column's median
};

struct BandSnapshot {
  double displacement = 0.0;  // (unit: m)
  std::vector<BandColumnProfile> columns;
  double localised_fraction = 0.0;  // of the columns
  bool spans = false;               // localised_fraction >= kSpanFraction
  // Centre line fitted through the localised columns' peaks (least squares; needs >= 3).
  bool has_line = false;
  double angle = 0.0;      // orientation from horizontal, counter-clockwise (unit: rad)
  double intercept = 0.0;  // y of the line at x = 0 (unit: m)
  double curvature = 0.0;  // of a quadratic fit at mid-span (unit: 1/m)
  double thickness = 0.0;  // median localised width x cos(angle), across the band (unit: m)
};

// [choice] A column is localised when its peak is at least 3x its median shear strain; the band
// spans the box when 90 % of the columns are localised (docs/ANALYSIS.md).
inline constexpr double kLocalisationRatio = 3.0;
inline constexpr double kSpanFraction = 0.9;

// Looks for the band among the rows with |y| <= half_height (the analysis window's height: the
// band forms at the shear plane; the platen teeth strain the rows next to them too).
BandSnapshot detect_band(const StrainFieldSnapshot& field, double half_height);

// The runs of neighbouring localised columns of a snapshot, as (first x, last x) (unit: m).
std::vector<std::pair<double, double>> localised_spans(const BandSnapshot& band);

// The band a result reports (MODEL.md §7.5): the last snapshot whose band spans the box and has
// a centre line; the onset is the first such snapshot. All empty when no snapshot has one.
struct BandSummary {
  std::optional<double> angle_deg, thickness_d50, curvature_per_mm, onset_mm;
};
BandSummary band_summary(const std::vector<BandSnapshot>& snapshots, double d50);

}  // namespace shearbox
