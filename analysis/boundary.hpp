// Boundary measurements of the direct shear test (MODEL.md §6): what a laboratory measures on
// the box, from the engine's shear records. Units here are the lab's (mm, kPa, deg), named in
// the fields as in MODEL.md §9.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/direct_shear.hpp"

namespace shearbox {

// One row of the boundary curves (MODEL.md §9 `curves`).
struct BoundaryPoint {
  double displacement_mm;
  double stress_ratio;        // tau / sigma on the upper box (as the lab measures)
  double stress_ratio_lower;  // the same from the lower box
  double shear_force_N, normal_force_N;
  double shear_stress_kPa, normal_stress_kPa;                      // nominal: force / (L b)
  double shear_stress_corrected_kPa, normal_stress_corrected_kPa;  // area (L - u) b
  double vertical_displacement_mm;                                 // + = dilation
  double platen_rotation_deg;
  double coordination_number;
};

struct BoundaryParameters {
  double peak_stress_ratio, peak_phi_ds_deg, peak_displacement_mm, peak_shear_stress_kPa,
      peak_vertical_displacement_mm;
  // Peak dilation angle atan(dv/du) from a linear fit over +-0.25 mm about the peak [choice].
  double peak_psi_deg;
  // Critical state (MODEL.md §6): the mean over the final window where |dv/du| stays below
  // tan(2 deg), if that window spans at least max(1 mm, 20 % of the run) [choice]; source
  // "critical_state". Otherwise the mean over the last 2 mm (the whole run when shorter), source
  // "end_of_test": a laboratory reports the ultimate strength at the end of travel the same way,
  // so a result always has one. critical_from_mm is where the averaged records begin. Empty
  // (and the source "") only without records.
  bool critical_state_reached;
  std::string critical_source;
  std::optional<double> critical_stress_ratio, critical_phi_ds_deg, critical_shear_stress_kPa,
      critical_from_mm;
  // Quasi-static check (MODEL.md §6): mean |F_upper - F_lower| / mean |F_upper| over the run.
  double quasi_static_mismatch;
};

struct BoundaryAnalysisOptions {
  double psi_fit_half_width_mm = 0.25;
  double critical_dilation_rate = 0.03492;  // tan(2 deg)
  double critical_min_window_mm = 1.0;
  double critical_min_window_fraction = 0.2;
  double end_of_test_window_mm = 2.0;  // the fallback when the criterion is not met
};

std::vector<BoundaryPoint> boundary_curves(const std::vector<ShearRecord>& records,
                                           double box_length, double thickness);
BoundaryParameters boundary_parameters(const std::vector<BoundaryPoint>& curves,
                                       const BoundaryAnalysisOptions& options = {});

// [choice] Quasi-static when the upper and lower box forces agree to 5 % (MODEL.md §6): the
// criterion for the default inertial number; above it the curves carry inertia.
inline constexpr double kQuasiStaticMismatch = 0.05;
inline bool is_quasi_static(const BoundaryParameters& b) {
  return b.quasi_static_mismatch < kQuasiStaticMismatch;
}

// Index of the first record with displacement >= end - window_mm (0 when the run is shorter):
// the records a laboratory averages for an end-of-travel value.
std::size_t end_of_test_start(const std::vector<BoundaryPoint>& curves, double window_mm);

// Slope of the least-squares line through (x, y) for x in [x0, x1]; nullopt with < 2 points.
std::optional<double> local_slope(const std::vector<BoundaryPoint>& curves, double x0, double x1);

}  // namespace shearbox
