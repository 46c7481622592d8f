// The job's remaining time from its progress reports (server/run_eta.hpp), fed made-up runs
// with known step rates: no clocks, no engine.
#include <doctest/doctest.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "server/run_eta.hpp"

using shearbox::Stage;
using shearbox::server::RunEta;

namespace {

struct Report {
  Stage stage;
  double fraction;
  std::int64_t step;
  double time_s;
};

constexpr double kAnalysis = 0.01;  // the eta's allowance for the analyses, of the elapsed time

// A run as the engine reports it: generation (reports at its start and end only),
// consolidation, then shearing at a fraction linear in its steps, every 2 000 steps, then the
// analysis, which takes the 1 % of the run's time that the eta allows it. Rates in steps per
// second. A specimen from the cache reports "generating" at step 0 and then, restored,
// "consolidating" done at the step count it was stored with (engine/direct_shear.cpp).
std::vector<Report> run_reports(std::int64_t growth, std::int64_t consolidation, double prep_rate,
                                std::int64_t shear, double shear_rate, bool cached) {
  std::vector<Report> out;
  std::int64_t step = 0;
  double t = 0.05;  // the run's set-up before the first report
  if (!cached) {
    out.push_back({Stage::generating, 0.0, step, t});
    step += growth;
    t += static_cast<double>(growth) / prep_rate;
    out.push_back({Stage::generating, 1.0, step, t});
    for (std::int64_t k = 0; k <= consolidation; k += 2000)
      out.push_back({Stage::consolidating, 0.5, step + k, t + static_cast<double>(k) / prep_rate});
    step += consolidation;
    t += static_cast<double>(consolidation) / prep_rate;
  } else {
    out.push_back({Stage::generating, 0.0, step, t});
    step = 60000;
    t += 0.3;  // reading the stored specimen
    out.push_back({Stage::consolidating, 1.0, step, t});
  }
  for (std::int64_t k = 0; k <= shear; k += 2000)
    out.push_back({Stage::shearing, static_cast<double>(k) / static_cast<double>(shear), step + k,
                   t + static_cast<double>(k) / shear_rate});
  t += static_cast<double>(shear) / shear_rate;
  out.push_back({Stage::analysing, 0.0, step + shear, t});
  out.push_back({Stage::analysing, 1.0, step + shear, t + kAnalysis * t});
  return out;
}

// The time left after report k, by the made-up clock: the last report's time less this one's.
double true_left(const std::vector<Report>& r, std::size_t k) {
  return r.back().time_s - r[k].time_s;
}

// The eta for `stepping` seconds to the last step, seen at `elapsed`.
double with_analysis(double stepping, double elapsed) {
  return stepping + kAnalysis * (elapsed + stepping);
}

std::optional<double> feed(RunEta& eta, const Report& r) {
  return eta.update(r.stage, r.fraction, r.step, r.time_s);
}

}  // namespace

TEST_CASE("eta: while shearing, the stage's own pace gives the time left") {
  // Shearing costs twice the time per step of the stages before it, and the spec's estimate of
  // the shearing steps is 20 % short: neither matters once the box has moved 2 %.
  const std::int64_t shear = 200000;
  const double estimate = 0.8 * shear;
  const auto r = run_reports(16000, 40000, 20000.0, shear, 10000.0, false);
  RunEta eta(estimate, 1e5);
  double last_overall = 0.0;
  int checked = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::optional<double> left = feed(eta, r[k]);
    CHECK(eta.overall_fraction() >= last_overall);  // never goes back
    last_overall = eta.overall_fraction();
    if (r[k].stage != Stage::shearing || r[k].fraction >= 1.0) continue;
    REQUIRE(left);
    CAPTURE(r[k].fraction);
    if (r[k].fraction == 0.0) {
      // No shearing step yet: the estimate at the rate of the stages before (20 000 /s).
      CHECK(*left == doctest::Approx(with_analysis(estimate / 20000.0, r[k].time_s)));
    } else if (r[k].fraction < 0.02) {
      // The stage's own rate (10 000 /s), not the run's.
      CHECK(*left == doctest::Approx(
                         with_analysis(estimate * (1.0 - r[k].fraction) / 10000.0, r[k].time_s)));
    } else {
      CHECK(*left == doctest::Approx(true_left(r, k)).epsilon(1e-9).scale(0.0));
      ++checked;
    }
  }
  CHECK(checked > 90);
  CHECK(eta.overall_fraction() == 1.0);
}

