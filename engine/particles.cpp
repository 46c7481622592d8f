#include "particles.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "errors.hpp"

namespace shearbox {

namespace {
void check_radius(double r) {
  if (!(r > 0.0) || !std::isfinite(r))
    throw InvalidSetup("particle radius must be finite and > 0, got " + std::to_string(r));
}
}  // namespace

std::size_t Particles::add(Vec2 position, double r, double density, double thickness) {
  check_radius(r);
  const std::size_t i = size();
  x.push_back(position.x);
  y.push_back(position.y);
  for (auto* v : {&vx, &vy, &theta, &omega, &fx, &fy, &torque}) v->push_back(0.0);
  radius.push_back(0.0);
  mass.push_back(0.0);
  inv_mass.push_back(0.0);
  inv_inertia.push_back(0.0);
  contacts.push_back(0.0);
  if (has_applied_loads) {
    applied_fx.push_back(0.0);
    applied_fy.push_back(0.0);
    applied_torque.push_back(0.0);
  }
  set_radius(i, r, density, thickness);
  return i;
}

void Particles::set_radius(std::size_t i, double r, double density, double thickness) {
  check_radius(r);
  const bool fixed = inv_mass[i] == 0.0 && mass[i] > 0.0;
  const double m = density * std::numbers::pi * r * r * thickness;
  radius[i] = r;
  mass[i] = m;
  inv_mass[i] = fixed ? 0.0 : 1.0 / m;
  inv_inertia[i] = fixed ? 0.0 : 2.0 / (m * r * r);  // I = m r^2 / 2
}

void Particles::fix(std::size_t i) {
  inv_mass[i] = 0.0;
  inv_inertia[i] = 0.0;
  vx[i] = vy[i] = omega[i] = 0.0;
}

void Particles::enable_applied_loads() {
  has_applied_loads = true;
  applied_fx.resize(size(), 0.0);
  applied_fy.resize(size(), 0.0);
  applied_torque.resize(size(), 0.0);
}

void Particles::reserve(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &theta, &omega, &fx, &fy, &torque, &radius, &mass, &inv_mass,
                  &inv_inertia, &contacts})
    v->reserve(n);
}

}  // namespace shearbox
