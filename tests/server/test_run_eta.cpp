// The job's remaining time from its progress reports (server/run_eta.hpp), fed made-up runs
// with known step rates: no clocks, no engine.
#include <doctest/doctest.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "server/run_eta.hpp"

using shearbox::server::RunEta;

namespace {

struct Report {
  int stage;
  double fraction;
  std::int64_t step;
  double time_s;
};

// A run as the engine reports it: generation (reports at its start and end only),
// consolidation, then shearing at a fraction linear in its steps, every 2 000 steps, then the
// analysis, which takes the 1 % of the run's time that the eta allows it. Rates in steps per
// second; a cached specimen starts at shearing.
std::vector<Report> run_reports(std::int64_t growth, std::int64_t consolidation, double prep_rate,
                                std::int64_t shear, double shear_rate, bool cached) {
  std::vector<Report> out;
  std::int64_t step = 40000;  // a specimen from the cache keeps its step counter
  double t = 0.05;            // the run's set-up before the first report
  if (!cached) {
    out.push_back({0, 0.0, step, t});
    step += growth;
    t += static_cast<double>(growth) / prep_rate;
    out.push_back({0, 1.0, step, t});
    for (std::int64_t k = 0; k <= consolidation; k += 2000)
      out.push_back({1, 0.5, step + k, t + static_cast<double>(k) / prep_rate});
    step += consolidation;
    t += static_cast<double>(consolidation) / prep_rate;
  } else {
    out.push_back({0, 0.0, step, t});
    out.push_back({1, 1.0, step, t});
  }
  for (std::int64_t k = 0; k <= shear; k += 2000)
    out.push_back({2, static_cast<double>(k) / static_cast<double>(shear), step + k,
                   t + static_cast<double>(k) / shear_rate});
  t += static_cast<double>(shear) / shear_rate;
  out.push_back({3, 0.0, step + shear, t});
  out.push_back({3, 1.0, step + shear, t + 0.01 * t});  // the analysis: 1 % of the time
  return out;
}

// The time left after report k, by the made-up clock: the last report's time less this one's.
double true_left(const std::vector<Report>& r, std::size_t k) {
  return r.back().time_s - r[k].time_s;
}

}  // namespace

TEST_CASE("eta: while shearing, the stage's own pace gives the time left") {
  // Shearing costs twice the time per step of the stages before it, and the spec's estimate
  // of the shearing steps is 20 % short: neither matters once the box has moved 2 %.
  const std::int64_t shear = 200000;
  const auto r = run_reports(16000, 40000, 20000.0, shear, 10000.0, false);
  RunEta eta(0.8 * shear, 1e5);
  double last_overall = 0.0;
  int checked = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::optional<double> left =
        eta.update(r[k].stage, r[k].fraction, r[k].step, r[k].time_s);
    CHECK(eta.overall_fraction() >= last_overall);  // never goes back
    last_overall = eta.overall_fraction();
    if (r[k].stage == 2 && r[k].fraction >= 0.02 && r[k].fraction < 1.0) {
      REQUIRE(left);
      CAPTURE(r[k].fraction);
      CHECK(*left == doctest::Approx(true_left(r, k)).epsilon(1e-9).scale(0.0));
      ++checked;
    }
  }
  CHECK(checked > 90);
  CHECK(eta.overall_fraction() == 1.0);
}

TEST_CASE("eta: a specimen from the cache is timed by its shearing alone") {
  // No generation or consolidation: the run is the shearing stage. Under the old fixed stage
  // shares (shearing 60 % of a run after 35 % of it) the eta at half way was 0.27 of the
  // stage's time, against 0.5 left.
  const std::int64_t shear = 200000;
  const auto r = run_reports(0, 0, 1.0, shear, 8000.0, true);
  RunEta eta(static_cast<double>(shear), 1e5);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::optional<double> left =
        eta.update(r[k].stage, r[k].fraction, r[k].step, r[k].time_s);
    if (r[k].stage < 2 || r[k].step - r[2].step < 1000) {
      CHECK_FALSE(left);  // nothing to measure a rate on yet
      continue;
    }
    if (r[k].stage != 2 || r[k].fraction >= 1.0) continue;
    REQUIRE(left);
    CAPTURE(r[k].fraction);
    // Before 2 %: the spec's estimate (exact here) at the stage's rate; after: its own pace.
    CHECK(*left == doctest::Approx(true_left(r, k)).epsilon(1e-9).scale(0.0));
    if (r[k].fraction == 0.5) CHECK(eta.overall_fraction() == doctest::Approx(0.5).epsilon(0.01));
  }
}

TEST_CASE("eta: before shearing, the typical preparation steps and the spec's shearing steps") {
  // Equal rates and an exact estimate of both stages: the eta is the true time left.
  const std::int64_t growth = 10000, consolidation = 50000, shear = 90000;
  const auto r = run_reports(growth, consolidation, 5000.0, shear, 5000.0, false);
  RunEta eta(static_cast<double>(shear), static_cast<double>(growth + consolidation));
  CHECK_FALSE(eta.update(r[0].stage, r[0].fraction, r[0].step, r[0].time_s));
  int checked = 0;
  for (std::size_t k = 1; k < r.size() && r[k].stage < 2; ++k) {
    const std::optional<double> left =
        eta.update(r[k].stage, r[k].fraction, r[k].step, r[k].time_s);
    REQUIRE(left);
    CHECK(*left == doctest::Approx(true_left(r, k)).epsilon(1e-9).scale(0.0));
    ++checked;
  }
  CHECK(checked > 20);
  // A consolidation that outlasts the typical figure: only the shearing stage is left to count.
  RunEta short_guess(static_cast<double>(shear), 20000.0);
  std::optional<double> left;
  std::size_t k = 0;
  for (; r[k].stage < 2; ++k)
    left = short_guess.update(r[k].stage, r[k].fraction, r[k].step, r[k].time_s);
  REQUIRE(left);
  const double shearing = static_cast<double>(shear) / 5000.0;
  CHECK(*left == doctest::Approx(shearing + 0.01 * (r[k - 1].time_s + shearing)).epsilon(1e-9));
}
