#include "api/ags4.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace shearbox {

using json = nlohmann::json;

namespace {

struct Heading {
  const char* name;
  const char* unit;
  const char* type;
};

// A group: its headings and rows of values (already formatted), one value per heading.
struct Group {
  const char* name;
  std::vector<Heading> headings;
  std::vector<std::vector<std::string>> rows;
};

// Rule: ASCII only, every field double-quoted, a quote inside a field doubled.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') {
      out += "\"\"";
    } else if (u >= 0x80 && u < 0xc0) {
      // a UTF-8 continuation byte: its character was replaced at its lead byte
    } else if (u < 0x20 || u > 0x7e) {
      out += u == '\n' || u == '\r' || u == '\t' ? ' ' : '?';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void write_row(std::string& out, const char* descriptor, const std::vector<std::string>& fields) {
  out += quoted(descriptor);
  for (const std::string& f : fields) {
    out += ',';  // appended apart: GCC 12 warns falsely on "," + std::string&& (-Wrestrict)
    out += quoted(f);
  }
  out += "\r\n";
}

void write_group(std::string& out, const Group& g) {
  if (!out.empty()) out += "\r\n";  // a blank line between groups
  write_row(out, "GROUP", {g.name});
  std::vector<std::string> names, units, types;
  for (const Heading& h : g.headings) {
    names.emplace_back(h.name);
    units.emplace_back(h.unit);
    types.emplace_back(h.type);
  }
  write_row(out, "HEADING", names);
  write_row(out, "UNIT", units);
  write_row(out, "TYPE", types);
  for (const std::vector<std::string>& r : g.rows) write_row(out, "DATA", r);
}

std::optional<double> number(const json& j, const char* name) {
  if (!j.is_object() || !j.contains(name) || !j[name].is_number()) return std::nullopt;
  return j[name].get<double>();
}

std::string formatted(std::optional<double> v, const char* type) {
  return v ? ags4_number(*v, type) : std::string();
}

// The key fields of the sample and specimen, shared by SAMP, SHBG and SHBT (dictionary order).
const std::vector<Heading> kSampleKeys = {{"LOCA_ID", "", "ID"},
                                          {"SAMP_TOP", "m", "2DP"},
                                          {"SAMP_REF", "", "X"},
                                          {"SAMP_TYPE", "", "PA"},
                                          {"SAMP_ID", "", "ID"}};
const std::vector<Heading> kSpecimenKeys = {{"SPEC_REF", "", "X"}, {"SPEC_DPTH", "m", "2DP"}};

constexpr const char* kLocation = "SIM";
constexpr const char* kSampleType = "SIM";
constexpr const char* kBoxType = "SMALL SBOX";
constexpr const char* kSimulated =
    "Simulated test (2D discrete element model, Wang, Dove & Gutierrez 2007), not a laboratory "
    "result";

std::vector<std::string> sample_key(const Ags4Export& d) {
  return {kLocation, ags4_number(0.0, "2DP"), "1", kSampleType, d.sample_id};
}

Group shbg(const Ags4Export& d) {
  std::vector<Heading> h = kSampleKeys;
  h.insert(h.end(), kSpecimenKeys.begin(), kSpecimenKeys.end());
  h.insert(h.end(), {{"SHBG_TYPE", "", "PA"},
                     {"SHBG_PCOH", "kPa", "1DP"},
                     {"SHBG_PHI", "deg", "1DP"},
                     {"SHBG_RCOH", "kPa", "1DP"},
                     {"SHBG_RPHI", "deg", "1DP"},
                     {"SHBG_REM", "", "X"},
                     {"SHBG_METH", "", "X"}});
  std::vector<std::string> row = sample_key(d);
  row.insert(row.end(), {"1", ags4_number(0.0, "2DP"), kBoxType});
  const json& peak = d.envelope.is_object() ? d.envelope["peak"] : json(nullptr);
  const json& crit = d.envelope.is_object() ? d.envelope["critical"] : json(nullptr);
  row.push_back(formatted(number(peak, "cohesion_kPa"), "1DP"));
  row.push_back(formatted(number(peak, "phi_deg"), "1DP"));
  row.push_back(formatted(number(crit, "cohesion_kPa"), "1DP"));
  row.push_back(formatted(number(crit, "phi_deg"), "1DP"));
  std::string rem = std::string(kSimulated) + ". ";
  if (d.envelope.is_object()) {
    rem +=
        "Peak and residual (critical state) c' and phi' from least squares of tau = c' + "
        "sigma_n tan phi' over the " +
        std::to_string(d.specimens.size()) + " specimens";
    if (const auto origin = number(peak.value("through_origin", json()), "phi_deg"))
      rem += "; through the origin peak phi' " + ags4_number(*origin, "1DP") + " deg";
    if (crit.is_object())
      if (const auto origin = number(crit.value("through_origin", json()), "phi_deg"))
        rem += ", residual phi' " + ags4_number(*origin, "1DP") + " deg";
  } else {
    rem += "One specimen: no envelope (c', phi' left empty); its phi_ds is in SHBT_REM";
  }
  row.push_back(rem);
  row.push_back("2D DEM direct shear simulation (" + d.producer + ")");
  return {"SHBG", h, {row}};
}

Group shbt(const Ags4Export& d) {
  std::vector<Heading> h = kSampleKeys;
  h.insert(h.end(), kSpecimenKeys.begin(), kSpecimenKeys.end());
  h.insert(h.end(), {{"SHBT_TESN", "", "X"},
                     {"SHBT_BDEN", "Mg/m3", "2DP"},
                     {"SHBT_NORM", "kPa", "0DP"},
                     {"SHBT_DISP", "mm/min", "2SF"},
                     {"SHBT_PEAK", "kPa", "1DP"},
                     {"SHBT_RES", "kPa", "1DP"},
                     {"SHBT_PDIS", "mm", "2DP"},
                     {"SHBT_RDIS", "mm", "2DP"},
                     {"SHBT_PDIN", "mm", "2DP"},
                     {"SHBT_RDIN", "mm", "2DP"},
                     {"SHBT_IVR", "", "3DP"},
                     {"SHBT_CRIT", "", "X"},
                     {"SHBT_REM", "", "X"}});
  Group g{"SHBT", h, {}};
  for (std::size_t k = 0; k < d.specimens.size(); ++k) {
    const SeriesMember& m = d.specimens[k].member;
    const json& p = m.parameters;
    const double sigma = m.normal_stress_kPa;
    auto tau = [&](const char* phi) -> std::optional<double> {
      const auto v = number(p, phi);
      if (!v) return std::nullopt;
      return shear_strength_kPa(sigma, *v);  // as the envelope's points
    };
    std::optional<double> bden;
    if (const auto n = number(p, "porosity"); n && d.particle_density_kg_m3 > 0.0)
      bden = d.particle_density_kg_m3 * (1.0 - *n) / 1000.0;
    std::vector<std::string> row = sample_key(d);
    row.insert(row.end(), {"1", ags4_number(0.0, "2DP"), std::to_string(k + 1)});
    row.push_back(formatted(bden, "2DP"));
    row.push_back(ags4_number(sigma, "0DP"));
    row.push_back(formatted(number(p, "shear_velocity_mm_per_min"), "2SF"));
    row.push_back(formatted(tau("peak_phi_ds_deg"), "1DP"));
    row.push_back(formatted(tau("critical_phi_ds_deg"), "1DP"));
    row.push_back(formatted(number(p, "peak_displacement_mm"), "2DP"));
    row.push_back(formatted(number(p, "critical_from_mm"), "2DP"));
    row.push_back(formatted(number(p, "peak_vertical_displacement_mm"), "2DP"));
    row.push_back(formatted(d.specimens[k].critical_vertical_displacement_mm, "2DP"));
    row.push_back(formatted(number(p, "void_ratio"), "3DP"));
    row.push_back(
        "Peak: largest stress ratio. Residual: critical-state mean from SHBT_RDIS to "
        "the end of travel" +
        std::string(p.value("critical_source", json()) == "end_of_test"
                        ? " (end of test: critical state not reached)"
                        : ""));
    std::string rem = std::string(kSimulated) + ". Stresses: sigma_n tan phi_ds";
    if (const auto phi = number(p, "peak_phi_ds_deg"))
      rem += "; peak phi_ds " + ags4_number(*phi, "1DP") + " deg";
    if (m.job_id) rem += "; job " + *m.job_id;
    rem += ". Density and void ratio of the 2D (areal) packing";
    row.push_back(rem);
    g.rows.push_back(row);
  }
  return g;
}

}  // namespace

