// The run interface: progress, records, cancellation, stage step budget.
#include <doctest/doctest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "engine/errors.hpp"
#include "engine/run_control.hpp"
#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {
std::unique_ptr<World> two_disks() {
  auto w = std::make_unique<World>(test_world({-0.01, -0.01}, {0.01, 0.01}), grains());
  w->add_particle({-1e-3, 0.0}, 0.5e-3);
  w->add_particle({1e-3, 0.0}, 0.5e-3);
  return w;
}
}  // namespace

TEST_CASE("a stage runs to its end condition, reporting progress and records") {
  auto w = two_disks();
  std::vector<double> fractions;
  int records = 0;
  RunControl control;
  control.on_progress = [&](const Progress& p) {
    CHECK(p.stage == Stage::consolidating);
    fractions.push_back(p.fraction);
  };
  control.on_record = [&](const World&) { ++records; };
  control.progress_every = 100;
  StagePlan plan;
  plan.stage = Stage::consolidating;
  plan.done = [](const World& world) { return world.step_count() >= 1000; };
  plan.fraction = [](const World& world) { return world.step_count() / 1000.0; };
  plan.record_due = [](const World& world) { return world.step_count() % 250 == 0; };
  CHECK(run_stage(*w, plan, control) == RunOutcome::completed);
  CHECK(w->step_count() == 1000);
  CHECK(records == 4);
  REQUIRE(fractions.size() >= 10);
  for (std::size_t k = 1; k < fractions.size(); ++k) CHECK(fractions[k] >= fractions[k - 1]);
  CHECK(fractions.back() == 1.0);
}

TEST_CASE("a cancel flag set by another thread stops the run within the polling interval") {
  auto w = two_disks();
  std::atomic<bool> cancel{false};
  std::atomic<long long> steps_at_cancel{-1};
  RunControl control;
  control.cancel = &cancel;
  control.cancel_check_every = 16;
  StagePlan plan;
  plan.stage = Stage::shearing;
  plan.done = [](const World&) { return false; };
  plan.before_step = [&](World& world) {
    if (world.step_count() == 5000) {
      std::thread([&] { cancel.store(true); }).join();
      steps_at_cancel = world.step_count();
    }
  };
  CHECK(run_stage(*w, plan, control) == RunOutcome::cancelled);
  CHECK(w->step_count() - steps_at_cancel.load() <= 16);
}

TEST_CASE("a stage that never finishes stops at its step budget") {
  auto w = two_disks();
  StagePlan plan;
  plan.stage = Stage::consolidating;
  plan.done = [](const World&) { return false; };
  plan.max_steps = 500;
  CHECK_THROWS_WITH_AS(run_stage(*w, plan, RunControl{}),
                       "stage 'consolidating' did not finish within 500 steps", StageLimitExceeded);
  CHECK(w->step_count() == 500);
}

TEST_CASE("the stages carry their names on the wire, in run order") {
  CHECK(stage_name(Stage::generating) == "generating");
  CHECK(stage_name(Stage::consolidating) == "consolidating");
  CHECK(stage_name(Stage::shearing) == "shearing");
  CHECK(stage_name(Stage::analysing) == "analysing");
  CHECK(Stage::generating < Stage::consolidating);
  CHECK(Stage::consolidating < Stage::shearing);
  CHECK(Stage::shearing < Stage::analysing);
}
