// The AGS4 export (api/ags4.hpp) against the format's rules: quoted fields and CR LF, a blank
// line between groups, as many fields in every row as in its HEADING, a UNIT and a TYPE for
// every heading, every type and unit listed, every abbreviation in ABBR, numbers with the
// declared decimals; and a round trip: the numbers read back are the envelope's.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <regex>
#include <set>

#include "api/ags4.hpp"
#include "api/series_envelope.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {

// One parsed row: its descriptor (GROUP, HEADING, UNIT, TYPE, DATA) and the fields after it.
struct Row {
  std::string descriptor;
  std::vector<std::string> fields;
};

// Parses one line by the quoting rule; fails the test on anything else.
Row parse_line(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t k = 0;
  while (k < line.size()) {
    REQUIRE_MESSAGE(line[k] == '"', "a field does not start with a quote: ", line);
    std::string cell;
    for (++k;; ++k) {
      REQUIRE_MESSAGE(k < line.size(), "an unterminated field: ", line);
      if (line[k] == '"') {
        if (k + 1 < line.size() && line[k + 1] == '"') {
          cell += '"';
          ++k;
          continue;
        }
        break;
      }
      cell += line[k];
    }
    cells.push_back(cell);
    ++k;
    if (k < line.size()) {
      REQUIRE_MESSAGE(line[k] == ',', "fields not separated by a comma: ", line);
      ++k;
    }
  }
  REQUIRE(!cells.empty());
  return {cells[0], {cells.begin() + 1, cells.end()}};
}

struct Group {
  std::vector<std::string> headings, units, types;
  std::vector<std::map<std::string, std::string>> data;
};

// The file's groups by name, checking the structural rules on the way.
std::map<std::string, Group> parse(const std::string& text) {
  REQUIRE(text.size() >= 2);
  CHECK(text.substr(text.size() - 2) == "\r\n");
  for (const char c : text) CHECK((static_cast<unsigned char>(c) < 0x80));
  std::map<std::string, Group> groups;
  std::string name;
  std::size_t start = 0;
  bool blank_before = true;
  while (start < text.size()) {
    const std::size_t end = text.find("\r\n", start);
    REQUIRE_MESSAGE(end != std::string::npos, "a line does not end in CR LF");
    const std::string line = text.substr(start, end - start);
    start = end + 2;
    CHECK(line.find('\n') == std::string::npos);
    if (line.empty()) {
      blank_before = true;
      continue;
    }
    const Row row = parse_line(line);
    Group* g = name.empty() ? nullptr : &groups[name];
    if (row.descriptor == "GROUP") {
      CHECK_MESSAGE(blank_before, "no blank line before GROUP ", row.fields.at(0));
      REQUIRE(row.fields.size() == 1);
      name = row.fields[0];
      CHECK(std::regex_match(name, std::regex("[A-Z0-9]{4}")));
      CHECK_MESSAGE(!groups.count(name), "group twice: ", name);
      groups[name];
    } else {
      REQUIRE(g != nullptr);
      if (row.descriptor == "HEADING") {
        g->headings = row.fields;
      } else if (row.descriptor == "UNIT") {
        g->units = row.fields;
      } else if (row.descriptor == "TYPE") {
        g->types = row.fields;
      } else {
        REQUIRE(row.descriptor == "DATA");
        REQUIRE_MESSAGE(row.fields.size() == g->headings.size(), name, ": ", line);
        std::map<std::string, std::string> values;
        for (std::size_t k = 0; k < row.fields.size(); ++k) values[g->headings[k]] = row.fields[k];
        g->data.push_back(values);
      }
    }
    blank_before = false;
  }
  for (const auto& [n, g] : groups) {
    CAPTURE(n);
    CHECK(!g.headings.empty());
    CHECK(g.units.size() == g.headings.size());
    CHECK(g.types.size() == g.headings.size());
    for (const std::string& h : g.headings)
      CHECK(std::regex_match(h, std::regex("[A-Z0-9]{4}_[A-Z0-9]{1,4}")));
  }
  return groups;
}

// Whether a value is written as its type declares (empty is allowed: no value).
bool fits_type(const std::string& v, const std::string& type) {
  if (v.empty()) return true;
  std::smatch m;
  if (std::regex_match(type, m, std::regex("([0-9])DP"))) {
    const int n = std::stoi(m[1]);
    return std::regex_match(
        v, std::regex(n == 0 ? "-?[0-9]+" : "-?[0-9]+\\.[0-9]{" + std::to_string(n) + "}"));
  }
  if (std::regex_match(type, m, std::regex("([0-9])SF")))
    return ags4_number(std::stod(v), type) == v;  // rounding it again changes nothing
  if (type == "DT") return std::regex_match(v, std::regex("[0-9]{4}-[0-9]{2}-[0-9]{2}"));
  return type == "X" || type == "ID" || type == "PA";
}

std::vector<SeriesMember> members() {
  std::vector<SeriesMember> out;
  const double stress[] = {100, 300, 500}, peak[] = {34.93, 30.89, 30.01},
               crit[] = {21.23, 24.26, 22.24};
  for (int k = 0; k < 3; ++k)
    out.push_back({"job" + std::to_string(k),
                   stress[k],
                   {{"peak_phi_ds_deg", peak[k]},
                    {"peak_displacement_mm", 2.65 + k},
                    {"peak_vertical_displacement_mm", 0.4 - 0.1 * k},
                    {"critical_phi_ds_deg", crit[k]},
                    {"critical_from_mm", 6.0},
                    {"critical_source", "end_of_test"},
                    {"porosity", 0.16},
                    {"void_ratio", 0.19},
                    {"shear_velocity_mm_per_min", 1234.5}}});
  return out;
}