std::string ags4_number(double value, const std::string& type) {
  int n = 0;
  if (type.size() == 3 && type[0] >= '0' && type[0] <= '9') n = type[0] - '0';
  if (type.size() != 3 || (type.substr(1) != "DP" && type.substr(1) != "SF") ||
      (type.substr(1) == "SF" && n < 1))
    throw std::invalid_argument("not a numeric AGS4 type: " + type);
  int decimals = n;
  if (type.substr(1) == "SF") {
    if (value == 0.0) {
      decimals = n - 1;
    } else {
      int exponent = static_cast<int>(std::floor(std::log10(std::fabs(value))));
      const double unit = std::pow(10.0, exponent - n + 1);
      value = std::round(value / unit) * unit;
      // Rounding can carry into the next power of ten (9.96 -> 10): count from the result.
      exponent = static_cast<int>(std::floor(std::log10(std::fabs(value))));
      decimals = std::max(0, n - 1 - exponent);
    }
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  std::string s = text;
  // "-0.0" is zero: a minus sign on a value that rounds to zero reads as a different number.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::optional<double> vertical_displacement_at(const json& curves, double displacement_mm) {
  if (!curves.is_object() || !curves.contains("columns")) return std::nullopt;
  const json& c = curves["columns"];
  if (!c.contains("displacement_mm") || !c.contains("vertical_displacement_mm"))
    return std::nullopt;
  const json& u = c["displacement_mm"];
  const json& v = c["vertical_displacement_mm"];
  for (std::size_t k = 0; k < u.size() && k < v.size(); ++k)
    if (u[k].is_number() && u[k].get<double>() >= displacement_mm - 1e-9 && v[k].is_number())
      return v[k].get<double>();
  return std::nullopt;
}

std::string write_ags4(const Ags4Export& d) {
  std::vector<Group> groups;
  groups.push_back({"PROJ",
                    {{"PROJ_ID", "", "ID"}, {"PROJ_NAME", "", "X"}, {"PROJ_MEMO", "", "X"}},
                    {{d.sample_id, d.label, kSimulated}}});
  groups.push_back({"TRAN",
                    {{"TRAN_ISNO", "", "X"},
                     {"TRAN_DATE", "yyyy-mm-dd", "DT"},
                     {"TRAN_PROD", "", "X"},
                     {"TRAN_STAT", "", "X"},
                     {"TRAN_DESC", "", "X"},
                     {"TRAN_AGS", "", "X"},
                     {"TRAN_RECV", "", "X"},
                     {"TRAN_DLIM", "", "X"},
                     {"TRAN_RCON", "", "X"}},
                    {{"1", d.date, d.producer, "FINAL", kSimulated, "4.1", "", "|", "+"}}});
  groups.push_back({"LOCA",
                    {{"LOCA_ID", "", "ID"}, {"LOCA_REM", "", "X"}},
                    {{kLocation, "No site: specimens generated by the simulation"}}});
  std::vector<Heading> samp = kSampleKeys;
  samp.push_back({"SAMP_REM", "", "X"});
  std::vector<std::string> samp_row = sample_key(d);
  samp_row.push_back(kSimulated);
  groups.push_back({"SAMP", samp, {samp_row}});
  groups.push_back(shbg(d));
  groups.push_back(shbt(d));
  groups.push_back({"ABBR",
                    {{"ABBR_HDNG", "", "X"}, {"ABBR_CODE", "", "X"}, {"ABBR_DESC", "", "X"}},
                    {{"SAMP_TYPE", kSampleType, "Simulated specimen (2D discrete element model)"},
                     {"SHBG_TYPE", kBoxType, "Small shearbox"}}});
  groups.push_back({"TYPE",
                    {{"TYPE_TYPE", "", "X"}, {"TYPE_DESC", "", "X"}},
                    {{"0DP", "Value; 0 decimal places"},
                     {"1DP", "Value; 1 decimal place"},
                     {"2DP", "Value; 2 decimal places"},
                     {"3DP", "Value; 3 decimal places"},
                     {"2SF", "Value; 2 significant figures"},
                     {"DT", "Date time in international format"},
                     {"ID", "Unique identifier"},
                     {"PA", "Text listed in ABBR Group"},
                     {"X", "Text"}}});
  groups.push_back({"UNIT",
                    {{"UNIT_UNIT", "", "X"}, {"UNIT_DESC", "", "X"}},
                    {{"deg", "degrees"},
                     {"kPa", "kilopascals"},
                     {"m", "metres"},
                     {"Mg/m3", "megagrams per cubic metre"},
                     {"mm", "millimetres"},
                     {"mm/min", "millimetres per minute"},
                     {"yyyy-mm-dd", "year month day"}}});
  std::string out;
  for (const Group& g : groups) write_group(out, g);
  return out;
}

}  // namespace shearbox
