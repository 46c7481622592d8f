// The envelope document of a series (GET /v1/series/{id}/envelope, `shearbox series`'s
// envelope.json and envelope.csv) from the parameters of its succeeded jobs: for peak and for
// critical state, each specimen's point (sigma_n, tau) and the fits of analysis/envelope.hpp.
//
// [choice] A point's tau is sigma_n tan(phi_ds) with sigma_n the applied normal stress (the
// spec's) and phi_ds the job's peak_phi_ds_deg or critical_phi_ds_deg: the way the laboratory
// envelope of docs/CALIBRATION.md is built from its reported phi_ds, so the two are fitted the
// same way; it also leaves out the servo's small error in sigma_n and the nominal-or-corrected
// area question (the stress ratio has the area in both terms). docs/ANALYSIS.md says more.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shearbox {

// A specimen's strength as the envelope takes it: sigma_n tan(phi_ds).
double shear_strength_kPa(double normal_stress_kPa, double phi_ds_deg);

// One specimen of a series as its results give it.
struct SeriesMember {
  std::optional<std::string> job_id;  // the service's job; none on the command line
  double normal_stress_kPa;           // the applied (spec) normal stress
  nlohmann::json parameters;          // the job's parameters (MODEL.md §9 names)
};

// {"peak": {...}, "critical": {...} or null, "units": {...}}; each state has phi_deg,
// cohesion_kPa, r2, phi_se_deg, cohesion_se_kPa, through_origin {phi_deg} and points.
// "critical" is null when a job has no critical value. Throws EnvelopeError (fewer than three
// members, a stress given twice).
nlohmann::json envelope_document(const std::vector<SeriesMember>& members);

// The same as CSV, one table: a `row` column says what each row holds (point, fit or
// through_origin) and `state` which strength (peak or critical); cells that do not apply to a
// row are empty. Numbers are written so that they read back to the same double.
std::string envelope_csv(const nlohmann::json& envelope);

}  // namespace shearbox
