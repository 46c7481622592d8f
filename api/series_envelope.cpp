#include "api/series_envelope.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "analysis/envelope.hpp"

namespace shearbox {

using json = nlohmann::json;

namespace {

json or_null(const json& parameters, const char* name) {
  return parameters.is_object() && parameters.contains(name) ? parameters[name] : json(nullptr);
}

// One strength (peak or critical): the points and the fits, or null when a member lacks it.
json state_document(const std::vector<SeriesMember>& members, const char* phi_name, bool peak) {
  std::vector<EnvelopePoint> points;
  json list = json::array();
  for (const SeriesMember& m : members) {
    const json phi = or_null(m.parameters, phi_name);
    if (!phi.is_number()) return nullptr;
    const double tau = shear_strength_kPa(m.normal_stress_kPa, phi.get<double>());
    points.push_back({m.normal_stress_kPa, tau});
    json p = {{"job_id", m.job_id ? json(*m.job_id) : json(nullptr)},
              {"normal_stress_kPa", m.normal_stress_kPa},
              {"shear_stress_kPa", tau},
              {"phi_ds_deg", phi}};
    if (peak) {
      p["displacement_mm"] = or_null(m.parameters, "peak_displacement_mm");
      p["vertical_displacement_mm"] = or_null(m.parameters, "peak_vertical_displacement_mm");
    } else {
      p["from_displacement_mm"] = or_null(m.parameters, "critical_from_mm");
      p["critical_source"] = or_null(m.parameters, "critical_source");
    }
    list.push_back(p);
  }
  const EnvelopeFit f = fit_envelope(points);
  return {{"phi_deg", f.phi_deg},
          {"cohesion_kPa", f.cohesion_kPa},
          {"r2", f.r2},
          {"phi_se_deg", f.phi_se_deg},
          {"cohesion_se_kPa", f.cohesion_se_kPa},
          {"through_origin", {{"phi_deg", f.origin_phi_deg}}},
          {"points", list}};
}

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();  // ids and sources: no commas or quotes
  return v.dump();  // nlohmann writes doubles with the digits that read back to the same value
}

}  // namespace

double shear_strength_kPa(double normal_stress_kPa, double phi_ds_deg) {
  return normal_stress_kPa * std::tan(phi_ds_deg * std::numbers::pi / 180.0);
}

json envelope_document(const std::vector<SeriesMember>& members) {
  if (members.size() < kMinEnvelopePoints)
    throw EnvelopeError("an envelope needs at least " + std::to_string(kMinEnvelopePoints) +
                        " specimens, got " + std::to_string(members.size()));
  return {{"model",
           "tau = cohesion_kPa + normal_stress_kPa tan(phi_deg), least squares; "
           "each point's tau = normal_stress_kPa tan(phi_ds_deg)"},
          {"peak", state_document(members, "peak_phi_ds_deg", true)},
          {"critical", state_document(members, "critical_phi_ds_deg", false)},
          {"units",
           {{"phi_deg", "deg"},
            {"cohesion_kPa", "kPa"},
            {"r2", ""},
            {"phi_se_deg", "deg"},
            {"cohesion_se_kPa", "kPa"},
            {"normal_stress_kPa", "kPa"},
            {"shear_stress_kPa", "kPa"},
            {"phi_ds_deg", "deg"},
            {"displacement_mm", "mm"},
            {"vertical_displacement_mm", "mm"},
            {"from_displacement_mm", "mm"}}}};
}

std::string envelope_csv(const json& envelope) {
  static const char* kColumns[] = {
      "row",        "state",           "job_id",  "normal_stress_kPa", "shear_stress_kPa",
      "phi_ds_deg", "displacement_mm", "phi_deg", "cohesion_kPa",      "r2",
      "phi_se_deg", "cohesion_se_kPa"};
  std::ostringstream out;
  for (std::size_t k = 0; k < std::size(kColumns); ++k) out << (k ? "," : "") << kColumns[k];
  out << "\n";
  auto row = [&](const json& values) {
    for (std::size_t k = 0; k < std::size(kColumns); ++k)
      out << (k ? "," : "") << cell(values.value(kColumns[k], json(nullptr)));
    out << "\n";
  };
  for (const char* state : {"peak", "critical"}) {
    const json& s = envelope.at(state);
    if (s.is_null()) continue;
    for (const json& p : s["points"]) {
      json r = p;
      r["row"] = "point";
      r["state"] = state;
      // The displacement at which the strength was taken: at peak, or where the critical mean
      // begins.
      r["displacement_mm"] = p.contains("displacement_mm")
                                 ? p["displacement_mm"]
                                 : p.value("from_displacement_mm", json(nullptr));
      row(r);
    }
    json fit = s;
    fit["row"] = "fit";
    fit["state"] = state;
    row(fit);
    row({{"row", "through_origin"}, {"state", state}, {"phi_deg", s["through_origin"]["phi_deg"]}});
  }
  return out.str();
}

}  // namespace shearbox
