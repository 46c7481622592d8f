#include "analysis/window_peak.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shearbox {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Critical phi_ps (unit: rad): the mean over the records the boundary's critical values average
// (its critical-state window, or the last 2 mm when the criterion is not met, MODEL.md §6), so
// the window and the boundary describe the same part of the test; the flow rule uses it too.
// Compared in mm, as the boundary computed critical_from_mm, so its first record is included
// exactly.
double mean_phi_ps_from(const std::vector<WindowRecord>& w, double from_mm) {
  double sum = 0.0;
  int n = 0;
  for (const WindowRecord& r : w)
    if (r.displacement * 1e3 >= from_mm) {
      sum += r.stress.phi_ps;
      ++n;
    }
  return n > 0 ? sum / n : kNaN;
}

// Extended Rowe and Davis at the peak (MODEL.md §7.3), from the measured phi_ps and phi_crit.
PeakDilatancy peak_dilatancy(const Dilatancy& d, const StressState& s, double phi_crit) {
  PeakDilatancy p{};
  p.psi_deg = deg(d.psi);
  p.delta_deg = deg(d.delta);
  p.c = d.c;
  p.A_deg = deg(d.A);
  p.eta_deg = deg(d.eta);
  p.alpha_deg = deg(d.alpha);
  p.theta_R_deg = deg(d.theta_R);
  const double rowe = rowe_phi_ps(phi_crit, d.A);
  p.flow_rule_phi_ps_deg = deg(rowe);
  p.flow_rule_residual_deg = deg(s.phi_ps - rowe);
  p.davis_phi_ds_deg = deg(davis_phi_ds(s.phi_ps, d.psi));
  return p;
}

PeakFabric peak_fabric(const Anisotropy& f, const StressState& s) {
  const Sym2 e = f.rebuilt_stress - s.sigma;
  const double norm_s = std::hypot(s.sigma.xx, s.sigma.yy, std::sqrt(2.0) * s.sigma.xy);
  return {f.a, f.a_n, f.a_s, f.a_w,
          std::hypot(e.xx, e.yy, std::sqrt(2.0) * e.xy) / std::max(norm_s, 1e-300)};
}

}  // namespace

namespace {
std::size_t first_largest(const std::vector<WindowRecord>& w, double StressState::*ratio) {
  std::size_t peak = 0;
  for (std::size_t k = 0; k < w.size(); ++k)
    if (w[k].stress.*ratio > w[peak].stress.*ratio) peak = k;
  return peak;
}
}  // namespace

std::size_t window_peak_record(const std::vector<WindowRecord>& w) {
  return first_largest(w, &StressState::ratio_ps);
}

std::size_t window_peak_ds_record(const std::vector<WindowRecord>& w) {
  return first_largest(w, &StressState::ratio_ds);
}

// Fewer than 3 contacts leave the three-coefficient fits undetermined (analysis/fabric.cpp).
bool fabric_fitted(const std::optional<Anisotropy>& f) { return f && f->contacts >= 3; }

WindowParameters window_parameters(const std::vector<WindowRecord>& w,
                                   const std::optional<double>& critical_from_mm, bool fabric) {
  WindowParameters p{};
  p.peak = window_peak_record(w);
  const std::size_t peak_ds = window_peak_ds_record(w);
  const WindowRecord& r = w[p.peak];
  const StressState& s = r.stress;
  p.peak_ratio_ps = s.ratio_ps;
  p.peak_phi_ps_deg = deg(s.phi_ps);
  p.peak_displacement_mm = r.displacement * 1e3;
  p.peak_beta_deg = deg(s.beta);
  p.peak_ratio_ds = w[peak_ds].stress.ratio_ds;
  p.peak_phi_ds_deg = deg(w[peak_ds].stress.phi_ds);
  const double phi_crit = critical_from_mm ? mean_phi_ps_from(w, *critical_from_mm) : kNaN;
  p.critical_phi_ps_deg = deg(phi_crit);
  p.theta_C_deg = deg(0.5 * (s.phi_ps - s.beta));
  if (r.dilatancy) p.dilatancy = peak_dilatancy(*r.dilatancy, s, phi_crit);
  if (fabric && fabric_fitted(r.fabric)) p.fabric = peak_fabric(*r.fabric, s);
  return p;
}

}  // namespace shearbox
