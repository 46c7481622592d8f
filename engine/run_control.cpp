#include "run_control.hpp"

#include <algorithm>
#include <string>

#include "errors.hpp"
#include "world.hpp"

namespace shearbox {

RunOutcome run_stage(World& world, const Stage& stage, const RunControl& control) {
  const std::int64_t poll = std::max<std::int64_t>(1, control.cancel_check_every);
  const std::int64_t report = std::max<std::int64_t>(1, control.progress_every);
  auto progress = [&](double fraction) {
    if (control.on_progress)
      control.on_progress(
          {stage.name, std::clamp(fraction, 0.0, 1.0), world.step_count(), world.time()});
  };
  progress(stage.fraction ? stage.fraction(world) : 0.0);
  for (std::int64_t n = 0; !stage.done(world); ++n) {
    if (n % poll == 0 && control.cancelled()) return RunOutcome::cancelled;
    if (n >= stage.max_steps)
      throw StageLimitExceeded("stage '" + std::string(stage.name) + "' did not finish within " +
                               std::to_string(stage.max_steps) + " steps");
    if (stage.before_step) stage.before_step(world);
    world.step();
    if (stage.record_due && stage.record_due(world) && control.on_record) control.on_record(world);
    if ((n + 1) % report == 0) progress(stage.fraction ? stage.fraction(world) : 0.0);
  }
  progress(1.0);
  return RunOutcome::completed;
}

}  // namespace shearbox
