#include "strain_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shearbox {

GridSpec grid_over(double x_lo, double x_hi, double y_lo, double y_hi, double dx, double dy) {
  if (!(x_hi > x_lo) || !(y_hi > y_lo) || !(dx > 0.0) || !(dy > 0.0))
    throw std::invalid_argument("grid_over: empty extent or spacing <= 0");
  GridSpec g;
  const int cx = std::max(1, static_cast<int>(std::ceil((x_hi - x_lo) / dx - 1e-9)));
  const int cy = std::max(1, static_cast<int>(std::ceil((y_hi - y_lo) / dy - 1e-9)));
  g.nx = cx + 1;
  g.ny = cy + 1;
  g.dx = (x_hi - x_lo) / cx;
  g.dy = (y_hi - y_lo) / cy;
  g.x0 = x_lo;
  g.y0 = y_lo;
  return g;
}

StrainGrid::StrainGrid(const GridSpec& grid, const ParticleState& ref,
                       const std::vector<double>& radius)
    : grid_(grid) {
  const std::size_t n = ref.x.size();
  if (n == 0) throw std::invalid_argument("StrainGrid: no particles");
  // Bin the particles on cells of the largest diameter; the minimiser of d / r lies within a few
  // cells of the point unless the point is far from every particle, when rings widen.
  double r_max = 0.0, x_lo = ref.x[0], x_hi = ref.x[0], y_lo = ref.y[0], y_hi = ref.y[0];
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, radius[i]);
    x_lo = std::min(x_lo, ref.x[i]);
    x_hi = std::max(x_hi, ref.x[i]);
    y_lo = std::min(y_lo, ref.y[i]);
    y_hi = std::max(y_hi, ref.y[i]);
  }
  const double cell = 2.0 * r_max;
  const int cnx = static_cast<int>((x_hi - x_lo) / cell) + 1;
  const int cny = static_cast<int>((y_hi - y_lo) / cell) + 1;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(cnx * cny));
  auto cell_of = [&](double v, double lo, int count) {
    return std::clamp(static_cast<int>((v - lo) / cell), 0, count - 1);
  };
  for (std::size_t i = 0; i < n; ++i)
    cells[static_cast<std::size_t>(cell_of(ref.y[i], y_lo, cny) * cnx +
                                   cell_of(ref.x[i], x_lo, cnx))]
        .push_back(static_cast<std::uint32_t>(i));

  const std::size_t points = grid.size();
  particle_.resize(points);
  d_.resize(points);
  phase_.resize(points);
  ref_x_.resize(points);
  ref_y_.resize(points);
  ref_theta_.resize(points);
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      const double gx = grid.x0 + i * grid.dx, gy = grid.y0 + j * grid.dy;
      const int ci = cell_of(gx, x_lo, cnx), cj = cell_of(gy, y_lo, cny);
      double best = std::numeric_limits<double>::infinity();
      std::uint32_t best_i = 0;
      // Ring by ring; once a candidate is found, one more ring settles it: a particle two rings
      // out is at least one cell (one largest diameter) farther than anything in ring 0.
      int found_ring = -1;
      for (int ring = 0; ring < std::max(cnx, cny) + 1; ++ring) {
        if (found_ring >= 0 && ring > found_ring + 1) break;
        for (int b = cj - ring; b <= cj + ring; ++b) {
          for (int a = ci - ring; a <= ci + ring; ++a) {
            if (std::max(std::abs(a - ci), std::abs(b - cj)) != ring) continue;
            if (a < 0 || b < 0 || a >= cnx || b >= cny) continue;
            for (std::uint32_t p : cells[static_cast<std::size_t>(b * cnx + a)]) {
              const double q = std::hypot(gx - ref.x[p], gy - ref.y[p]) / radius[p];
              if (q < best) {
                best = q;
                best_i = p;
              }
            }
          }
        }
        if (found_ring < 0 && best < std::numeric_limits<double>::infinity()) found_ring = ring;
      }
      const std::size_t g = static_cast<std::size_t>(j * grid.nx + i);
      particle_[g] = best_i;
      d_[g] = std::hypot(gx - ref.x[best_i], gy - ref.y[best_i]);
      phase_[g] = std::atan2(gy - ref.y[best_i], gx - ref.x[best_i]);
      ref_x_[g] = ref.x[best_i];
      ref_y_[g] = ref.y[best_i];
      ref_theta_[g] = ref.theta[best_i];
    }
  }
}

