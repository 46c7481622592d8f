// The direct shear scene on a small box (22 x 14 mm, ~600 disks) so the suite stays quick:
// servo, force balance, containment, consolidation, reproducibility, curves vs parameters.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "api/job_spec.hpp"
#include "api/result_json.hpp"
#include "engine/direct_shear.hpp"
#include "support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {

JobSpec small_spec(double max_displacement_mm, double consolidation_friction = 0.0,
                   double seed = 1) {
  json r = test::small_preset_d(max_displacement_mm);
  r["seed"] = seed;
  r["specimen"]["consolidation_friction"] = consolidation_friction;
  r["analysis"]["snapshots_mm"] = {std::min(0.5, max_displacement_mm), max_displacement_mm};
  return parse_job_spec(r);
}

struct Run {
  JobSpec spec;
  DirectShearResult result;
  JobResult analysed;
};

// One 2 mm test shared by the cases that only read it.
const Run& shared_run() {
  static const Run run = [] {
    Run r;
    r.spec = small_spec(2.0);
    r.result = *run_direct_shear(to_setup(r.spec), RunControl{});
    r.analysed = analyse(r.spec, r.result);
    return r;
  }();
  return run;
}

}  // namespace

TEST_CASE("consolidation reaches the equilibrium criterion") {
  const SpecimenState& s = shared_run().result.specimen;
  CHECK(std::abs(s.normal_stress / 100e3 - 1.0) <= 0.01);
  CHECK(s.unbalanced_ratio <= 1e-3);
  CHECK(s.particle_count > 500);
  CHECK(s.porosity > 0.0);
  CHECK(s.porosity < 0.3);
  CHECK(s.void_ratio == doctest::Approx(s.porosity / (1.0 - s.porosity)));
  CHECK(s.coordination_number > 3.0);
}

TEST_CASE("the servo holds the normal stress within 2 % during shearing after 0.2 mm") {
  int checked = 0;
  for (const BoundaryPoint& p : shared_run().analysed.curves) {
    if (p.displacement_mm < 0.2) continue;
    CAPTURE(p.displacement_mm);
    CHECK(std::abs(p.normal_stress_kPa / 100.0 - 1.0) <= 0.02);
    ++checked;
  }
  CHECK(checked >= 35);
}

TEST_CASE("forces on the upper and lower box balance; the mismatch is small at I = 1e-3") {
  const JobResult& a = shared_run().analysed;
  double diff = 0.0, upper = 0.0;
  for (const BoundaryPoint& p : a.curves) {
    diff += std::abs(p.stress_ratio - p.stress_ratio_lower) * p.normal_force_N;
    upper += std::abs(p.shear_force_N);
  }
  CHECK(diff / upper == doctest::Approx(a.boundary.quasi_static_mismatch).epsilon(1e-9));
  CHECK(a.boundary.quasi_static_mismatch < 0.05);
  CHECK(a.parameters["inertial_number"].get<double>() == doctest::Approx(1e-3).scale(0.0));
}

TEST_CASE("no particle leaves the box or passes the gap between the halves") {
  const Run& run = shared_run();
  const double L = 0.022, half = 0.007, top = 0.014;
  REQUIRE(run.result.snapshots.size() == 2);
  for (const ShearSnapshot& s : run.result.snapshots) {
    CAPTURE(s.displacement);
    const double u = s.displacement;
    int outside = 0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const bool in_upper = s.y[i] >= 0.0 && s.y[i] <= top && s.x[i] >= 0.0 && s.x[i] <= L;
      const bool in_lower = s.y[i] <= 0.0 && s.y[i] >= -half && s.x[i] >= u && s.x[i] <= L + u;
      if (!in_upper && !in_lower) ++outside;
    }
    CHECK(outside == 0);
  }
}

