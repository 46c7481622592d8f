// MODEL.md §7.2: the mesh-free strain of a real packing under motions with known strain.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "analysis/strain_grid.hpp"
#include "engine/packing.hpp"
#include "engine/support.hpp"
#include "engine/world.hpp"

using namespace shearbox;

namespace {

struct Packing {
  std::vector<double> x, y, theta, r;
};

// A random, dense-ish packing of 600 disks (D50 0.7 mm) in a 20 x 14 mm box.
Packing make_packing() {
  World w(test::test_world(), test::grains());
  PlacementSpec spec;
  spec.lo = {0.0, -7e-3};
  spec.hi = {20e-3, 7e-3};
  spec.count = 600;
  spec.r_min = 0.175e-3;
  spec.r_max = 0.525e-3;
  spec.seed = 11;
  const double scale = place_disks(w, spec);
  Packing p;
  p.x = w.particles().x;
  p.y = w.particles().y;
  p.r = w.particles().radius;
  for (double& r : p.r) r /= scale;  // the drawn sizes: binding only needs d / r
  p.theta.assign(p.x.size(), 0.0);
  for (std::size_t i = 0; i < p.theta.size(); ++i) p.theta[i] = 0.37 * static_cast<double>(i);
  return p;
}

// Moves the centres by the affine map x -> x + H x + c and turns each particle by `spin`.
Packing moved(const Packing& p, double hxx, double hxy, double hyx, double hyy, double spin) {
  Packing q = p;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    q.x[i] = p.x[i] + hxx * p.x[i] + hxy * p.y[i] + 1e-4;
    q.y[i] = p.y[i] + hyx * p.x[i] + hyy * p.y[i] - 2e-4;
    q.theta[i] = p.theta[i] + spin;
  }
  return q;
}

GridSpec test_grid() { return grid_over(1e-3, 19e-3, -6e-3, 6e-3, 0.64e-3, 0.7e-3); }

}  // namespace

TEST_CASE("grid points bind to the particle minimising d / r") {
  const Packing p = make_packing();
  const GridSpec g = test_grid();
  const StrainGrid grid(g, ParticleState{p.x, p.y, p.theta}, p.r);
  for (std::size_t k = 0; k < g.size(); k += 7) {
    const double gx = g.x0 + static_cast<double>(k % static_cast<std::size_t>(g.nx)) * g.dx;
    const double gy = g.y0 + static_cast<double>(k / static_cast<std::size_t>(g.nx)) * g.dy;
    double best = 1e300;
    std::uint32_t best_i = 0;
    for (std::uint32_t i = 0; i < p.x.size(); ++i) {
      const double q = std::hypot(gx - p.x[i], gy - p.y[i]) / p.r[i];
      if (q < best) best = q, best_i = i;
    }
    CHECK(grid.bound_particle(k) == best_i);
  }
}

TEST_CASE("a rigid rotation gives zero Green strain, small strain shows its known error") {
  const Packing p = make_packing();
  const GridSpec g = test_grid();
  const StrainGrid grid(g, ParticleState{p.x, p.y, p.theta}, p.r);
  const double a = 30.0 * std::numbers::pi / 180.0, c = std::cos(a), s = std::sin(a);
  // Centres rotated rigidly by a (plus a translation), each particle spun by a: every grid
  // point then moves rigidly, wherever it is bound.
  const Packing q = moved(p, c - 1.0, -s, s, c - 1.0, a);
  std::vector<double> ux, uy;
  grid.displacement(ParticleState{q.x, q.y, q.theta}, ux, uy);
  const Gradient h = displacement_gradient(g, ux, uy);
  double worst_green = 0.0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const Sym2 e = green_strain(h, k);
    worst_green = std::max({worst_green, std::abs(e.xx), std::abs(e.yy), std::abs(e.xy)});
    const Sym2 sm = small_strain(h, k);  // e = -(H + H^T)/2 = (1 - cos a) I
    CHECK(sm.xx == doctest::Approx(1.0 - c).epsilon(1e-9));
    CHECK(sm.xy == doctest::Approx(0.0).scale(1.0).epsilon(1e-9));
  }
  CHECK(worst_green < 1e-9);
}

TEST_CASE("an affine field on the grid is recovered exactly, small and Green, at large strain") {
  const GridSpec g = test_grid();
  const double hxx = 0.05, hxy = -0.6, hyx = 0.1, hyy = -0.08;  // 60 % shear
  std::vector<double> ux(g.size()), uy(g.size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.x0 + i * g.dx, y = g.y0 + j * g.dy;
      ux[static_cast<std::size_t>(j * g.nx + i)] = hxx * x + hxy * y;
      uy[static_cast<std::size_t>(j * g.nx + i)] = hyx * x + hyy * y;
    }
  const Gradient h = displacement_gradient(g, ux, uy);
  for (std::size_t k = 0; k < g.size(); ++k) {
    const Sym2 e = green_strain(h, k), sm = small_strain(h, k);
    CHECK(e.xx == doctest::Approx(-(hxx + 0.5 * (hxx * hxx + hyx * hyx))).epsilon(1e-9));
    CHECK(e.yy == doctest::Approx(-(hyy + 0.5 * (hxy * hxy + hyy * hyy))).epsilon(1e-9));
    CHECK(e.xy == doctest::Approx(-0.5 * (hxy + hyx + hxx * hxy + hyx * hyy)).epsilon(1e-9));
    CHECK(sm.xy == doctest::Approx(-0.5 * (hxy + hyx)).epsilon(1e-9));
  }
}

TEST_CASE("simple shear of a real packing: the window mean recovers the imposed e12") {
  // Centres follow u_x = g y; particles turn by the affine spin -g/2. The grid points ride
  // rigidly on their particles, so pointwise strain is not the affine one (a rigid particle is
  // not an affine continuum), but the window mean of central differences telescopes to the
  // difference of edge displacements over the window: its error is bounded by
  // |H - (R - I)| r_max / (window extent), here g/2 x r_max / 10 mm (docs/ANALYSIS.md).
  const Packing p = make_packing();
  const GridSpec g = test_grid();
  const StrainGrid grid(g, ParticleState{p.x, p.y, p.theta}, p.r);
  const Window window{2e-3, 18e-3, -5e-3, 5e-3};
  for (double gamma : {1e-4, 1e-2}) {
    const Packing q = moved(p, 0.0, gamma, 0.0, 0.0, -0.5 * gamma);
    std::vector<double> ux, uy;
    grid.displacement(ParticleState{q.x, q.y, q.theta}, ux, uy);
    const Gradient h = displacement_gradient(g, ux, uy);
    std::size_t n = 0;
    const Sym2 e = window_mean_small_strain(g, h, ux, uy, window, &n);
    CHECK(n > 200);
    const double bound = 0.5 * gamma * 0.525e-3 / 10e-3 * 2.0;
    CHECK(std::abs(e.xy + 0.5 * gamma) <= bound);
    CHECK(std::abs(e.xx) <= bound);
    CHECK(std::abs(e.yy) <= bound);
  }
}
