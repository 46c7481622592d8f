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
    CHECK(p.stage == "settling");
    fractions.push_back(p.fraction);
  };
  control.on_record = [&](const World&) { ++records; };
  control.progress_every = 100;
  Stage stage;
  stage.name = "settling";
  stage.done = [](const World& world) { return world.step_count() >= 1000; };
  stage.fraction = [](const World& world) { return world.step_count() / 1000.0; };
  stage.record_due = [](const World& world) { return world.step_count() % 250 == 0; };
  CHECK(run_stage(*w, stage, control) == RunOutcome::completed);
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
  Stage stage;
  stage.name = "forever";
  stage.done = [](const World&) { return false; };
  stage.before_step = [&](World& world) {
    if (world.step_count() == 5000) {
      std::thread([&] { cancel.store(true); }).join();
      steps_at_cancel = world.step_count();
    }
  };
  CHECK(run_stage(*w, stage, control) == RunOutcome::cancelled);
  CHECK(w->step_count() - steps_at_cancel.load() <= 16);
}

TEST_CASE("a stage that never finishes stops at its step budget") {
  auto w = two_disks();
  Stage stage;
  stage.name = "consolidating";
  stage.done = [](const World&) { return false; };
  stage.max_steps = 500;
  CHECK_THROWS_AS(run_stage(*w, stage, RunControl{}), StageLimitExceeded);
  CHECK(w->step_count() == 500);
}
