// The energy accounts of the step (engine/world.hpp, stage 6) and the state energies: kinetic,
// and elastic in the contact springs (docs/NUMERICS.md §8).
#include <cmath>
#include <vector>

#include "contact_law.hpp"
#include "wall_contact.hpp"
#include "world.hpp"
#include "world_scratch.hpp"

namespace shearbox {

void World::account_energy() {
  // Work the walls do on the particles this step: minus the particles' load on each body
  // times the body's motion over the step (velocity, spin about its reference point).
  for (const WallBody& body : walls_.bodies())
    energy_.boundary_work -= (body.force.x * body.velocity.x + body.force.y * body.velocity.y +
                              body.moment * body.omega) *
                             dt_;
  for (const ThreadScratch& ts : scratch_) {
    energy_.normal_dissipation += ts.d_normal;
    energy_.tangential_dissipation += ts.d_tangential;
    energy_.rolling_dissipation += ts.d_rolling;
  }
}

double World::kinetic_energy() const {
  const Particles& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.inv_mass[i] == 0.0) continue;  // fixed particles do not move
    const double r = p.radius[i];
    e += 0.5 * p.mass[i] *
         (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + 0.5 * r * r * p.omega[i] * p.omega[i]);
  }
  return e;
}

double World::elastic_energy() const {
  // Hertz: U = (8/15) E* sqrt(R*) delta^(5/2) = (2/5) fn_el delta; Mindlin spring s^2 / (2 kt);
  // rolling spring m^2 / (2 kr), kr = kt R*^2 (MODEL.md §3.4, §8).
  if (stale_) return 0.0;
  const Particles& p = particles_;
  double e = 0.0;
  auto add = [&](const ContactCoefficients& c, double r_star, double delta, double s, double m) {
    const double a = std::sqrt(r_star * delta), kn = c.kn_coef * a, kt = c.kt_coef * a;
    e += 0.4 * (2.0 / 3.0) * kn * delta * delta + s * s / (2.0 * kt);
    if (rolling_) e += m * m / (2.0 * kt * r_star * r_star);
  };
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
      const std::uint32_t j = pairs_.other[k];
      const double rs = p.radius[i] + p.radius[j];
      const double d = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
      if (d >= rs) continue;
      add(pair_coef_, p.radius[i] * p.radius[j] / rs, rs - d, pairs_.ft[k],
          rolling_ ? pairs_.mr[k] : 0.0);
    }
  const std::vector<WallFeature>& features = walls_.features();
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = wall_pairs_.start[i]; k < wall_pairs_.start[i + 1]; ++k) {
      const FeatureContact g = closest_on_feature(
          features, static_cast<std::int32_t>(wall_pairs_.other[k]), p.x[i], p.y[i]);
      const double ri = p.radius[i], dist = std::hypot(g.dx, g.dy);
      if (!g.owns || dist >= ri) continue;
      add(wall_coef_, ri, ri - dist, wall_pairs_.touching[k] ? wall_pairs_.ft[k] : 0.0,
          rolling_ && wall_pairs_.touching[k] ? wall_pairs_.mr[k] : 0.0);
    }
  return e;
}

}  // namespace shearbox
