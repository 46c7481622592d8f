// World::contact_samples: the contact forces of the current state, for the window measurements
// (MODEL.md §7.1, §7.4). The same contact law as the step (contact_law.hpp) evaluated with a
// zero time increment, so the tangential springs are those the last step left and nothing in
// the world changes.
#include <cmath>

#include "contact_law.hpp"
#include "wall_contact.hpp"
#include "world.hpp"

namespace shearbox {

void World::contact_samples(std::vector<ContactSample>& out) const {
  out.clear();
  const Particles& p = particles_;
  if (stale_) return;  // no step yet: no lists, no contacts
  // The dashpots as the step applies them (implicit, on the split masses).
  const auto side = [this](std::size_t i) {
    return DashpotSide{dashpot_translation_[i], dashpot_rotation_[i]};
  };
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
      const std::uint32_t j = pairs_.other[k];
      const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], rs = p.radius[i] + p.radius[j];
      const double d2 = dx * dx + dy * dy;
      if (d2 >= rs * rs) continue;
      const double d = std::sqrt(d2), nx = dx / d, ny = dy / d, delta = rs - d;
      const double ai = p.radius[i] - 0.5 * delta, aj = p.radius[j] - 0.5 * delta;
      const double dvx = p.vx[j] - p.vx[i], dvy = p.vy[j] - p.vy[i];
      ContactKinematics kin;
      kin.delta = delta;
      kin.r_star = p.radius[i] * p.radius[j] / rs;
      kin.m_star = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
      kin.vn = dvx * nx + dvy * ny;
      kin.vt = -dvx * ny + dvy * nx - (p.omega[i] * ai + p.omega[j] * aj);
      double spring = pairs_.ft[k];
      const ContactForce f =
          hertz_mindlin(pair_coef_, kin, 0.0, dashpot_weights(dt_, side(i), side(j)), spring);
      out.push_back({i,
                     static_cast<std::int32_t>(j),
                     {p.x[i] + ai * nx, p.y[i] + ai * ny},
                     {nx, ny},
                     {dx, dy},
                     f.fn,
                     f.ft});
    }
  }
  const std::vector<WallFeature>& features = walls_.features();
  const std::vector<WallBody>& bodies = walls_.bodies();
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = wall_pairs_.start[i]; k < wall_pairs_.start[i + 1]; ++k) {
      const FeatureContact g = closest_on_feature(
          features, static_cast<std::int32_t>(wall_pairs_.other[k]), p.x[i], p.y[i]);
      const double ri = p.radius[i];
      if (!g.owns || g.dx * g.dx + g.dy * g.dy >= ri * ri) continue;
      const std::int32_t b = features[wall_pairs_.other[k]].body;
      const WallBody& body = bodies[static_cast<std::size_t>(b)];
      const WallContactFrame w =
          wall_contact_frame(body, g, p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], ri, p.mass[i]);
      // A contact handed from a face to a vertex this step keeps its spring on the entry that
      // owned it; an entry that was not touching starts from zero, as the step would.
      double spring = wall_pairs_.touching[k] ? wall_pairs_.ft[k] : 0.0;
      const ContactForce f =
          hertz_mindlin(wall_coef_, w.kin, 0.0, dashpot_weights(dt_, side(i), {0.0, 0.0}), spring);
      out.push_back(
          {i, -1 - b, {w.cx, w.cy}, {w.nx, w.ny}, {w.ai * w.nx, w.ai * w.ny}, f.fn, f.ft});
    }
  }
}

}  // namespace shearbox
