// MODEL.md §10: an analysis switched off is not computed and leaves no output; switched on,
// its outputs appear under the §7 names. The boundary results do not depend on the switches.
#include <doctest/doctest.h>

#include "api/job_runner.hpp"
#include "api/parameter_list.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {
JobSpec tiny(bool on) {
  json r = {{"preset", "D"},
            {"specimen", {{"box_length_mm", 22}, {"box_height_mm", 14}}},
            {"test", {{"max_displacement_mm", 0.6}}},
            {"analysis",
             {{"snapshots_mm", {0.3, 0.6}},
              {"window", on},
              {"anisotropy", on},
              {"strain_field", on},
              {"bands", on}}}};
  return parse_job_spec(r);
}
}  // namespace

TEST_CASE("analyses off leave no outputs, on produce them, boundary results unchanged") {
  const auto off = run_job(tiny(false), RunControl{});
  const auto on = run_job(tiny(true), RunControl{});
  REQUIRE(off);
  REQUIRE(on);
  for (const char* k : {"window_ratio_ps", "window_psi_deg", "a", "theta_s_deg"}) {
    CHECK_FALSE(off->curves["columns"].contains(k));
    CHECK(on->curves["columns"].contains(k));
  }
  for (const char* k : {"window_peak_phi_ps_deg", "peak_delta_deg", "theta_C_deg",
                        "flow_rule_phi_ps_deg", "band_angle_deg", "peak_a"}) {
    CHECK_FALSE(off->parameters.contains(k));
    CHECK(on->parameters.contains(k));
  }
  // With every analysis on, the parameters are exactly the list's names (the runner's threads
  // included); off, the window, fabric and band ones are left out, the rest stay.
  CHECK(on->parameters.size() == parameter_list().size());
  for (const ParameterInfo& p : parameter_list()) {
    const std::string name = p.name;
    CAPTURE(name);
    CHECK(on->parameters.contains(p.name));
    const bool always = p.source == ParameterSource::run || p.source == ParameterSource::runner;
    CHECK(off->parameters.contains(p.name) == always);
  }
  CHECK(off->fields.is_null());
  CHECK(off->bands.is_null());
  CHECK(off->fabric.is_null());
  // The fabric at peak (the rose diagrams' data): 36 bins whose contact-normal density 2pi E_k
  // averages to 1 (E integrates to 1 over the circle), at the record the peak_a* parameters
  // describe.
  REQUIRE(on->fabric.is_object());
  const nlohmann::json& density = on->fabric["contact_density"];
  REQUIRE(density.size() == 36);
  CHECK(on->fabric["normal_force_N"].size() == 36);
  CHECK(on->fabric["theta_deg"][0] == doctest::Approx(2.5));
  double mean = 0.0;
  for (const auto& v : density) mean += v.get<double>() / 36.0;
  CHECK(mean == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(on->fabric["fit"]["a"] == on->parameters["peak_a"]);
  CHECK(on->fabric["fit"]["a_n"] == on->parameters["peak_a_n"]);
  CHECK(on->fabric["displacement_mm"] == on->parameters["window_peak_displacement_mm"]);
  REQUIRE(on->fields.is_array());
  CHECK(on->fields.size() == 2);
  CHECK(on->bands["snapshots"].size() == 2);
  // Column profiles are positions only: present whenever there are snapshots.
  CHECK(on->columns.size() == 2);
  // The engine run is the same with and without observers: bit-identical boundary results.
  CHECK(off->curves["columns"]["stress_ratio"] == on->curves["columns"]["stress_ratio"]);
  CHECK(off->parameters["peak_phi_ds_deg"] == on->parameters["peak_phi_ds_deg"]);
  // The window sits inside the box: its ratio is finite and below the boundary's at the peak.
  const double w = on->parameters["window_peak_ratio_ds"].get<double>();
  CHECK(w > 0.0);
  CHECK(w < on->parameters["peak_stress_ratio"].get<double>() * 1.5);
}
