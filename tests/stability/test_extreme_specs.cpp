// The quick part of the numerical stability suite (docs/STABILITY.md): past the stable step a run
// ends in numerical_instability, never in numbers; extreme but valid specs finish or fail with a
// typed error; a fixed-seed fuzz of valid specs never crashes or hangs. The long sweeps are
// bench/stability.
#include <doctest/doctest.h>

#include "api/job_runner.hpp"
#include "bench/spec_fuzz.hpp"
#include "engine/errors.hpp"
#include "support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {

// The 16 x 11 mm box: a second per case.
json small_d(double max_u) {
  json r = test::small_preset_d(max_u, test::kTinyBox);
  r["analysis"]["snapshots_mm"] = json::array();
  return r;
}

enum class End { ok, invalid_spec, failed, valid_not_run };
enum class Reach { validation, engine };

// Runs a request the way the service does (or, with Reach::validation, only validates it); any
// other exception escapes and fails the test.
End run_request(const json& request, json* parameters = nullptr, json* problem = nullptr,
                const JobLimits& limits = {}, Reach reach = Reach::engine) {
  JobSpec spec;
  try {
    spec = parse_job_spec(request, limits);
  } catch (const SpecError& e) {
    CHECK_FALSE(e.errors().empty());
    for (const FieldError& f : e.errors()) CHECK(f.pointer.front() == '/');
    return End::invalid_spec;
  }
  if (reach == Reach::validation) return End::valid_not_run;
  try {
    const auto out = run_job(spec, fuzz::fuzz_control(limits));
    REQUIRE(out);
    if (parameters) *parameters = out->parameters;
    return End::ok;
  } catch (const JobFailed& e) {
    CHECK(e.problem()["type"].get<std::string>().rfind("/problems/", 0) == 0);
    CHECK(e.problem().contains("detail"));
    if (problem) *problem = e.problem();
    return End::failed;
  }
}

}  // namespace

TEST_CASE("past the stable step the run ends in numerical_instability, not in numbers") {
  DirectShearSetup setup = to_setup(parse_job_spec(small_d(0.6)));
  setup.shear_time_step_safety = 0.0;  // every stage at time_step_safety
  setup.time_step_safety = 2.0;  // twice the engine's own bound (the request range stops at 1)
  CHECK_THROWS_AS(run_direct_shear(setup, RunControl{}), NumericalInstability);
  setup.time_step_safety = 1.0;  // at the bound the energy still balances
  const auto run = run_direct_shear(setup, RunControl{});
  REQUIRE(run);
  CHECK(run->energy_balance_error < 0.01);
}

TEST_CASE("extreme but valid specs finish or fail with a typed error") {
  json p;
  // 1 kPa: finishes, tiny overlaps.
  json r = small_d(0.2);
  r["test"]["normal_stress_kPa"] = 1;
  REQUIRE(run_request(r, &p) == End::ok);
  CHECK(p["max_overlap_ratio"].get<double>() < 0.05);
  // 10 MPa (the range's top) at b = 1 m: the smallest disks would overlap by several radii;
  // refused at submission, with the field named.
  r = small_d(0.2);
  r["test"]["normal_stress_kPa"] = 10000;
  CHECK(estimated_overlap_ratio(parse_job_spec(small_d(0.2))) > 0.3);  // preset D: 0.41
  CHECK(run_request(r) == End::invalid_spec);
  // 900 kPa passes the check (estimate 1.8) and runs: the estimate errs on the safe side.
  r["test"]["normal_stress_kPa"] = 900;
  CHECK(run_request(r, &p) == End::ok);
  // Past the check, the engine's own limit stops such a specimen with a typed error.
  DirectShearSetup hard = to_setup(parse_job_spec(small_d(0.2)));
  hard.normal_stress = 5e6;
  try {
    (void)run_direct_shear(hard, RunControl{});
    FAIL("expected numerical_instability");
  } catch (const NumericalInstability& e) {
    CHECK(e.quantity() == "overlap_ratio");
  }
  // ... and at b = d50 it runs at 10 MPa, with overlaps well inside the engine's limit.
  r["test"]["normal_stress_kPa"] = 10000;
  r["specimen"]["thickness_mm"] = 0.7;
  REQUIRE(run_request(r, &p) == End::ok);
  CHECK(p["max_overlap_ratio"].get<double>() < 0.5);
  // Friction 0 and 1: the stronger the friction, the stronger the specimen.
  r = small_d(0.2);
  r["material"] = {{"friction", 0.0}, {"wall_friction", 0.0}};
  REQUIRE(run_request(r, &p) == End::ok);
  const double weak = p["peak_stress_ratio"].get<double>();
  r["material"] = {{"friction", 1.0}, {"wall_friction", 1.0}};
  REQUIRE(run_request(r, &p) == End::ok);
  CHECK(p["peak_stress_ratio"].get<double>() > weak);
  // Size ratio 1.0 (a monodisperse packing crystallises) and 5.
  for (double ratio : {1.0, 5.0}) {
    r = small_d(0.2);
    r["specimen"]["dmax_over_dmin"] = ratio;
    CHECK(run_request(r, &p) == End::ok);
  }
  // The smallest box the spec allows: 8 largest diameters (D50 0.7 mm, ratio 3).
  r = small_d(0.2);
  r["specimen"] = {{"box_length_mm", 8.4}, {"box_height_mm", 8.4}};
  r["analysis"]["window_height_mm"] = 4.2;
  CHECK(run_request(r, &p) == End::ok);
  r["specimen"]["box_height_mm"] = 8.3;
  CHECK(run_request(r) == End::invalid_spec);
  // Inertial number 0.1: runs, and says it is not quasi-static.
  r = small_d(0.2);
  r["test"]["inertial_number"] = 0.1;
  REQUIRE(run_request(r, &p) == End::ok);
  CHECK(p["quasi_static"] == false);
  CHECK(p["quasi_static_mismatch"].get<double>() > 0.05);
}

