#include "packing.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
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

namespace {
// Buckets of disk indices on a square grid of side >= the largest diameter: a new disk can only
// overlap disks in its own and the eight neighbouring cells.
class CellGrid {
 public:
  CellGrid(Vec2 lo, Vec2 hi, double cell)
      : lo_(lo),
        cell_(cell),
        nx_(std::max<std::size_t>(1, static_cast<std::size_t>((hi.x - lo.x) / cell))),
        ny_(std::max<std::size_t>(1, static_cast<std::size_t>((hi.y - lo.y) / cell))),
        cells_(nx_ * ny_) {}
  std::size_t ix(double x) const { return clamp_index((x - lo_.x) / cell_, nx_); }
  std::size_t iy(double y) const { return clamp_index((y - lo_.y) / cell_, ny_); }
  void add(double x, double y, std::size_t id) { cells_[iy(y) * nx_ + ix(x)].push_back(id); }
  template <class F>
  bool any_near(double x, double y, F&& overlaps) const {
    const std::size_t cx = ix(x), cy = iy(y);
    for (std::size_t j = cy == 0 ? 0 : cy - 1; j <= std::min(cy + 1, ny_ - 1); ++j)
      for (std::size_t i = cx == 0 ? 0 : cx - 1; i <= std::min(cx + 1, nx_ - 1); ++i)
        for (std::size_t id : cells_[j * nx_ + i])
          if (overlaps(id)) return true;
    return false;
  }

 private:
  static std::size_t clamp_index(double v, std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(std::max(0.0, v)));
  }
  Vec2 lo_;
  double cell_;
  std::size_t nx_, ny_;
  std::vector<std::vector<std::size_t>> cells_;
};
}  // namespace

double place_disks_random(World& world, const PlacementSpec& spec, double area_fraction) {
  if (spec.count == 0) return 1.0;
  if (!(spec.r_min > 0.0 && spec.r_max >= spec.r_min))
    throw InvalidSetup("placement radii need 0 < r_min <= r_max");
  Random rng(spec.seed);
  std::vector<double> radii(spec.count);
  double area = 0.0;
  for (double& r : radii) {
    r = rng.uniform(spec.r_min, spec.r_max);
    area += std::numbers::pi * r * r;
  }
  const double w = spec.hi.x - spec.lo.x, h = spec.hi.y - spec.lo.y;
  const double scale = std::min(1.0, std::sqrt(area_fraction * w * h / area));
  // Larger disks first: they are the hard ones to fit, and the order is still random in space.
  std::sort(radii.begin(), radii.end(), std::greater<>());
  CellGrid grid(spec.lo, spec.hi, 2.0 * spec.r_max * scale);
  std::vector<double> xs, ys, rs;
  for (double r0 : radii) {
    const double r = r0 * scale;
    if (2.0 * r >= std::min(w, h)) throw InvalidSetup("placement region smaller than a disk");
    int tries = 0;
    for (;; ++tries) {
      if (tries == 10'000)
        throw InvalidSetup("random placement found no room for a disk in 10000 tries");
      const double x = rng.uniform(spec.lo.x + r, spec.hi.x - r);
      const double y = rng.uniform(spec.lo.y + r, spec.hi.y - r);
      const bool blocked = grid.any_near(x, y, [&](std::size_t k) {
        const double dx = xs[k] - x, dy = ys[k] - y, d = rs[k] + r;
        return dx * dx + dy * dy < d * d;
      });
      if (blocked) continue;
      grid.add(x, y, xs.size());
      xs.push_back(x);
      ys.push_back(y);
      rs.push_back(r);
      break;
    }
  }
  // Add in space order (left to right in rows), as place_disks does: neighbours then sit near
  // each other in memory, which the contact passes read faster.
  std::vector<std::size_t> order(xs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const double row = 2.0 * spec.r_max * scale;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto ra = static_cast<long>((ys[a] - spec.lo.y) / row);
    const auto rb = static_cast<long>((ys[b] - spec.lo.y) / row);
    return ra != rb ? ra < rb : xs[a] < xs[b];
  });
  for (std::size_t k : order) world.add_particle({xs[k], ys[k]}, rs[k]);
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

double mean_psi6(std::size_t particles, const std::vector<ContactPair>& contacts,
                 int min_contacts) {
  std::vector<double> re(particles, 0.0), im(particles, 0.0);
  std::vector<int> n(particles, 0);
  for (const ContactPair& c : contacts) {
    // exp(6 i theta) from the normal's components, no trigonometry: cos 6t and sin 6t as
    // polynomials of (cos t, sin t). The opposite normal gives the same value (6 is even).
    const std::complex<double> z(c.nx, c.ny), z6 = z * z * z * z * z * z;
    for (std::uint32_t k : {c.i, c.j}) {
      re[k] += z6.real();
      im[k] += z6.imag();
      ++n[k];
    }
  }
  double sum = 0.0;
  std::size_t counted = 0;
  for (std::size_t k = 0; k < particles; ++k) {
    if (n[k] < min_contacts) continue;
    sum += std::hypot(re[k], im[k]) / n[k];
    ++counted;
  }
  return counted == 0 ? 0.0 : sum / static_cast<double>(counted);
}

double contact_order_psi6(const World& world) {
  std::vector<ContactSample> samples;
  world.contact_samples(samples);
  std::vector<ContactPair> pairs;
  for (const ContactSample& s : samples)
    if (s.j >= 0) pairs.push_back({s.i, static_cast<std::uint32_t>(s.j), s.normal.x, s.normal.y});
  return mean_psi6(world.particles().size(), pairs);
}

}  // namespace shearbox
