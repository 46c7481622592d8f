#include "packing.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "errors.hpp"
#include "random.hpp"

namespace shearbox {

double place_disks(World& world, const PlacementSpec& spec) {
  if (spec.count == 0) return 1.0;
  if (!(spec.r_min > 0.0 && spec.r_max >= spec.r_min))
    throw InvalidSetup("placement radii need 0 < r_min <= r_max");
  const double w = spec.hi.x - spec.lo.x, h = spec.hi.y - spec.lo.y;
  // A grid of cols x rows >= count cells with cells as square as the region allows.
  const auto cols = static_cast<std::size_t>(
      std::max(1.0, std::ceil(std::sqrt(static_cast<double>(spec.count) * w / h))));
  const std::size_t rows = (spec.count + cols - 1) / cols;
  const double cw = w / static_cast<double>(cols), ch = h / static_cast<double>(rows);
  Random rng(spec.seed);
  std::vector<double> radii(spec.count);
  for (double& r : radii) r = rng.uniform(spec.r_min, spec.r_max);
  // Each disk fits its own cell with a margin for jitter: scale = cell half-size / r_max.
  const double scale = std::min(1.0, 0.45 * std::min(cw, ch) / spec.r_max);
  for (std::size_t k = 0; k < spec.count; ++k) {
    const double r = radii[k] * scale;
    const double free_x = 0.5 * cw - r, free_y = 0.5 * ch - r;
    const double cx = spec.lo.x + (static_cast<double>(k % cols) + 0.5) * cw;
    const double cy = spec.lo.y + (static_cast<double>(k / cols) + 0.5) * ch;
    world.add_particle({cx + rng.uniform(-free_x, free_x), cy + rng.uniform(-free_y, free_y)}, r);
  }
  return scale;
}

std::int64_t grow_to_stress(World& world, const GrowthSpec& spec,
                            const std::function<double(const World&)>& measure,
                            const std::function<bool()>& cancelled) {
  Particles& p = world.particles();
  const double density = world.material().density, thickness = world.config().thickness;
  std::int64_t steps = 0;
  const double alpha = world.config().local_damping;
  world.set_local_damping(spec.local_damping);
  for (;;) {
    if (cancelled && cancelled()) {
      world.set_local_damping(alpha);
      return -1;
    }
    world.run(spec.steps_per_event);
    steps += spec.steps_per_event;
    const double stress = measure(world);
    if (stress >= spec.target_stress) {
      world.set_local_damping(alpha);
      return steps;
    }
    if (steps >= spec.max_steps) {
      world.set_local_damping(alpha);
      throw StageLimitExceeded(
          "radius growth reached " + std::to_string(stress) + " Pa of " +
          std::to_string(spec.target_stress) + " Pa in " + std::to_string(steps) + " steps" +
          (spec.limit_reason.empty() ? std::string()
                                     : " (" + std::string(spec.limit_reason) + ")"));
    }
    // Slow down near the target so the packing is not overshot into large overlaps.
    const double gap = 1.0 - std::max(0.0, stress) / spec.target_stress;
    const double growth = spec.max_growth_per_event * std::clamp(gap, 0.02, 1.0);
    for (std::size_t i = 0; i < p.size(); ++i)
      p.set_radius(i, p.radius[i] * (1.0 + growth), density, thickness);
    world.invalidate();
  }
}

}  // namespace shearbox