TEST_CASE("the curves are consistent with the parameters") {
  const JobResult& a = shared_run().analysed;
  const auto& c = a.curves;
  const auto peak = std::max_element(c.begin(), c.end(), [](const auto& x, const auto& y) {
    return x.stress_ratio < y.stress_ratio;
  });
  const json& p = a.parameters;
  CHECK(p["peak_stress_ratio"].get<double>() == peak->stress_ratio);
  CHECK(p["peak_displacement_mm"].get<double>() == peak->displacement_mm);
  CHECK(p["peak_phi_ds_deg"].get<double>() ==
        doctest::Approx(std::atan(peak->stress_ratio) * 180.0 / M_PI));
  CHECK(p["peak_shear_stress_kPa"].get<double>() == peak->shear_stress_kPa);
  CHECK(c.back().displacement_mm == doctest::Approx(2.0).epsilon(0.01));
  // Dense specimen: it dilates up to the peak.
  CHECK(p["peak_psi_deg"].get<double>() > 0.0);
  CHECK(peak->vertical_displacement_mm > c.front().vertical_displacement_mm);
  // A critical state in every result: the criterion's window, or the end of the test.
  REQUIRE(p["critical_phi_ds_deg"].is_number());
  CHECK(p["critical_phi_ds_deg"].get<double>() <= p["peak_phi_ds_deg"].get<double>());
  REQUIRE(p["critical_from_mm"].is_number());
  CHECK(p["critical_source"] ==
        (p["critical_state_reached"].get<bool>() ? "critical_state" : "end_of_test"));
  // Records every 0.05 mm.
  for (std::size_t k = 2; k < c.size(); ++k)
    CHECK(c[k].displacement_mm - c[k - 1].displacement_mm ==
          doctest::Approx(0.05).scale(0.0).epsilon(0.05));
}

TEST_CASE("a lower consolidation friction gives a denser specimen") {
  const SpecimenState loose = run_direct_shear(to_setup(small_spec(0.1, 0.5)), {})->specimen;
  const SpecimenState dense = shared_run().result.specimen;
  CHECK(dense.porosity < loose.porosity);
  CHECK(dense.void_ratio < loose.void_ratio);
}

TEST_CASE("generation with one seed is reproducible, another seed differs") {
  const auto a = run_direct_shear(to_setup(small_spec(0.1)), {});
  const auto b = run_direct_shear(to_setup(small_spec(0.1)), {});
  const auto c = run_direct_shear(to_setup(small_spec(0.1, 0.0, 2)), {});
  REQUIRE(a->records.size() == b->records.size());
  CHECK(a->x0 == b->x0);
  CHECK(a->records.back().shear_force == b->records.back().shear_force);
  CHECK(a->specimen.porosity == b->specimen.porosity);
  CHECK(a->x0 != c->x0);
}

TEST_CASE("a cancelled run stops and returns nothing") {
  std::atomic<bool> cancel{false};
  RunControl control;
  control.cancel = &cancel;
  control.on_progress = [&](const Progress& p) {
    if (p.stage == Stage::consolidating) cancel = true;
  };
  CHECK_FALSE(run_direct_shear(to_setup(small_spec(0.5)), control).has_value());
}

TEST_CASE("the energy balance of the shearing stage closes within 1 % at the defaults") {
  // Work the walls did = change of kinetic + elastic energy + what the contacts dissipated
  // (docs/NUMERICS.md §8); the residual is reported as energy_balance_error.
  const Run& r = shared_run();
  const auto& rec = r.result.records;
  const double work = rec.back().boundary_work - rec.front().boundary_work;
  CHECK(work > 0.0);  // shearing a loaded box takes work
  CHECK(rec.back().tangential_dissipation > rec.front().tangential_dissipation);
  CHECK(r.result.energy_balance_error >= 0.0);
  CHECK(r.result.energy_balance_error < 0.01);
  CHECK(r.analysed.parameters["energy_balance_error"].get<double>() ==
        r.result.energy_balance_error);
  // Most of the work is dissipated, not stored: the packing stays near equilibrium.
  const double stored =
      rec.back().kinetic_energy + rec.back().elastic_energy - r.result.initial_energy;
  CHECK(std::abs(stored) < 0.5 * work);
}

TEST_CASE("the spec's estimate of the shearing steps (eta, work limit) matches the run") {
  // estimated_shear_steps takes the step from the spec's stiffest contact and the box's speed;
  // the engine takes it from the grown specimen. The job's eta divides by it while the box has
  // moved less than 2 % of the way.
  const Run& run = shared_run();
  const double estimate = estimated_shear_steps(run.spec);
  MESSAGE("shearing steps: run ", run.result.shear_steps, ", estimate ", estimate);
  CHECK(static_cast<double>(run.result.shear_steps) ==
        doctest::Approx(estimate).epsilon(0.05).scale(0.0));
}
