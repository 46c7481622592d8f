// The servo of the direct shear test's top platen (MODEL.md §5.3), internal to the engine: the
// scene (engine/direct_shear.cpp) runs it before every step of consolidation and shearing.
#pragma once

#include <algorithm>
#include <cstddef>

#include "direct_shear.hpp"
#include "world.hpp"

namespace shearbox {

// Servo of the top platen (MODEL.md §5.3): v = g (e + sum e / n_i), g = alpha A / (sum kn dt +
// sum c_n), and a spin servo to zero net moment of the same form with k_rot ~ L^2 / 12. The
// gain counts the dashpots too (with the springs alone it flips sign every step) and the
// integral term carries a dilating specimen's steady velocity; MODEL.md §5.3 has the measured
// choice of alpha 0.5 and n_i = 50 steps. Speeds are capped at 1e-4 d50 of travel per step; the
// integral is held within the cap.
class PlatenServo {
 public:
  PlatenServo(const DirectShearSetup& s, std::size_t platen)
      : s_(s), platen_(platen), area_(s.box_length * s.thickness) {}
  double v_integral() const { return v_integral_; }
  double w_integral() const { return w_integral_; }
  void restore(double v_integral, double w_integral) {
    v_integral_ = v_integral;
    w_integral_ = w_integral;
  }
  double stress(const World& w) const { return w.walls().bodies()[platen_].force.y / area_; }
  void operator()(World& w) {
    WallBody& p = w.walls().bodies()[platen_];
    const double dt = w.dt(), v_max = 1e-4 * s_.d50 / dt, L = s_.box_length;
    if (p.contacts == 0 || p.stiffness_sum <= 0.0) {
      p.velocity = {0.0, -v_max};  // find the specimen
      p.omega = 0.0;
      v_integral_ = w_integral_ = 0.0;
      return;
    }
    const double integral_steps = s_.servo_integral_steps;
    const double response = p.stiffness_sum * dt + p.damping_sum;  // N per (m/s) over one step
    const double g = s_.servo_gain * area_ / response;
    const double e = stress(w) - s_.normal_stress;
    v_integral_ = std::clamp(v_integral_ + g * e / integral_steps, -v_max, v_max);
    p.velocity = {0.0, std::clamp(g * e + v_integral_, -v_max, v_max)};
    const double w_max = v_max / (0.5 * L);
    const double g_r = s_.servo_gain / (response * L * L / 12.0);
    w_integral_ = std::clamp(w_integral_ + g_r * p.moment / integral_steps, -w_max, w_max);
    p.omega = std::clamp(g_r * p.moment + w_integral_, -w_max, w_max);
  }

 private:
  const DirectShearSetup& s_;
  std::size_t platen_;  // the platen's wall body
  double area_;
  double v_integral_ = 0.0, w_integral_ = 0.0;
};

}  // namespace shearbox
