// Typed failures of an engine run. A run that fails never returns numbers: it throws one of these.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace shearbox {

// MODEL.md §4.4: a run whose step exceeds the stable bound, or whose state blows up, stops with
// an error naming the quantity, its value, the limit it broke and the step at which it happened.
class NumericalInstability : public std::runtime_error {
 public:
  NumericalInstability(std::string quantity, double value, double limit, std::int64_t step,
                       std::string detail = {});
  const std::string& quantity() const { return quantity_; }
  double value() const { return value_; }
  double limit() const { return limit_; }
  std::int64_t step() const { return step_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string quantity_;
  double value_;
  double limit_;
  std::int64_t step_;
  std::string detail_;
};

// A stage that did not reach its end condition within its step budget (e.g. consolidation that
// never reaches equilibrium): the run stops instead of running forever.
class StageLimitExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A preparation to a target void ratio that no preparation friction reaches (docs/SCENE.md,
// "Preparation to a density"): the run stops before shearing, naming the void ratios it can reach
// at this stress and what it came closest to.
class PreparationOutOfReach : public std::runtime_error {
 public:
  PreparationOutOfReach(double target, double densest, double loosest, double closest);
  double target() const { return target_; }
  double densest() const { return densest_; }  // void ratio at preparation friction 0
  double loosest() const { return loosest_; }  // at the largest (NaN where not tried)
  double closest() const { return closest_; }

 private:
  double target_, densest_, loosest_, closest_;
};

// A configuration the engine cannot run (bad radius, empty domain, ...): names the field and limit.
class InvalidSetup : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace shearbox
