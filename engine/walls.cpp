#include "walls.hpp"

#include <algorithm>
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
  return std::hypot(px - cx, py - cy);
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
  // One cosine and sine per body, not two per feature: this runs every step, and a sawtooth
  // platen has hundreds of features.
  rotation_.resize(bodies_.size());
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    rotation_[b] = {std::cos(bodies_[b].angle), std::sin(bodies_[b].angle)};
  for (std::size_t k = 0; k < features_.size(); ++k) {
    WallFeature& f = features_[k];
    const WallBody& body = bodies_[static_cast<std::size_t>(f.body)];
    const Vec2 cs = rotation_[static_cast<std::size_t>(f.body)];
    const Vec2 a = body.position + rotate(local_[k].a, cs);
    f.ax = a.x;
    f.ay = a.y;
    if (f.kind == WallFeature::face) {
      const Vec2 e = rotate(local_[k].b - local_[k].a, cs);
      f.ex = e.x;
      f.ey = e.y;
      f.inv_len2 = 1.0 / dot(e, e);
    }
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
