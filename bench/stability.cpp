// The numerical stability suite's long runs (docs/STABILITY.md):
//   stability safety   - time-step safety swept past the stable bound on a small preset-D box
//   stability extreme  - extreme but valid specs: each finishes or fails with a typed error
//   stability ratio [S [SAFETY...]] - the shearing stage at safety 0.5-0.8 (or at the given
//                        ones) by size ratio (the rule of docs/NUMERICS.md §1), seeds 1..S (3),
//                        on a small preset-D box
//   stability fuzz N   - N random specs within the valid ranges (fixed seeds 1..N)
// Every case prints one line: outcome, the figures or the typed error, wall time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "api/job_runner.hpp"
#include "engine/errors.hpp"
#include "spec_fuzz.hpp"
#include "tests/support/small_preset_d.hpp"

using namespace shearbox;
using json = nlohmann::json;

namespace {

struct Outcome {
  std::string kind;  // ok, invalid_spec, or the problem type
  std::string detail;
  double seconds = 0.0;
};

Outcome run_case(const json& request, const JobLimits& limits = {}) {
  const RunControl control = fuzz::fuzz_control(limits);
  const auto t0 = std::chrono::steady_clock::now();
  Outcome o;
  try {
    const JobSpec spec = parse_job_spec(request, limits);
    const auto out = run_job(spec, control);
    const json& p = out->parameters;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "peak_phi_ds %.1f psi %.1f overlap %.3f mismatch %.3f energy_err %.4f n %d",
                  p["peak_phi_ds_deg"].get<double>(), p["peak_psi_deg"].get<double>(),
                  p["max_overlap_ratio"].get<double>(), p["quasi_static_mismatch"].get<double>(),
                  p["energy_balance_error"].get<double>(), p["particle_count"].get<int>());
    o = {"ok", buf};
  } catch (const SpecError& e) {
    o = {"invalid_spec", e.errors().front().pointer + ": " + e.errors().front().message};
  } catch (const JobFailed& e) {
    const json& p = e.problem();
    // Plain lookups, not json::value(): GCC 12 warns of a null dereference inside value()'s
    // inlined string conversion here (-Wnull-dereference), a false positive.
    const auto text = [&](const char* key) {
      const auto it = p.find(key);
      return it != p.end() && it->is_string() ? it->get<std::string>() : std::string();
    };
    const auto number = [&](const char* key) {
      const auto it = p.find(key);
      return it != p.end() && it->is_number() ? std::to_string(it->get<double>()) : std::string();
    };
    const std::string d = !p.contains("quantity") ? text("detail")
                                                  : text("quantity") + " " + number("value") +
                                                        " limit " + number("limit");
    o = {p["type"].get<std::string>(), d};
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

void print(const std::string& name, const Outcome& o) {
  std::printf("%-34s %-34s %6.1f s  %s\n", name.c_str(), o.kind.c_str(), o.seconds,
              o.detail.c_str());
  std::fflush(stdout);
}

json small_d() {
  json r = test::small_preset_d(1.0);
  r["analysis"]["snapshots_mm"] = json::array();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  if (what == "safety" || what == "all") {
    // Past the request range (<= 1) through the engine's own limit (2) with a raised limit.
    for (double s : {0.05, 0.1, 0.25, 0.5, 0.75, 1.0, 1.1, 1.25, 1.5, 2.0}) {
      json r = small_d();
      r["numerics"]["time_step_safety"] = std::min(s, 1.0);
      const JobSpec spec = parse_job_spec(r);
      DirectShearSetup setup = to_setup(spec);
      setup.time_step_safety = s;
      setup.shear_time_step_safety = 0.0;  // every stage at s, as in docs/STABILITY.md §1
      const auto t0 = std::chrono::steady_clock::now();
      Outcome o;
      try {
        const auto run = run_direct_shear(setup, RunControl{});
        double peak = 0.0;
        for (const ShearRecord& q : run->records)
          peak = std::max(peak, q.shear_force / q.normal_force);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "peak_ratio %.4f, dt %.3g s, overlap %.3f, energy_err %.4f, steps %lld", peak,
                      run->time_step, run->max_overlap_ratio, run->energy_balance_error,
                      static_cast<long long>(run->steps));
        o = {"ok", buf};
      } catch (const NumericalInstability& e) {
        o = {"numerical_instability", e.what()};
      } catch (const StageLimitExceeded& e) {
        o = {"stage_limit", e.what()};
      }
      o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      print("safety " + std::to_string(s), o);
    }
  }
  if (what == "extreme" || what == "all") {
    struct Case {
      const char* name;
      json patch;
    };
    const std::vector<Case> cases = {
        {"sigma_n 1 kPa", {{"test", {{"normal_stress_kPa", 1}}}}},
        {"sigma_n 10 MPa (range max)", {{"test", {{"normal_stress_kPa", 10000}}}}},
        {"sigma_n 10 MPa, b = d50",
         {{"test", {{"normal_stress_kPa", 10000}}}, {"specimen", {{"thickness_mm", 0.7}}}}},
        {"friction 0", {{"material", {{"friction", 0}, {"wall_friction", 0}}}}},
        {"friction 1", {{"material", {{"friction", 1}, {"wall_friction", 1}}}}},
        {"size ratio 1.0 (monodisperse)", {{"specimen", {{"dmax_over_dmin", 1.0}}}}},
        {"size ratio 5", {{"specimen", {{"dmax_over_dmin", 5.0}}}}},
        {"smallest box (8 largest diameters)",
         {{"specimen", {{"box_length_mm", 8.4}, {"box_height_mm", 8.4}}},
          {"test", {{"max_displacement_mm", 0.5}}},
          {"analysis", {{"window_height_mm", 4.2}}}}},
        {"inertial number 0.1", {{"test", {{"inertial_number", 0.1}}}}},
        {"no damping", {{"material", {{"damping_ratio_normal", 0}, {"damping_ratio_shear", 0}}}}},
        {"soft grains G 1 MPa", {{"material", {{"shear_modulus_GPa", 0.001}}}}},
    };
    for (const Case& c : cases) {
      json r = small_d();
      r.merge_patch(c.patch);
      print(c.name, run_case(r));
    }
  }
  if (what == "ratio" || what == "all") {
    // 3 mm of shear, so a step that heats the packing has room to do it; the same specimen at
    // every shearing safety (it is not in the specimen key). The default sweep adds 0.6 and 0.7
    // below a ratio of 2, where the explicit-dashpot engine's narrow packings found their bound;
    // preset A (300 kPa) at ratio 3.
    const int seeds = what == "ratio" && argc > 2 ? std::atoi(argv[2]) : 3;
    struct Row {
      const char* preset;
      double ratio;
    };
    // Given shearing safeties (after S) replace the default sweep, at every ratio.
    std::vector<double> safeties;
    for (int k = 3; k < argc; ++k) safeties.push_back(std::atof(argv[k]));
    const bool sweep = safeties.empty();
    if (sweep) safeties = {0.5, 0.6, 0.7, 0.8};
    std::vector<Row> rows;
    for (double ratio : {1.0, 1.05, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0})
      rows.push_back({"D", ratio});
    rows.push_back({"A", 3.0});
    for (const Row& row : rows)
      for (int seed = 1; seed <= seeds; ++seed)
        for (double shear : safeties) {
          if (sweep && (shear == 0.6 || shear == 0.7) && row.ratio >= 2.0) continue;
          json r = small_d();
          r["preset"] = row.preset;
          r["seed"] = seed;
          r["specimen"]["dmax_over_dmin"] = row.ratio;
          r["test"]["max_displacement_mm"] = 3.0;
          r["numerics"] = {{"shear_time_step_safety", shear}, {"threads", 1}};
          char name[80];
          std::snprintf(name, sizeof name, "%s ratio %.2f seed %d shear %.1f", row.preset,
                        row.ratio, seed, shear);
          print(name, run_case(r));
        }
  }
  if (what == "fuzz-validate") {
    // Validation alone, tallied by the first field named: how much of the fuzz reaches the engine.
    const int n = argc > 2 ? std::atoi(argv[2]) : 300;
    std::map<std::string, int> tally;
    for (int k = 1; k <= n; ++k) {
      try {
        (void)parse_job_spec(fuzz::random_request(k), fuzz::fuzz_limits());
        ++tally["valid"];
      } catch (const SpecError& e) {
        ++tally[e.errors().front().pointer];
      }
    }
    for (const auto& [name, count] : tally) std::printf("%-40s %d\n", name.c_str(), count);
  }
  if (what == "fuzz" || what == "all") {
    const int n = argc > 2 ? std::atoi(argv[2]) : 300;
    for (int k = 1; k <= n; ++k)
      print("fuzz " + std::to_string(k), run_case(fuzz::random_request(k), fuzz::fuzz_limits()));
  }
  return 0;
}
