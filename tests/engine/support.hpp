// Helpers shared by the engine tests: analytic Hertz figures and small scenes.
#pragma once

#include <cmath>
#include <numbers>

#include "engine/material.hpp"
#include "engine/world.hpp"

namespace shearbox::test {

// Grain material of physics.md §1 with friction and damping chosen per test.
inline Material glass(double friction = 0.5, double damping = 0.0) {
  Material m;
  m.friction = friction;
  m.wall_friction = friction;
  m.damping_ratio_normal = damping;
  m.damping_ratio_shear = damping;
  return m;
}

inline double disk_mass(const World& w, double r) {
  return w.material().density * std::numbers::pi * r * r * w.config().thickness;
}

// Chung & Ooi (2011) analytic Hertz impact figures for effective m*, R*, E*, approach speed v.
struct HertzImpact {
  double max_overlap, max_force, duration;
};
inline HertzImpact hertz_impact(double m_star, double r_star, double e_star, double v) {
  const double d = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
  return {d, 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(d, 1.5),
          2.868 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2)};
}

// A straight fixed wall body from a to b.
inline WallBody segment_wall(Vec2 a, Vec2 b, const char* name = "wall") {
  WallBody body;
  body.name = name;
  body.polylines.push_back({{a, b}, false});
  return body;
}

inline double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

}  // namespace shearbox::test
