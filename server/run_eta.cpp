#include "server/run_eta.hpp"

#include <algorithm>

namespace shearbox::server {

namespace {

// [choice] A step rate is measured over at least this much of the run: progress comes every
// 2 000 steps, and a stage's first report comes before its first step.
constexpr std::int64_t kMinRateSteps = 1000;
constexpr double kMinRateSeconds = 0.2;
// [choice] Once the box has moved 2 % of the way, the shearing stage's own pace is the
// estimate: the box moves at a constant speed and the step is fixed, so the fraction is linear
// in steps, and the time per step of one stage is steady.
constexpr double kMinShearFraction = 0.02;
// [choice] The analyses after the last step took 0.1-0.4 % of a run (docs/BENCHMARKS.md, "What
// is skipped"); 1 % of the run's time to the last step is allowed for them.
constexpr double kAnalysisShare = 0.01;

// Steps per second between two reports, when enough lies between them.
std::optional<double> rate(std::int64_t steps, double seconds) {
  if (steps < kMinRateSteps || !(seconds >= kMinRateSeconds)) return std::nullopt;
  return static_cast<double>(steps) / seconds;
}

}  // namespace

RunEta::RunEta(double shear_steps, double prep_steps)
    : shear_steps_(std::max(0.0, shear_steps)), prep_steps_(std::max(0.0, prep_steps)) {}

std::optional<double> RunEta::stepping_left(Stage stage, double fraction, std::int64_t step,
                                            double elapsed_s) const {
  const std::optional<double> run_rate = rate(steps_run_, time_run_);
  if (stage == Stage::shearing) {
    const double moved = fraction - shear_->fraction;
    const double spent = elapsed_s - shear_->time_s;
    if (moved >= kMinShearFraction && spent > 0.0) return spent * (1.0 - fraction) / moved;
    // Too early in the stage for its own pace: the spec's step estimate at the step rate of the
    // stage so far, or else of the run so far.
    std::optional<double> r = rate(step - shear_->step, spent);
    if (!r) r = run_rate;
    if (!r) return std::nullopt;
    return shear_steps_ * (1.0 - fraction) / *r;
  }
  // Generation and consolidation end on a criterion, so their steps are the typical figure;
  // past it, only the shearing stage is counted. The shearing stage costs somewhat more per step
  // than these (friction, energy accounts), so this estimate runs short.
  if (!run_rate) return std::nullopt;
  const double prep_left = std::max(0.0, prep_steps_ - static_cast<double>(prep_steps_run_));
  return (prep_left + shear_steps_) / *run_rate;
}

std::optional<double> RunEta::update(Stage stage, double fraction, std::int64_t step,
                                     double elapsed_s) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const Mark now{stage, step, elapsed_s, fraction};
  if (last_ && last_->stage == stage && step >= last_->step) {
    steps_run_ += step - last_->step;
    time_run_ += elapsed_s - last_->time_s;
    if (stage < Stage::shearing) prep_steps_run_ += step - last_->step;
  }
  last_ = now;
  if (stage >= Stage::shearing && !shear_) shear_ = now;

  std::optional<double> eta;  // seconds left
  if (stage >= Stage::analysing) {
    eta = kAnalysisShare * elapsed_s * (1.0 - fraction);
  } else if (const std::optional<double> stepping =
                 stepping_left(stage, fraction, step, elapsed_s)) {
    eta = *stepping + kAnalysisShare * (elapsed_s + *stepping);
  }
  if (eta) {
    const double total = elapsed_s + *eta;
    if (total > 0.0) overall_ = std::max(overall_, std::clamp(elapsed_s / total, 0.0, 1.0));
  }
  return eta;
}

}  // namespace shearbox::server
