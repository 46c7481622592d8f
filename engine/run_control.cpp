#include "run_control.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "errors.hpp"
#include "world.hpp"

namespace shearbox {

std::string_view stage_name(Stage stage) {
  switch (stage) {
    case Stage::generating:
      return "generating";
    case Stage::consolidating:
      return "consolidating";
    case Stage::shearing:
      return "shearing";
    case Stage::analysing:
      return "analysing";
  }
  return "unknown";  // not reached: every enumerator is listed
}

RunOutcome run_stage(World& world, const StagePlan& plan, const RunControl& control) {
  const std::int64_t poll = std::max<std::int64_t>(1, control.cancel_check_every);
  const std::int64_t report = std::max<std::int64_t>(1, control.progress_every);
  auto progress = [&](double fraction) {
    if (control.on_progress)
      control.on_progress(
          {plan.stage, std::clamp(fraction, 0.0, 1.0), world.step_count(), world.time()});
  };
  progress(plan.fraction ? plan.fraction(world) : 0.0);
  for (std::int64_t n = 0; !plan.done(world); ++n) {
    if (n % poll == 0 && control.cancelled()) return RunOutcome::cancelled;
    if (n >= plan.max_steps)
      throw StageLimitExceeded(
          "stage '" + std::string(stage_name(plan.stage)) + "' did not finish within " +
          std::to_string(plan.max_steps) + " steps" +
          (plan.limit_reason.empty() ? std::string()
                                     : " (" + std::string(plan.limit_reason) + ")"));
    if (plan.before_step) plan.before_step(world);
    world.step();
    if (plan.record_due && plan.record_due(world) && control.on_record) control.on_record(world);
    if ((n + 1) % report == 0) progress(plan.fraction ? plan.fraction(world) : 0.0);
  }
  progress(1.0);
  return RunOutcome::completed;
}

std::int64_t budget_steps_left(const RunControl& control, std::size_t particles,
                               std::int64_t steps_taken) {
  if (!std::isfinite(control.max_particle_steps) || particles == 0) return INT64_MAX;
  const double left = std::floor(control.max_particle_steps / static_cast<double>(particles)) -
                      static_cast<double>(steps_taken);
  if (left <= 0.0) return 0;
  return left >= 9e18 ? INT64_MAX : static_cast<std::int64_t>(left);
}

}  // namespace shearbox
