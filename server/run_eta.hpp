// The remaining wall time of a running job, from its progress reports (docs/SERVICE.md,
// "Progress"). Steps and seconds only: no physics, no clock of its own, so it is tested with
// made-up reports.
#pragma once

#include <cstdint>
#include <optional>

#include "engine/run_control.hpp"

namespace shearbox::server {

class RunEta {
 public:
  // shear_steps: the shearing stage's steps estimated from the spec (max displacement over the
  // box's speed times the step); prep_steps: those of generation and consolidation, which end
  // on a criterion and can only be guessed.
  RunEta(double shear_steps, double prep_steps);

  // One progress report: the stage, the stage's fraction (0..1), the engine's step counter,
  // and wall seconds since the run started. Returns the seconds left, or nothing while no
  // step rate has been measured yet.
  std::optional<double> update(Stage stage, double fraction, std::int64_t step, double elapsed_s);

  // elapsed / (elapsed + eta) of the last update, never smaller than an earlier one: the
  // fraction of the run's wall time done.
  double overall_fraction() const { return overall_; }

 private:
  struct Mark {
    Stage stage = Stage::generating;
    std::int64_t step = 0;
    double time_s = 0.0;
    double fraction = 0.0;
  };
  // Seconds until the last step, from the report just recorded.
  std::optional<double> stepping_left(Stage stage, double fraction, std::int64_t step,
                                      double elapsed_s) const;

  double shear_steps_;
  double prep_steps_;
  std::optional<Mark> last_;   // the report before
  std::optional<Mark> shear_;  // the shearing stage's first report
  // Steps and seconds between consecutive reports of one stage, summed over the run: a stage
  // change is left out, since a specimen from the cache sets the step counter there.
  std::int64_t steps_run_ = 0;
  double time_run_ = 0.0;
  std::int64_t prep_steps_run_ = 0;  // of those, in generation and consolidation
  double overall_ = 0.0;
};

}  // namespace shearbox::server
