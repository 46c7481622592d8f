// The window's parameters (MODEL.md §7.3, §7.4, §9): its peak, the dilatancy and the fabric
// there, its critical phi_ps and what the flow rules predict. Units are the lab's (mm, deg), each
// field named as its parameter in MODEL.md §9.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "analysis/window_series.hpp"

namespace shearbox {

// The dilatancy of the peak record's increment (MODEL.md §7.3); NaN where it is undefined.
struct PeakDilatancy {
  double psi_deg, delta_deg, c, A_deg, eta_deg, alpha_deg, theta_R_deg;
  double flow_rule_phi_ps_deg;    // extended Rowe with the critical phi_ps
  double flow_rule_residual_deg;  // measured peak phi_ps minus flow_rule_phi_ps_deg
  double davis_phi_ds_deg;        // Davis, paper eq. 38
};

// The fabric fit at the peak record (MODEL.md §7.4) and its self-check against the window stress.
struct PeakFabric {
  double a, a_n, a_s, a_w;
  double stress_error;  // |rebuilt - measured| / |measured|, Frobenius
};

struct WindowParameters {
  // [choice] The window's "peak" is the record of its largest (tau/sigma)_ps (MODEL.md §7.3):
  // Rowe's flow rule relates the peak stress ratio to the dilatancy there.
  std::size_t peak = 0;
  double peak_ratio_ps, peak_phi_ps_deg, peak_displacement_mm, peak_beta_deg;
  double peak_ratio_ds, peak_phi_ds_deg;   // at the record of the largest (tau/sigma)_ds
  double critical_phi_ps_deg;              // NaN when the boundary has no critical window
  double theta_C_deg;                      // Mohr-Coulomb band orientation at the peak
  std::optional<PeakDilatancy> dilatancy;  // when the peak record's increment has one
  std::optional<PeakFabric> fabric;        // when asked for and fitted at the peak
};

// Index of the first record with the largest (tau/sigma)_ps, or (tau/sigma)_ds; 0 for no records.
std::size_t window_peak_record(const std::vector<WindowRecord>& records);
std::size_t window_peak_ds_record(const std::vector<WindowRecord>& records);

// The fabric of a record was fitted: it was measured and had enough contacts (MODEL.md §7.4).
bool fabric_fitted(const std::optional<Anisotropy>& fabric);

// `records` non-empty. `critical_from_mm` is where the boundary's critical values begin
// (BoundaryParameters); `fabric` whether the fabric parameters were asked for.
WindowParameters window_parameters(const std::vector<WindowRecord>& records,
                                   const std::optional<double>& critical_from_mm, bool fabric);

}  // namespace shearbox
