// Rigid wall bodies made of polylines (sawtooth platens, the lateral walls of the box halves).
//
// Design note. A disk touches a segment at the closest point on it, end points included
// (MODEL.md §3.5). Treating each segment on its own would give a disk sitting on a tooth tip two
// contacts (one per flank, both at the shared vertex), doubling the tip's stiffness. So a polyline
// is split into *features*: the open interior of each segment (a face) and each vertex. A face
// contact exists only when the closest point is strictly inside the segment; a vertex contact only
// when the disk centre lies in the vertex's own region, i.e. beyond the end of every segment that
// meets there. Each point of space then has exactly one closest feature per polyline side: a tooth
// tip (convex vertex) gives one contact, a valley (concave vertex) gives one per flank it touches.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vec2.hpp"

namespace shearbox {

struct Polyline {
  std::vector<Vec2> points;  // in the body's frame, relative to its reference point (unit: m)
  bool closed = false;       // last point joins the first
};

// A rigid body moved by prescribed velocity and spin (a servo may change them between steps).
struct WallBody {
  std::string name;
  Vec2 position;       // reference point in the world; moments are taken about it (unit: m)
  double angle = 0.0;  // rotation of the body frame (unit: rad, counter-clockwise)
  Vec2 velocity;       // (unit: m/s)
  double omega = 0.0;  // (unit: rad/s)
  std::vector<Polyline> polylines;

  // Accumulated by the last step: what the particles exert on the body.
  Vec2 force;                  // (unit: N)
  double moment = 0.0;         // about `position` (unit: N m)
  double stiffness_sum = 0.0;  // sum of kn over its contacts (unit: N/m), for servo gains
  double damping_sum = 0.0;    // sum of the normal dashpot coefficients (unit: N s/m), same
  std::int32_t contacts = 0;
};

// One feature of a polyline, in world coordinates, refreshed each step from its body's pose.
struct WallFeature {
  enum Kind : std::int32_t { face = 0, vertex = 1 };
  double ax, ay;    // face: start point; vertex: the point (unit: m)
  double ex, ey;    // face: end minus start; vertex: unused
  double inv_len2;  // face: 1 / |e|^2
  std::int32_t kind;
  std::int32_t body;
  // Face: its two end vertices. Vertex: incoming face (ends here) and outgoing face (starts
  // here), -1 where the polyline ends. Used for vertex regions and to carry contact history from
  // one feature to the next as a disk rolls over a tooth tip.
  std::int32_t adj[2];
};

// Closest-feature geometry of a disk against one feature: whether the feature owns the contact
// point, and the vector from the disk centre to the closest point.
struct FeatureContact {
  bool owns = false;
  double dx = 0.0, dy = 0.0;  // closest point minus centre
};

// Face: owns iff the projection parameter lies strictly inside (0, 1).
// Vertex: owns iff the centre is beyond the end of the incoming face and before the start of the
// outgoing face (its Voronoi region).
// Inline: the wall pass calls it once per entry per step, and returned through memory its
// result costs a failed store-to-load forwarding (docs/NUMERICS.md §9).
inline FeatureContact closest_on_feature(const std::vector<WallFeature>& all, std::int32_t k,
                                         double cx, double cy) {
  const WallFeature& f = all[static_cast<std::size_t>(k)];
  FeatureContact c;
  if (f.kind == WallFeature::face) {
    const double t = ((cx - f.ax) * f.ex + (cy - f.ay) * f.ey) * f.inv_len2;
    if (t <= 0.0 || t >= 1.0) return c;
    c.owns = true;
    c.dx = f.ax + t * f.ex - cx;
    c.dy = f.ay + t * f.ey - cy;
    return c;
  }
  const double dx = f.ax - cx, dy = f.ay - cy;
  // Incoming face runs a -> this vertex: the centre must project at t >= 1, i.e. (c - v).e >= 0.
  if (f.adj[0] >= 0) {
    const WallFeature& in = all[static_cast<std::size_t>(f.adj[0])];
    if (-(dx * in.ex + dy * in.ey) < 0.0) return c;
  }
  // Outgoing face runs this vertex -> b: the centre must project at t <= 0, i.e. (c - v).e <= 0.
  if (f.adj[1] >= 0) {
    const WallFeature& out = all[static_cast<std::size_t>(f.adj[1])];
    if (-(dx * out.ex + dy * out.ey) > 0.0) return c;
  }
  c.owns = true;
  c.dx = dx;
  c.dy = dy;
  return c;
}
// Distance from a point to the feature's point set (segment or vertex), whatever owns it: used by
// the neighbour search, which must not miss a feature that may come to own a contact.
double distance_to_feature(const WallFeature& f, double cx, double cy);

// The flattened features of all bodies, with their layout fixed at construction.
class WallSet {
 public:
  void add(WallBody body);
  std::vector<WallBody>& bodies() { return bodies_; }
  const std::vector<WallBody>& bodies() const { return bodies_; }
  const std::vector<WallFeature>& features() const { return features_; }
  // Recomputes feature coordinates from the bodies' poses.
  void update_features();
  // Advances body poses by dt with their velocities; returns the largest distance any point of
  // any body moved.
  double advance(double dt);
  void clear_loads();
  // Largest distance from a body's reference point to any of its points (unit: m).
  double reach(std::size_t body) const { return reach_[body]; }

 private:
  std::vector<WallBody> bodies_;
  std::vector<double> reach_;
  // Per feature: body-frame coordinates of its points (a for vertex/face start, b for face end).
  struct LocalFeature {
    Vec2 a, b;
  };
  std::vector<LocalFeature> local_;
  std::vector<WallFeature> features_;
  // Per body: the angle (its bits) its features were last turned to, its (cos, sin), whether
  // that was done at all, and whether the current update_features turns them again.
  struct Turn {
    std::uint64_t angle_bits = 0;
    Vec2 cs;
    bool done = false, stale = true;
  };
  std::vector<Turn> turned_;
  std::vector<Vec2> turned_a_;  // per feature: local a turned to its body's angle
  void turn_feature(std::size_t k, Vec2 cs);
};

}  // namespace shearbox
