// Relative density (analysis/relative_density.hpp) and the preparation to a requested density
// (docs/SCENE.md "Preparation to a density"): the definition, the reached target, the typed
// refusal of one out of reach, and the spec's rules.
#include <doctest/doctest.h>

#include <cmath>

#include "analysis/relative_density.hpp"
#include "api/job_runner.hpp"
#include "support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {
json small_d(const json& specimen, double sigma_kPa = 100.0) {
  json r = test::small_preset_d(0.1);
  for (const auto& [name, value] : specimen.items()) r["specimen"][name] = value;
  r["test"]["normal_stress_kPa"] = sigma_kPa;
  r["analysis"] = {
      {"window", false}, {"anisotropy", false}, {"strain_field", false}, {"bands", false}};
  return r;
}
}  // namespace

TEST_CASE("relative density: 100 % at e_min, 0 % at e_max, linear in e, and its inverse") {
  const DensityLimits l{3.0, 0.12, 0.26};
  CHECK(relative_density_percent(0.12, l) == doctest::Approx(100.0));
  CHECK(relative_density_percent(0.26, l) == doctest::Approx(0.0));
  CHECK(relative_density_percent(0.19, l) == doctest::Approx(50.0));
  CHECK(relative_density_percent(0.10, l) > 100.0);  // denser than the densest preparation
  CHECK(void_ratio_for(relative_density_percent(0.1734, l), l) == doctest::Approx(0.1734));
}

TEST_CASE("the measured limits: ascending ratios, e_max above e_min, interpolated between") {
  const auto& t = measured_density_limits();
  REQUIRE(t.size() >= 2);
  for (std::size_t k = 0; k < t.size(); ++k) {
    CHECK(t[k].e_min > 0.0);
    CHECK(t[k].e_max > t[k].e_min + 0.05);  // a real range, not a placeholder
    if (k > 0) CHECK(t[k].dmax_over_dmin > t[k - 1].dmax_over_dmin);
  }
  const DensityLimits a = t[0], b = t[1];
  const DensityLimits mid = density_limits(0.5 * (a.dmax_over_dmin + b.dmax_over_dmin));
  CHECK(mid.e_min == doctest::Approx(0.5 * (a.e_min + b.e_min)));
  CHECK(mid.e_max == doctest::Approx(0.5 * (a.e_max + b.e_max)));
  CHECK(density_limits(1.0).e_min == a.e_min);         // below the table: its first row
  CHECK(density_limits(5.0).e_max == t.back().e_max);  // above: its last
}

TEST_CASE(
    "the spec: relative_density in range, not with the frictions it sets, and stored it parses to "
    "itself") {
  CHECK(parse_job_spec(small_d({{"relative_density", 70}})).specimen.relative_density == 70.0);
  CHECK_FALSE(parse_job_spec(small_d({})).specimen.relative_density);
  for (const json& bad :
       {small_d({{"relative_density", 160}}), small_d({{"relative_density", "dense"}})}) {
    try {
      parse_job_spec(bad);
      FAIL("accepted " << bad.dump());
    } catch (const SpecError& e) {
      CHECK(e.errors().at(0).pointer == "/specimen/relative_density");
    }
  }
  try {
    parse_job_spec(small_d({{"relative_density", 70}, {"consolidation_friction", 0.3}}));
    FAIL("accepted a density with a friction");
  } catch (const SpecError& e) {
    CHECK(e.errors().at(0).pointer == "/specimen/consolidation_friction");
  }
  // A normalised spec parses again to itself (the server stores to_json and parses it when the
  // job runs; the idempotency rule compares them), frictions and all.
  const JobSpec once = parse_job_spec(small_d({{"relative_density", 70}}));
  const JobSpec twice = parse_stored_job_spec(to_json(once));
  CHECK(to_json(twice) == to_json(once));
  CHECK(twice.specimen.relative_density == 70.0);
  // The target, the tolerance and the search's start reach the engine.
  const DirectShearSetup d = to_setup(parse_job_spec(small_d({{"relative_density", 70}})));
  const DensityLimits l = density_limits(3.0);
  CHECK(d.target_void_ratio == doctest::Approx(void_ratio_for(70.0, l)));
  CHECK(d.target_void_ratio_tolerance == doctest::Approx(0.03 * (l.e_max - l.e_min)));
}

TEST_CASE("a requested relative density is prepared within 3 points") {
  for (double target : {40.0, 85.0}) {
    const JobSpec spec = parse_job_spec(small_d({{"relative_density", target}}));
    const auto out = run_job(spec, {});
    REQUIRE(out);
    const json& p = out->parameters;
    CAPTURE(target);
    CAPTURE(p["preparation_tries"]);
    CHECK(std::abs(p["relative_density"].get<double>() - target) <= 3.0);
    CHECK(p["preparation_tries"].get<int>() >= 1);
    // The frictions that made it, in the engine's one knob: growth friction only past 1.
    const double g = p["preparation_growth_friction"], c = p["preparation_consolidation_friction"];
    CHECK((g == 0.0 || c == 1.0));
  }
}

TEST_CASE("a relative density out of reach fails typed, naming the field") {
  // 150 % at 15 kPa: denser than the frictionless preparation gets at that stress.
  const JobSpec spec = parse_job_spec(small_d({{"relative_density", 150}}, 15.0));
  try {
    run_job(spec, {});
    FAIL("prepared an unreachable density");
  } catch (const JobFailed& e) {
    const json& p = e.problem();
    CHECK(p["type"] == "/problems/preparation-out-of-reach");
    CHECK(p["status"] == 422);
    CHECK(p["errors"][0]["pointer"] == "/specimen/relative_density");
    REQUIRE(p["densest_relative_density"].is_number());
    CHECK(p["densest_relative_density"].get<double>() < 147.0);
  }
}
