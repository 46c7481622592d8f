#include "walls.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "errors.hpp"

namespace shearbox {

double distance_to_feature(const WallFeature& f, double cx, double cy) {
  double px = f.ax, py = f.ay;
  if (f.kind == WallFeature::face) {
    const double t = std::clamp(((cx - f.ax) * f.ex + (cy - f.ay) * f.ey) * f.inv_len2, 0.0, 1.0);
    px += t * f.ex;
    py += t * f.ey;
  }
  // As the force pass measures it (wall_contact.hpp), not std::hypot: the list builds call this
  // for every disk near a feature, serially, and hypot's care for overflow costs about twice.
  const double dx = px - cx, dy = py - cy;
  return std::sqrt(dx * dx + dy * dy);
}

void WallSet::add(WallBody body) {
  const auto b = static_cast<std::int32_t>(bodies_.size());
  double reach = 0.0;
  for (const Polyline& line : body.polylines) {
    const std::size_t n = line.points.size();
    if (n < 2) throw InvalidSetup("wall body '" + body.name + "': a polyline needs >= 2 points");
    const std::size_t segments = line.closed ? n : n - 1;
    const auto first_face = static_cast<std::int32_t>(features_.size());
    const auto first_vertex = first_face + static_cast<std::int32_t>(segments);
    for (std::size_t s = 0; s < segments; ++s) {
      const Vec2 a = line.points[s], e = line.points[(s + 1) % n];
      if (norm(e - a) == 0.0)
        throw InvalidSetup("wall body '" + body.name + "': zero-length segment");
      WallFeature f{};
      f.kind = WallFeature::face;
      f.body = b;
      f.adj[0] = first_vertex + static_cast<std::int32_t>(s);
      f.adj[1] = first_vertex + static_cast<std::int32_t>((s + 1) % n);
      features_.push_back(f);
      local_.push_back({a, e});
    }
    for (std::size_t v = 0; v < n; ++v) {
      WallFeature f{};
      f.kind = WallFeature::vertex;
      f.body = b;
      const bool has_in = line.closed || v > 0;
      const bool has_out = line.closed || v + 1 < n;
      f.adj[0] =
          has_in ? first_face + static_cast<std::int32_t>((v + segments - 1) % segments) : -1;
      f.adj[1] = has_out ? first_face + static_cast<std::int32_t>(v % segments) : -1;
      features_.push_back(f);
      local_.push_back({line.points[v], line.points[v]});
      reach = std::max(reach, norm(line.points[v]));
    }
  }
  bodies_.push_back(std::move(body));
  reach_.push_back(reach);
  update_features();
}

void WallSet::update_features() {
  // This runs every step, serially between the threaded passes, and sawtooth platens have
  // hundreds of features. So one cosine and sine per body, not two per feature; and a body's
  // turned geometry (its features' offsets from its reference point, face vectors, 1 / |e|^2)
  // is redone only when its angle has changed since (the platens of a shear box only translate):
  // the same angle's bits give the same values, so the features come out as if redone each time.
  turned_.resize(bodies_.size());
  turned_a_.resize(features_.size());
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const auto bits = std::bit_cast<std::uint64_t>(bodies_[b].angle);
    Turn& turn = turned_[b];
    turn.stale = !turn.done || turn.angle_bits != bits;
    if (!turn.stale) continue;
    turn = {bits, {std::cos(bodies_[b].angle), std::sin(bodies_[b].angle)}, true, true};
  }
  for (std::size_t k = 0; k < features_.size(); ++k) {
    WallFeature& f = features_[k];
    const Turn& turn = turned_[static_cast<std::size_t>(f.body)];
    if (turn.stale) turn_feature(k, turn.cs);
    const Vec2 a = bodies_[static_cast<std::size_t>(f.body)].position + turned_a_[k];
    f.ax = a.x;
    f.ay = a.y;
  }
}

void WallSet::turn_feature(std::size_t k, Vec2 cs) {
  WallFeature& f = features_[k];
  turned_a_[k] = rotate(local_[k].a, cs);
  if (f.kind == WallFeature::face) {
    const Vec2 e = rotate(local_[k].b - local_[k].a, cs);
    f.ex = e.x;
    f.ey = e.y;
    f.inv_len2 = 1.0 / dot(e, e);
  }
}

double WallSet::advance(double dt) {
  double moved = 0.0;
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    WallBody& body = bodies_[b];
    body.position = body.position + dt * body.velocity;
    body.angle += body.omega * dt;
    moved = std::max(moved, norm(dt * body.velocity) + std::abs(body.omega * dt) * reach_[b]);
  }
  return moved;
}

void WallSet::clear_loads() {
  for (WallBody& body : bodies_) {
    body.force = {};
    body.moment = 0.0;
    body.stiffness_sum = 0.0;
    body.damping_sum = 0.0;
    body.contacts = 0;
  }
}

}  // namespace shearbox
