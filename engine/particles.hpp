// The disks, as contiguous arrays (one per quantity): the contact and integration passes stream
// through them. Disks have out-of-plane thickness b: m = rho pi r^2 b, I = m r^2 / 2 (MODEL.md §1).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vec2.hpp"

namespace shearbox {

// Read-only views of the disks' arrays that the vectorised contact laws gather from, indexed by
// particle (engine/pair_block.hpp, engine/wall_block.hpp).
struct DiskArrays {
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const double* omega;
  const double* radius;
  const double* mass;
  // Each disk's side of its contacts' dashpot weights over dt (contact_law.hpp, DashpotSide):
  // n / m and 2 n / I with n = max(1, its contacts at the last step). The World's, not state.
  const double* dashpot_translation = nullptr;
  const double* dashpot_rotation = nullptr;
};

struct Particles {
  // State (unit: m, m/s, rad, rad/s).
  std::vector<double> x, y, vx, vy, theta, omega;
  // Force and torque accumulated by the current step (unit: N, N m; per thickness b included).
  std::vector<double> fx, fy, torque;
  // Constant per particle (unit: m, kg). inv_mass = inv_inertia = 0 makes a particle immovable
  // while `mass` still enters the contact damping.
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  // Each disk's contacts (pairs and walls) at the last step, as a count: it shares the disk's
  // mass and inertia out among its contacts' dashpots in the next step (contact_law.hpp,
  // DashpotWeights). State: a checkpoint carries it, since the next step depends on it.
  std::vector<double> contacts;
  // Optional applied loads, allocated only by enable_applied_loads() (unit: N, N m).
  std::vector<double> applied_fx, applied_fy, applied_torque;
  bool has_applied_loads = false;

  std::size_t size() const { return x.size(); }
  // Adds a disk at rest; returns its index.
  std::size_t add(Vec2 position, double r, double density, double thickness);
  // Changes a radius (radius expansion during specimen generation), keeping density and thickness.
  void set_radius(std::size_t i, double r, double density, double thickness);
  // Holds a particle still (it still pushes others and feels forces, which are recorded).
  void fix(std::size_t i);
  void enable_applied_loads();
  void reserve(std::size_t n);
  DiskArrays arrays() const {
    return {x.data(), y.data(), vx.data(), vy.data(), omega.data(), radius.data(), mass.data()};
  }
};

}  // namespace shearbox
