// The mesh-free strain of MODEL.md §7.2 (paper eqs. 8-11): a rectangular grid over the
// reference configuration whose points ride rigidly with the particle that minimises
// distance / radius, and the strain of that displacement field by central differences.
#pragma once

#include <cstdint>
#include <vector>

#include "analysis/tensor2.hpp"
#include "analysis/window_stress.hpp"

namespace shearbox {

// Positions and rotations of all particles at one moment (unit: m, rad).
struct ParticleState {
  const std::vector<double>& x;
  const std::vector<double>& y;
  const std::vector<double>& theta;
};

struct GridSpec {
  double x0 = 0.0, y0 = 0.0;  // first grid point (unit: m)
  double dx = 0.0, dy = 0.0;  // spacing (unit: m)
  int nx = 0, ny = 0;         // points along x and y; point (i, j) is index j * nx + i
  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
};

// The grid spanning [x_lo, x_hi] x [y_lo, y_hi] with spacing about (dx, dy): whole cells, the
// spacing adjusted down so the points reach both ends.
GridSpec grid_over(double x_lo, double x_hi, double y_lo, double y_hi, double dx, double dy);

class StrainGrid {
 public:
  // Binds every grid point to the particle minimising d / r in the reference configuration.
  StrainGrid(const GridSpec& grid, const ParticleState& reference,
             const std::vector<double>& radius);

  const GridSpec& grid() const { return grid_; }
  std::uint32_t bound_particle(std::size_t g) const { return particle_[g]; }

  // Displacement of every grid point at `current` (paper eq. 8): the particle's translation plus
  // the rotation of the point about the particle's centre, u_g = u_p + d [cos(theta0 + omega) -
  // cos(theta0), sin(theta0 + omega) - sin(theta0)].
  void displacement(const ParticleState& current, std::vector<double>& ux,
                    std::vector<double>& uy) const;

 private:
  GridSpec grid_;
  std::vector<std::uint32_t> particle_;
  std::vector<double> d_, phase_;  // distance and initial phase angle about the bound centre
  std::vector<double> ref_x_, ref_y_, ref_theta_;  // the bound particles' reference state
};

// Displacement gradient H_ij = du_i / dX_j at every grid point: central differences inside,
// one-sided differences on the grid's edges.
struct Gradient {
  std::vector<double> xx, xy, yx, yy;  // H_xx = dux/dX, H_xy = dux/dY, ...
};
Gradient displacement_gradient(const GridSpec& grid, const std::vector<double>& ux,
                               const std::vector<double>& uy);

// Small strain e = -(H + H^T)/2 and Green-St Venant E = -(H + H^T + H^T H)/2 at point g,
// compression positive (MODEL.md §1).
Sym2 small_strain(const Gradient& h, std::size_t g);
Sym2 green_strain(const Gradient& h, std::size_t g);

// Arithmetic mean of the small strain over the grid points whose current position X + u lies
// in `window` (MODEL.md §7.2); `count` receives the number of points (0: a zero tensor).
Sym2 window_mean_small_strain(const GridSpec& grid, const Gradient& h,
                              const std::vector<double>& ux, const std::vector<double>& uy,
                              const Window& window, std::size_t* count = nullptr);

}  // namespace shearbox
