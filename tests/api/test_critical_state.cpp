// A succeeded result always has a critical state (MODEL.md §6): a run too short for the
// criterion reports its end of test, for the boundary's φds and the window's φps alike.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "api/job_runner.hpp"
#include "support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {
double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// Mean of f(column value) over the records at or past from_mm.
template <class F>
double mean_from(const json& columns, const char* name, double from_mm, F f) {
  const json& u = columns["displacement_mm"];
  const json& v = columns[name];
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < u.size(); ++k)
    if (u[k].get<double>() >= from_mm) {
      sum += f(v[k].get<double>());
      ++n;
    }
  REQUIRE(n > 0);
  return sum / n;
}
}  // namespace

TEST_CASE("a run too short for the criterion reports its end of test, window included") {
  // 0.6 mm of travel: shorter than the criterion's 1 mm minimum window and than the 2 mm
  // fallback, so the whole run is the end-of-test window.
  json r = test::small_preset_d(0.6);
  r["analysis"]["window"] = true;
  const auto out = run_job(parse_job_spec(r), RunControl{});
  REQUIRE(out);
  const json& p = out->parameters;
  const json& columns = out->curves["columns"];
  CHECK(p["critical_state_reached"] == false);
  CHECK(p["critical_source"] == "end_of_test");
  CHECK(out->parameter_units.contains("critical_source"));
  REQUIRE(p["critical_from_mm"].is_number());
  CHECK(p["critical_from_mm"] == columns["displacement_mm"][0]);
  const double from = p["critical_from_mm"].get<double>();

  REQUIRE(p["critical_phi_ds_deg"].is_number());
  const double ratio = mean_from(columns, "stress_ratio", from, [](double x) { return x; });
  CHECK(p["critical_phi_ds_deg"].get<double>() == doctest::Approx(deg(std::atan(ratio))));
  CHECK(p["critical_stress_ratio"].get<double>() == doctest::Approx(ratio));

  // The window's critical φps over the same records; the flow rule uses it and says so.
  REQUIRE(p["window_critical_phi_ps_deg"].is_number());
  const double phi_ps = mean_from(columns, "window_ratio_ps", from, [](double x) {
    return deg(std::asin(std::clamp(x, -1.0, 1.0)));
  });
  CHECK(p["window_critical_phi_ps_deg"].get<double>() == doctest::Approx(phi_ps));
  CHECK(p["flow_rule_phi_crit_deg"] == p["window_critical_phi_ps_deg"]);
  CHECK(p["flow_rule_critical_source"] == "end_of_test");
}
