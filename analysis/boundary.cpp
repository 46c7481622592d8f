#include "boundary.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shearbox {

namespace {
double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// Records land on the first step past each interval, so "u >= end - 2 mm" would hinge on
// sub-step overshoots (of order 1e-4 mm) of two records; 1e-3 mm is far below the 0.05 mm
// record spacing and far above a step's travel.
constexpr double kPositionToleranceMm = 1e-3;

// First record of the final run of records whose local |dv/du| stays below the threshold, if
// that run is long enough to count as the critical state; nullopt otherwise.
std::optional<std::size_t> critical_window_start(const std::vector<BoundaryPoint>& c,
                                                 const BoundaryAnalysisOptions& o) {
  const double h = o.psi_fit_half_width_mm;
  const double end = c.back().displacement_mm;
  std::size_t first = c.size();
  for (std::size_t k = c.size(); k-- > 0;) {
    const double u = c[k].displacement_mm;
    const auto slope = local_slope(c, std::max(0.0, u - h), std::min(end, u + h));
    if (!slope || std::abs(*slope) >= o.critical_dilation_rate) break;
    first = k;
  }
  const double needed = std::max(o.critical_min_window_mm, o.critical_min_window_fraction * end);
  if (first < c.size() && end - c[first].displacement_mm >= needed) return first;
  return std::nullopt;
}

// The critical values are the means over records first..end, whichever rule chose first.
void set_critical_state(const std::vector<BoundaryPoint>& c, const BoundaryAnalysisOptions& o,
                        BoundaryParameters& b) {
  const std::optional<std::size_t> reached = critical_window_start(c, o);
  b.critical_state_reached = reached.has_value();
  b.critical_source = reached ? "critical_state" : "end_of_test";
  const std::size_t first = reached ? *reached : end_of_test_start(c, o.end_of_test_window_mm);
  double ratio = 0.0, tau = 0.0;
  for (std::size_t k = first; k < c.size(); ++k) {
    ratio += c[k].stress_ratio;
    tau += c[k].shear_stress_kPa;
  }
  const double n = static_cast<double>(c.size() - first);
  b.critical_stress_ratio = ratio / n;
  b.critical_phi_ds_deg = deg(std::atan(ratio / n));
  b.critical_shear_stress_kPa = tau / n;
  b.critical_from_mm = c[first].displacement_mm;
}
}  // namespace

std::vector<BoundaryPoint> boundary_curves(const std::vector<ShearRecord>& records,
                                           double box_length, double thickness) {
  std::vector<BoundaryPoint> out;
  out.reserve(records.size());
  for (const ShearRecord& r : records) {
    const double nominal = box_length * thickness;
    const double corrected = (box_length - r.displacement) * thickness;
    BoundaryPoint p{};
    p.displacement_mm = r.displacement * 1e3;
    p.stress_ratio = r.normal_force != 0.0 ? r.shear_force / r.normal_force : 0.0;
    p.stress_ratio_lower = r.normal_force != 0.0 ? r.shear_force_lower / r.normal_force : 0.0;
    p.shear_force_N = r.shear_force;
    p.normal_force_N = r.normal_force;
    p.shear_stress_kPa = r.shear_force / nominal * 1e-3;
    p.normal_stress_kPa = r.normal_force / nominal * 1e-3;
    p.shear_stress_corrected_kPa = r.shear_force / corrected * 1e-3;
    p.normal_stress_corrected_kPa = r.normal_force / corrected * 1e-3;
    p.vertical_displacement_mm = r.vertical_displacement * 1e3;
    p.platen_rotation_deg = deg(r.platen_rotation);
    p.coordination_number = r.coordination_number;
    out.push_back(p);
  }
  return out;
}

std::optional<double> local_slope(const std::vector<BoundaryPoint>& c, double x0, double x1) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const BoundaryPoint& p : c) {
    if (p.displacement_mm < x0 || p.displacement_mm > x1) continue;
    const double x = p.displacement_mm, y = p.vertical_displacement_mm;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double den = n * sxx - sx * sx;
  if (n < 2 || den <= 0.0) return std::nullopt;
  return (n * sxy - sx * sy) / den;
}

std::size_t end_of_test_start(const std::vector<BoundaryPoint>& c, double window_mm) {
  if (c.empty()) return 0;
  const double from = c.back().displacement_mm - window_mm - kPositionToleranceMm;
  std::size_t first = c.size() - 1;  // the last record always counts
  while (first > 0 && c[first - 1].displacement_mm >= from) --first;
  return first;
}

BoundaryParameters boundary_parameters(const std::vector<BoundaryPoint>& c,
                                       const BoundaryAnalysisOptions& o) {
  BoundaryParameters b{};
  if (c.empty()) return b;
  const auto peak = std::max_element(c.begin(), c.end(), [](const auto& a, const auto& z) {
    return a.stress_ratio < z.stress_ratio;
  });
  b.peak_stress_ratio = peak->stress_ratio;
  b.peak_phi_ds_deg = deg(std::atan(peak->stress_ratio));
  b.peak_displacement_mm = peak->displacement_mm;
  b.peak_shear_stress_kPa = peak->shear_stress_kPa;
  b.peak_vertical_displacement_mm = peak->vertical_displacement_mm;
  const double h = o.psi_fit_half_width_mm;
  b.peak_psi_deg = deg(std::atan(
      local_slope(c, peak->displacement_mm - h, peak->displacement_mm + h).value_or(0.0)));

  set_critical_state(c, o, b);

  double diff = 0.0, upper = 0.0;
  for (const BoundaryPoint& p : c) {
    diff += std::abs(p.shear_force_N - p.stress_ratio_lower * p.normal_force_N);
    upper += std::abs(p.shear_force_N);
  }
  b.quasi_static_mismatch = upper > 0.0 ? diff / upper : 0.0;
  return b;
}

}  // namespace shearbox
