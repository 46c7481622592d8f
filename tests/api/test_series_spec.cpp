// The series request (api/series_spec.hpp) and its envelope document (api/series_envelope.hpp).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "analysis/envelope.hpp"
#include "api/series_envelope.hpp"
#include "api/series_spec.hpp"
#include "support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {

json request(json stresses) {
  json r = test::small_preset_d();
  r["normal_stresses_kPa"] = std::move(stresses);
  return r;
}

std::vector<std::string> pointers(const json& req) {
  try {
    parse_series_spec(req);
  } catch (const SpecError& e) {
    std::vector<std::string> out;
    for (const FieldError& f : e.errors()) out.push_back(f.pointer);
    return out;
  }
  return {};
}

bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

TEST_CASE("series spec: one job per stress, ascending, the same spec otherwise") {
  const SeriesSpec s = parse_series_spec(request({500, 100, 300}));
  REQUIRE(s.jobs.size() == 3);
  CHECK(s.normal_stresses_kPa == std::vector<double>{100, 300, 500});
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(s.jobs[k].test.normal_stress_kPa == s.normal_stresses_kPa[k]);
    json a = to_json(s.jobs[k]), b = to_json(s.jobs[0]);
    a["test"].erase("normal_stress_kPa");
    b["test"].erase("normal_stress_kPa");
    CHECK(a == b);
  }
  CHECK(s.preset == "D");
  CHECK(s.label == "preset D");
  // The normalised request is the same whatever order the stresses came in.
  CHECK(to_json(s) == to_json(parse_series_spec(request({100, 300, 500}))));
  CHECK_FALSE(to_json(s)["test"].contains("normal_stress_kPa"));
  json labelled = request({100, 200, 400});
  labelled["label"] = "glass beads";
  CHECK(parse_series_spec(labelled).label == "glass beads");
}

TEST_CASE("series spec: too few or many stresses, a repeat, a bad stress are refused by field") {
  CHECK(has(pointers(request({100, 300})), "/normal_stresses_kPa"));
  CHECK(has(pointers(request({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11})), "/normal_stresses_kPa"));
  CHECK(has(pointers(request("100,300,500")), "/normal_stresses_kPa"));
  CHECK(has(pointers(request({100, 300, 100})), "/normal_stresses_kPa/2"));
  CHECK(has(pointers(request({100, "300", 500})), "/normal_stresses_kPa/1"));
  // Out of the job's range (1-10000 kPa): the error names the entry, not test.normal_stress_kPa.
  const auto range = pointers(request({100, 0, 500}));
  CHECK(has(range, "/normal_stresses_kPa/1"));
  CHECK_FALSE(has(range, "/test/normal_stress_kPa"));
  json without = request({100, 200, 300});
  without.erase("normal_stresses_kPa");
  CHECK(has(pointers(without), "/normal_stresses_kPa"));
  json both = request({100, 200, 300});
  both["test"] = {{"normal_stress_kPa", 100}};
  CHECK(has(pointers(both), "/test/normal_stress_kPa"));
  json unknown = request({100, 200, 300});
  unknown["colour"] = "red";
  CHECK(has(pointers(unknown), "/colour"));
  CHECK(has(pointers(json::array()), ""));
}

TEST_CASE("series envelope: the points are sigma_n tan(phi_ds) and the fits those of analysis") {
  const std::vector<SeriesMember> members = {{"a",
                                              100,
                                              {{"peak_phi_ds_deg", 35.6},
                                               {"peak_displacement_mm", 2.0},
                                               {"critical_phi_ds_deg", 21.8},
                                               {"critical_from_mm", 6.0}}},
                                             {"b",
                                              300,
                                              {{"peak_phi_ds_deg", 32.2},
                                               {"peak_displacement_mm", 3.0},
                                               {"critical_phi_ds_deg", 23.3},
                                               {"critical_from_mm", 6.5}}},
                                             {"c",
                                              500,
                                              {{"peak_phi_ds_deg", 30.1},
                                               {"peak_displacement_mm", 4.0},
                                               {"critical_phi_ds_deg", 21.3},
                                               {"critical_from_mm", 7.0}}}};
  const json e = envelope_document(members);
  std::vector<EnvelopePoint> peak;
  for (const SeriesMember& m : members)
    peak.push_back({m.normal_stress_kPa,
                    m.normal_stress_kPa * std::tan(m.parameters["peak_phi_ds_deg"].get<double>() *
                                                   std::numbers::pi / 180.0)});
  const EnvelopeFit f = fit_envelope(peak);
  CHECK(e["peak"]["phi_deg"].get<double>() == f.phi_deg);
  CHECK(e["peak"]["cohesion_kPa"].get<double>() == f.cohesion_kPa);
  CHECK(e["peak"]["through_origin"]["phi_deg"].get<double>() == f.origin_phi_deg);
  CHECK(e["peak"]["points"][1]["shear_stress_kPa"].get<double>() == peak[1].shear_stress_kPa);
  CHECK(e["peak"]["points"][1]["job_id"] == "b");
  CHECK(e["peak"]["points"][2]["displacement_mm"] == 4.0);
  CHECK(e["critical"]["points"][0]["from_displacement_mm"] == 6.0);
  // The CSV holds the same numbers, to the last digit.
  std::istringstream csv(envelope_csv(e));
  std::string line;
  std::getline(csv, line);
  CHECK(line.rfind("row,state,job_id,normal_stress_kPa,shear_stress_kPa", 0) == 0);
  int fits = 0;
  while (std::getline(csv, line)) {
    if (line.rfind("fit,peak,", 0) != 0) continue;
    ++fits;
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    REQUIRE(cells.size() >= 9);
    CHECK(std::stod(cells[7]) == f.phi_deg);
    CHECK(std::stod(cells[8]) == f.cohesion_kPa);
  }
  CHECK(fits == 1);
  // A job without a critical value leaves the critical envelope out, not the peak one.
  std::vector<SeriesMember> partial = members;
  partial[1].parameters["critical_phi_ds_deg"] = nullptr;
  const json p = envelope_document(partial);
  CHECK(p["critical"].is_null());
  CHECK(p["peak"]["phi_deg"].get<double>() == f.phi_deg);
  CHECK_THROWS_AS(envelope_document({members[0], members[1]}), EnvelopeError);
}
