// The narrow interface through which a caller (the command line, a service worker) drives and
// watches an engine run, without the engine knowing who it is: progress, records, cancellation.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string_view>

namespace shearbox {

class World;

// The stages of a run, in their order (MODEL.md §5): the engine's three, then the analyses its
// caller runs after the last step (api/job_runner). The order is the enum's: a later stage
// compares greater.
enum class Stage { generating, consolidating, shearing, analysing };

// The stage's name wherever it is shown or stored (progress.stage in JSON, the jobs table, the
// pages, the command line): "generating", "consolidating", "shearing", "analysing".
std::string_view stage_name(Stage stage);

struct Progress {
  Stage stage = Stage::generating;
  double fraction = 0.0;  // of the stage, 0..1
  std::int64_t step = 0;
  double time_s = 0.0;  // simulated time
};

struct RunControl {
  std::function<void(const Progress&)> on_progress;  // may be empty
  std::function<void(const World&)> on_record;       // may be empty
  const std::atomic<bool>* cancel = nullptr;         // set by another thread to stop the run
  std::int64_t cancel_check_every = 64;              // steps between looks at `cancel`
  std::int64_t progress_every = 2000;                // steps between progress reports
  // The caller's work budget for the whole run, in particle-steps (particles x steps, the unit
  // the service's limits are in): a scene caps each stage so that the run stops with
  // StageLimitExceeded once it is spent, which bounds any run's time whatever its spec.
  double max_particle_steps = std::numeric_limits<double>::infinity();

  bool cancelled() const { return cancel != nullptr && cancel->load(std::memory_order_relaxed); }
};

enum class RunOutcome { completed, cancelled };

// How one stage of a run goes: steps `world` until `done(world)` is true, calling
// `before_step(world)` first on every step (servo control, prescribed motions),
// `fraction(world)` for progress, and `record_due(world)` after each step (the stage may record
// there itself); when it returns true the caller's on_record is called too. Any of the three
// callables but `done` may be empty. Returns `cancelled` as soon as the flag is seen (within
// cancel_check_every steps); a numerical instability propagates as NumericalInstability.
struct StagePlan {
  Stage stage = Stage::generating;
  std::function<bool(const World&)> done;
  std::function<void(World&)> before_step;
  std::function<double(const World&)> fraction;
  std::function<bool(const World&)> record_due;
  std::int64_t max_steps = INT64_MAX;  // a stage that has not finished by then stops the run
  std::string_view limit_reason;       // why max_steps is what it is, for the error message
};

RunOutcome run_stage(World& world, const StagePlan& plan, const RunControl& control);

// The steps left in `control`'s work budget for a world of `particles` that has taken
// `steps_taken` steps in all (INT64_MAX when there is no budget, 0 when it is spent).
std::int64_t budget_steps_left(const RunControl& control, std::size_t particles,
                               std::int64_t steps_taken);

}  // namespace shearbox