void StrainGrid::displacement(const ParticleState& cur, std::vector<double>& ux,
                              std::vector<double>& uy) const {
  const std::size_t points = grid_.size();
  ux.resize(points);
  uy.resize(points);
  for (std::size_t g = 0; g < points; ++g) {
    const std::uint32_t p = particle_[g];
    const double omega = cur.theta[p] - ref_theta_[g];
    const double ph = phase_[g];
    ux[g] = cur.x[p] - ref_x_[g] + d_[g] * (std::cos(ph + omega) - std::cos(ph));
    uy[g] = cur.y[p] - ref_y_[g] + d_[g] * (std::sin(ph + omega) - std::sin(ph));
  }
}

Gradient displacement_gradient(const GridSpec& grid, const std::vector<double>& ux,
                               const std::vector<double>& uy) {
  Gradient h;
  const std::size_t points = grid.size();
  h.xx.resize(points);
  h.xy.resize(points);
  h.yx.resize(points);
  h.yy.resize(points);
  const int nx = grid.nx, ny = grid.ny;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const std::size_t g = static_cast<std::size_t>(j * nx + i);
      // Central differences where both neighbours exist, else one-sided (nx or ny of 1: zero).
      const int il = std::max(i - 1, 0), ir = std::min(i + 1, nx - 1);
      const int jl = std::max(j - 1, 0), jr = std::min(j + 1, ny - 1);
      const auto at = [nx](int a, int b) { return static_cast<std::size_t>(b * nx + a); };
      const double wx = ir > il ? 1.0 / ((ir - il) * grid.dx) : 0.0;
      const double wy = jr > jl ? 1.0 / ((jr - jl) * grid.dy) : 0.0;
      h.xx[g] = (ux[at(ir, j)] - ux[at(il, j)]) * wx;
      h.yx[g] = (uy[at(ir, j)] - uy[at(il, j)]) * wx;
      h.xy[g] = (ux[at(i, jr)] - ux[at(i, jl)]) * wy;
      h.yy[g] = (uy[at(i, jr)] - uy[at(i, jl)]) * wy;
    }
  }
  return h;
}

Sym2 small_strain(const Gradient& h, std::size_t g) {
  return {-h.xx[g], -h.yy[g], -0.5 * (h.xy[g] + h.yx[g])};
}

Sym2 green_strain(const Gradient& h, std::size_t g) {
  // E_ij = (H_ij + H_ji + H_ki H_kj) / 2 (paper eq. 10), sign flipped.
  const double exx = h.xx[g] + 0.5 * (h.xx[g] * h.xx[g] + h.yx[g] * h.yx[g]);
  const double eyy = h.yy[g] + 0.5 * (h.xy[g] * h.xy[g] + h.yy[g] * h.yy[g]);
  const double exy = 0.5 * (h.xy[g] + h.yx[g] + h.xx[g] * h.xy[g] + h.yx[g] * h.yy[g]);
  return {-exx, -eyy, -exy};
}

Sym2 window_mean_small_strain(const GridSpec& grid, const Gradient& h,
                              const std::vector<double>& ux, const std::vector<double>& uy,
                              const Window& window, std::size_t* count) {
  Sym2 sum;
  std::size_t n = 0;
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      const std::size_t g = static_cast<std::size_t>(j * grid.nx + i);
      const Vec2 pos{grid.x0 + i * grid.dx + ux[g], grid.y0 + j * grid.dy + uy[g]};
      if (!window.contains(pos)) continue;
      sum = sum + small_strain(h, g);
      ++n;
    }
  }
  if (count) *count = n;
  return n > 0 ? (1.0 / static_cast<double>(n)) * sum : Sym2{};
}

}  // namespace shearbox