Ags4Export series_export() {
  Ags4Export d;
  d.sample_id = "0123456789abcdef";
  d.label = "glass \"beads\" \xc2\xb0";  // a quote to double and a non-ASCII byte to replace
  d.date = "2026-01-31";
  d.producer = "shearbox test";
  d.particle_density_kg_m3 = 2650;
  for (const SeriesMember& m : members()) d.specimens.push_back({m, 0.25});
  d.envelope = envelope_document(members());
  return d;
}

}  // namespace

TEST_CASE("AGS4: the series file follows the structural rules of the format") {
  const std::string text = write_ags4(series_export());
  const auto groups = parse(text);
  for (const char* g : {"PROJ", "TRAN", "UNIT", "TYPE", "ABBR", "LOCA", "SAMP", "SHBG", "SHBT"})
    CHECK_MESSAGE(groups.count(g), g);
  std::set<std::string> types, units, abbreviations;
  for (const auto& row : groups.at("TYPE").data) types.insert(row.at("TYPE_TYPE"));
  for (const auto& row : groups.at("UNIT").data) units.insert(row.at("UNIT_UNIT"));
  for (const auto& row : groups.at("ABBR").data)
    abbreviations.insert(row.at("ABBR_HDNG") + "/" + row.at("ABBR_CODE"));
  for (const auto& [name, g] : groups) {
    CAPTURE(name);
    for (std::size_t k = 0; k < g.headings.size(); ++k) {
      CAPTURE(g.headings[k]);
      CHECK(types.count(g.types[k]));
      if (!g.units[k].empty()) CHECK(units.count(g.units[k]));
      for (const auto& row : g.data) {
        const std::string& v = row.at(g.headings[k]);
        CHECK_MESSAGE(fits_type(v, g.types[k]), v, " is not ", g.types[k]);
        if (g.types[k] == "PA" && !v.empty()) CHECK(abbreviations.count(g.headings[k] + "/" + v));
      }
    }
  }
  CHECK(groups.at("PROJ").data.at(0).at("PROJ_NAME") == "glass \"beads\" ?");
  CHECK(groups.at("SHBT").data.size() == 3);
  CHECK(groups.at("SHBG").data.at(0).at("SHBG_REM").find("Simulated") != std::string::npos);
}

TEST_CASE("AGS4: a round trip gives back the envelope's numbers to the declared decimals") {
  const Ags4Export d = series_export();
  const auto groups = parse(write_ags4(d));
  const auto& g = groups.at("SHBG").data.at(0);
  const json& e = d.envelope;
  CHECK(std::fabs(std::stod(g.at("SHBG_PHI")) - e["peak"]["phi_deg"].get<double>()) <= 0.05);
  CHECK(std::fabs(std::stod(g.at("SHBG_PCOH")) - e["peak"]["cohesion_kPa"].get<double>()) <= 0.05);
  CHECK(std::fabs(std::stod(g.at("SHBG_RPHI")) - e["critical"]["phi_deg"].get<double>()) <= 0.05);
  CHECK(std::fabs(std::stod(g.at("SHBG_RCOH")) - e["critical"]["cohesion_kPa"].get<double>()) <=
        0.05);
  const auto& rows = groups.at("SHBT").data;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    CAPTURE(k);
    const json& peak = e["peak"]["points"][k];
    const json& crit = e["critical"]["points"][k];
    CHECK(std::stod(rows[k].at("SHBT_NORM")) == peak["normal_stress_kPa"].get<double>());
    CHECK(std::fabs(std::stod(rows[k].at("SHBT_PEAK")) - peak["shear_stress_kPa"].get<double>()) <=
          0.05);
    CHECK(std::fabs(std::stod(rows[k].at("SHBT_RES")) - crit["shear_stress_kPa"].get<double>()) <=
          0.05);
    CHECK(std::fabs(std::stod(rows[k].at("SHBT_PDIS")) - peak["displacement_mm"].get<double>()) <=
          0.005);
    CHECK(rows[k].at("SHBT_TESN") == std::to_string(k + 1));
    CHECK(rows[k].at("SHBT_DISP") == "1200");  // 1234.5 mm/min to two significant figures
    CHECK(rows[k].at("SHBT_BDEN") == "2.23");  // 2.650 (1 - 0.16) Mg/m3
  }
}

TEST_CASE("AGS4: one job has no envelope: c' and phi' are empty and the remark says why") {
  Ags4Export d = series_export();
  d.envelope = nullptr;
  d.specimens.resize(1);
  const auto groups = parse(write_ags4(d));
  const auto& g = groups.at("SHBG").data.at(0);
  CHECK(g.at("SHBG_PHI").empty());
  CHECK(g.at("SHBG_PCOH").empty());
  CHECK(g.at("SHBG_REM").find("no envelope") != std::string::npos);
  CHECK(groups.at("SHBT").data.size() == 1);
}

TEST_CASE("AGS4: numbers in nDP and nSF") {
  CHECK(ags4_number(28.7006, "1DP") == "28.7");
  CHECK(ags4_number(-0.04, "1DP") == "0.0");
  CHECK(ags4_number(-12.36, "1DP") == "-12.4");
  CHECK(ags4_number(499.6, "0DP") == "500");
  CHECK(ags4_number(0.001234, "2SF") == "0.0012");
  CHECK(ags4_number(98765, "2SF") == "99000");
  CHECK(ags4_number(9.96, "2SF") == "10");
  CHECK_THROWS_AS(ags4_number(1.0, "X"), std::invalid_argument);
}