TEST_CASE("eta: a specimen from the cache is timed by its shearing alone") {
  // No generation or consolidation run: the step counter jumps to the stored specimen's count
  // between the first two reports, and that jump is no step rate. With fixed stage shares
  // (shearing 60 % of a run after 35 % of it) the eta half way would be 0.27 of the stage's
  // time, against 0.5 left. At 20 000 steps/s the first 2 000 shearing steps take 0.1 s, too
  // short to time; from 4 000 steps on, the stage's rate, then its pace past 2 %.
  const std::int64_t shear = 1000000;
  const auto r = run_reports(0, 0, 1.0, shear, 20000.0, true);
  RunEta eta(static_cast<double>(shear), 1e5);
  int early = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::optional<double> left = feed(eta, r[k]);
    if (r[k].stage < Stage::shearing || r[k].step - r[2].step < 4000) {
      CHECK_FALSE(left);  // nothing to measure a rate on yet
      continue;
    }
    if (r[k].stage != Stage::shearing || r[k].fraction >= 1.0) continue;
    REQUIRE(left);
    CAPTURE(r[k].fraction);
    CHECK(*left == doctest::Approx(true_left(r, k)).epsilon(1e-9).scale(0.0));
    if (r[k].fraction < 0.02) ++early;
    if (r[k].fraction == 0.5) CHECK(eta.overall_fraction() == doctest::Approx(0.5).epsilon(0.02));
  }
  CHECK(early >= 8);  // the estimate at the stage's rate was used, and right
}

TEST_CASE("eta: before shearing, the typical preparation steps and the spec's shearing steps") {
  // Equal rates and an exact estimate of both stages: the eta is the true time left.
  const std::int64_t growth = 10000, consolidation = 50000, shear = 90000;
  const auto r = run_reports(growth, consolidation, 5000.0, shear, 5000.0, false);
  RunEta eta(static_cast<double>(shear), static_cast<double>(growth + consolidation));
  CHECK_FALSE(feed(eta, r[0]));
  int checked = 0;
  for (std::size_t k = 1; k < r.size() && r[k].stage < Stage::shearing; ++k) {
    const std::optional<double> left = feed(eta, r[k]);
    REQUIRE(left);
    CHECK(*left == doctest::Approx(true_left(r, k)).epsilon(1e-9).scale(0.0));
    ++checked;
  }
  CHECK(checked > 20);
  // A consolidation that outlasts the typical figure: only the shearing stage is left to count.
  RunEta short_guess(static_cast<double>(shear), 20000.0);
  std::optional<double> left;
  std::size_t k = 0;
  for (; r[k].stage < Stage::shearing; ++k) left = feed(short_guess, r[k]);
  REQUIRE(left);
  CHECK(*left ==
        doctest::Approx(with_analysis(static_cast<double>(shear) / 5000.0, r[k - 1].time_s))
            .epsilon(1e-9));
}

TEST_CASE("eta: the analyses, and fractions past 0..1") {
  const auto r = run_reports(10000, 20000, 10000.0, 100000, 10000.0, false);
  RunEta eta(1e5, 3e4);
  std::size_t k = 0;
  for (; r[k].stage < Stage::analysing; ++k) (void)feed(eta, r[k]);
  // The analysis is allowed 1 % of the time so far, and it is done at its fraction 1.
  const std::optional<double> start = feed(eta, r[k]);
  REQUIRE(start);
  CHECK(*start == doctest::Approx(kAnalysis * r[k].time_s).epsilon(1e-12));
  CHECK(eta.update(Stage::analysing, 1.0, r[k].step, r[k].time_s + 0.5) == 0.0);
  CHECK(eta.overall_fraction() == 1.0);
  // The engine's shearing fraction can pass 1 by the last step's advance: no negative eta.
  RunEta past(1e5, 3e4);
  for (k = 0; r[k].stage < Stage::analysing; ++k) (void)feed(past, r[k]);
  const std::optional<double> over =
      past.update(Stage::shearing, 1.02, r[k - 1].step + 10, r[k - 1].time_s);
  REQUIRE(over);
  CHECK(*over == doctest::Approx(kAnalysis * r[k - 1].time_s).epsilon(1e-12));
}
