// Helpers shared by the engine tests: analytic Hertz figures and small scenes.
#pragma once

#include <cmath>
#include <numbers>

#include "engine/material.hpp"
#include "engine/world.hpp"

namespace shearbox::test {

// The engine holds no defaults for what a job spec sets (MODEL.md §10), so the engine tests state
// theirs here: the grains of MODEL.md §2.2 (2650 kg/m^3, G 29 GPa, nu 0.3), friction 0.5 between
// grains and 0.9 at walls, critical damping, no rolling resistance. A test changes what it studies.
inline Material grains() {
  Material m;
  m.density = 2650.0;
  m.shear_modulus = 29e9;
  m.poisson = 0.3;
  m.friction = 0.5;
  m.wall_friction = 0.9;
  m.rolling_friction = 0.0;
  m.damping_ratio_normal = 1.0;
  m.damping_ratio_shear = 1.0;
  return m;
}

// The grains with one friction for grains and walls and the damping chosen per test.
inline Material glass(double friction = 0.5, double damping = 0.0) {
  Material m = grains();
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

// A world of the engine tests in the domain [lo, hi] (unit: m): disks 1 m thick (MODEL.md §1)
// and the step at 0.5 of the stable bound (MODEL.md §4.3), both stated for the same reason.
inline WorldConfig test_world(Vec2 lo = {-1.0, -1.0}, Vec2 hi = {1.0, 1.0}) {
  WorldConfig c;
  c.thickness = 1.0;
  c.time_step.safety = 0.5;
  c.domain_lo = lo;
  c.domain_hi = hi;
  return c;
}

// A world in a 10 cm square domain around the origin; fixed_dt > 0 fixes the step (s).
inline WorldConfig small_world(double fixed_dt = 0.0) {
  WorldConfig c = test_world({-0.05, -0.05}, {0.05, 0.05});
  c.time_step.fixed = fixed_dt;
  return c;
}

inline double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

}  // namespace shearbox::test

#include "engine/packing.hpp"

namespace shearbox::test {

// A square box of four flat wall bodies (0 bottom, 1 right, 2 top, 3 left) of side `side`,
// filled with `count` disks (radii uniform in [r_min, r_max]) grown until the mean wall stress
// reaches `stress`. Used as the "loaded dense packing" of the stability and determinism tests.
inline double mean_wall_stress(const World& w, double side) {
  const auto& b = w.walls().bodies();
  const double sum = std::abs(b[0].force.y) + std::abs(b[2].force.y) + std::abs(b[1].force.x) +
                     std::abs(b[3].force.x);
  return sum / (4.0 * side * w.config().thickness);
}

inline void fill_loaded_box(World& w, double side, std::size_t count, double r_min, double r_max,
                            std::uint64_t seed, double stress) {
  const double pad = 0.2 * side;
  w.walls().add(segment_wall({-pad, 0.0}, {side + pad, 0.0}, "bottom"));
  w.walls().add(segment_wall({side, -pad}, {side, side + pad}, "right"));
  w.walls().add(segment_wall({-pad, side}, {side + pad, side}, "top"));
  w.walls().add(segment_wall({0.0, -pad}, {0.0, side + pad}, "left"));
  place_disks(w, {{0.0, 0.0}, {side, side}, count, r_min, r_max, seed});
  GrowthSpec g;
  g.target_stress = stress;
  grow_to_stress(w, g, [side](const World& world) { return mean_wall_stress(world, side); });
}

inline WorldConfig box_world_config(double side) {
  return test_world({-0.5 * side, -0.5 * side}, {1.5 * side, 1.5 * side});
}

}  // namespace shearbox::test