TEST_CASE("a fixed-seed fuzz of valid specs: no crash, no hang, every failure typed") {
  // Small work limit so every case that runs stays short (its run budget is twice that);
  // bench/stability fuzz runs 600 at a larger limit. In Release 18 of the 150 specs reach the
  // engine. Under the sanitizers an engine run costs ~7x (the 150 took 239 s under ASan+UBSan on
  // the 2-core CI machine), so there every spec is still validated, but only the first 6 that pass
  // validation are run.
  constexpr int kCases = 150;
#ifdef SHEARBOX_SANITIZED
  constexpr int kMaxEngineRuns = 6;
#else
  constexpr int kMaxEngineRuns = kCases;
#endif
  JobLimits limits = fuzz::fuzz_limits();
  limits.max_particle_steps = 5e7;
  int ok = 0, rejected = 0, failed = 0, validated_only = 0;
  for (std::uint64_t seed = 1; seed <= kCases; ++seed) {
    const Reach reach = ok + failed < kMaxEngineRuns ? Reach::engine : Reach::validation;
    switch (run_request(fuzz::random_request(seed), nullptr, nullptr, limits, reach)) {
      case End::ok:
        ++ok;
        break;
      case End::invalid_spec:
        ++rejected;
        break;
      case End::failed:
        ++failed;
        break;
      case End::valid_not_run:
        ++validated_only;
        break;
    }
  }
  CHECK(ok + rejected + failed + validated_only == kCases);
  MESSAGE("fuzz: ", ok, " ran, ", rejected, " rejected by validation, ", failed, " failed typed, ",
          validated_only, " validated only");
  CHECK(ok > 0);  // the fuzz reaches the engine, not only validation
}

TEST_CASE("the run's work budget stops any stage once spent, and changes nothing within it") {
  const DirectShearSetup setup = to_setup(parse_job_spec(small_d(0.2)));
  const auto free_run = run_direct_shear(setup, RunControl{});
  REQUIRE(free_run);
  const double n = static_cast<double>(free_run->specimen.particle_count);
  const double work = n * static_cast<double>(free_run->steps);
  // A budget just above the work the run took: bit-identical records.
  RunControl roomy;
  roomy.max_particle_steps = work + n;
  const auto within = run_direct_shear(setup, roomy);
  REQUIRE(within);
  REQUIRE(within->records.size() == free_run->records.size());
  for (std::size_t k = 0; k < within->records.size(); ++k) {
    CHECK(within->records[k].shear_force == free_run->records[k].shear_force);
    CHECK(within->records[k].vertical_displacement == free_run->records[k].vertical_displacement);
  }
  // Spent in shearing, in consolidation, in generation: each a stage_limit naming the budget.
  const double shear_work = n * static_cast<double>(free_run->shear_steps);
  const double consolidation_work = n * static_cast<double>(free_run->specimen.consolidation_steps);
  for (double budget :
       {work - 0.5 * shear_work, work - shear_work - 0.5 * consolidation_work, 10.0 * n}) {
    RunControl tight;
    tight.max_particle_steps = budget;
    try {
      (void)run_direct_shear(setup, tight);
      FAIL("expected stage_limit at a budget of ", budget);
    } catch (const StageLimitExceeded& e) {
      CHECK(std::string(e.what()).find("work budget") != std::string::npos);
    }
  }
}
