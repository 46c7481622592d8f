// Polyline walls: one contact at a convex vertex (tooth tip), one per flank in a concave valley,
// end points of lone segments, moving bodies and their load accumulation. MODEL.md §3.5.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/world.hpp"
#include "support.hpp"

using namespace shearbox;
using namespace shearbox::test;

namespace {
constexpr double kR = 0.5e-3;

// One short fixed step: forces at the placed overlap.
WorldConfig config() { return small_world(1e-8); }

// Hertz force of a disk on a rigid wall at overlap delta (MODEL.md §3.5: R* = r, E*_wall).
double hertz_wall(const Material& m, double delta) {
  const double e_star = youngs_modulus(m) / (1.0 - m.poisson * m.poisson);
  return 4.0 / 3.0 * e_star * std::sqrt(kR) * std::pow(delta, 1.5);
}

struct Probe {
  std::int64_t contacts;
  Vec2 force;  // on the wall body
};

Probe press(const WallBody& body, Vec2 centre) {
  World w(config(), glass(0.5, 0.0));
  w.walls().add(body);
  w.add_particle(centre, kR);
  w.particles().fix(0);
  w.step();
  return {w.last_step().wall_contacts, w.walls().bodies()[0].force};
}

// A sawtooth: teeth of height h and pitch 2h along x, tips pointing up (+y).
WallBody sawtooth(int teeth, double h) {
  WallBody b;
  b.name = "platen";
  Polyline line;
  for (int k = 0; k <= 2 * teeth; ++k)
    line.points.push_back({static_cast<double>(k) * h, (k % 2 == 1) ? h : 0.0});
  b.polylines.push_back(line);
  return b;
}
}  // namespace

TEST_CASE("a disk pressed onto a tooth tip gets one contact, like a lone segment end") {
  const double h = 0.7e-3, delta = 2e-6;
  const Material m = glass(0.5, 0.0);
  const WallBody teeth = sawtooth(3, h);
  // Tip of the first tooth at (h, h); press straight down from above.
  const Probe tip = press(teeth, {h, h + kR - delta});
  CHECK(tip.contacts == 1);
  CHECK(rel_err(-tip.force.y, hertz_wall(m, delta)) < 1e-9);
  CHECK(std::abs(tip.force.x) < 1e-9 * std::abs(tip.force.y));
  // The same overlap past the free end of a lone horizontal segment.
  const Probe end = press(segment_wall({-0.01, 0.0}, {0.0, 0.0}), {kR - delta, 0.0});
  CHECK(end.contacts == 1);
  CHECK(rel_err(-end.force.x, hertz_wall(m, delta)) < 1e-9);  // the disk pushes it to -x
  CHECK(rel_err(-end.force.x, -tip.force.y) < 1e-12);
  // Pressed at an angle within the tip's region, the force still points from the tip.
  const double a = 0.3;  // the tip region spans +-45 degrees about the vertical here
  const Probe oblique =
      press(teeth, {h + (kR - delta) * std::sin(a), h + (kR - delta) * std::cos(a)});
  CHECK(oblique.contacts == 1);
  CHECK(rel_err(std::hypot(oblique.force.x, oblique.force.y), hertz_wall(m, delta)) < 1e-9);
}

TEST_CASE("a disk resting in a valley against both flanks gets one contact per flank") {
  const double h = 0.7e-3, delta = 3e-6;
  const Material m = glass(0.5, 0.0);
  const WallBody teeth = sawtooth(3, h);
  // Valley at (2h, 0) between flanks at +-45 degrees; the disk sits on the bisector.
  const double dist_to_flank = kR - delta;
  const Probe valley = press(teeth, {2.0 * h, dist_to_flank * std::sqrt(2.0)});
  CHECK(valley.contacts == 2);
  // Two flank forces of equal size at +-45 degrees: the net is vertical, sqrt(2) x one force.
  CHECK(rel_err(-valley.force.y, std::sqrt(2.0) * hertz_wall(m, delta)) < 1e-9);
  CHECK(std::abs(valley.force.x) < 1e-6 * std::abs(valley.force.y));
  // On the middle of a flank of a tooth much larger than the disk: one contact.
  const double big = 4e-3;
  const Probe flank = press(sawtooth(3, big), {1.5 * big + dist_to_flank / std::sqrt(2.0),
                                               0.5 * big + dist_to_flank / std::sqrt(2.0)});
  CHECK(flank.contacts == 1);
}

TEST_CASE("a closed polyline handles the vertex where it closes like any other") {
  WallBody square;
  square.name = "square";
  square.polylines.push_back({{{0, 0}, {0.01, 0}, {0.01, 0.01}, {0, 0.01}}, true});
  const double delta = 2e-6;
  // Outside the first vertex (0, 0), on its diagonal.
  const double s = (kR - delta) / std::sqrt(2.0);
  const Probe corner = press(square, {-s, -s});
  CHECK(corner.contacts == 1);
  CHECK(rel_err(std::hypot(corner.force.x, corner.force.y), hertz_wall(glass(), delta)) < 1e-9);
}

TEST_CASE("moving and rotating wall bodies: velocity at the contact point and loads") {
  // A platen spinning about its centre presses on two held disks, one on each side of the
  // centre: at x = +8 mm the wall surface moves up into its disk at omega x, at x = -8 mm it
  // moves away. The normal dashpot sees exactly that velocity: Fn = Fn_el -+ c_n omega |x|.
  const double beta = 0.5, omega = 0.01, arm = 0.008, delta = 2e-6;
  for (double side : {+1.0, -1.0}) {
    CAPTURE(side);
    World w(config(), glass(0.5, beta));
    WallBody platen = segment_wall({-0.01, 0.0}, {0.01, 0.0}, "platen");
    platen.omega = omega;
    w.walls().add(platen);
    w.add_particle({side * arm, kR - delta}, kR);
    w.particles().fix(0);
    w.step();
    const WallBody& b = w.walls().bodies()[0];
    const Material& m = w.material();
    const double e_star = youngs_modulus(m) / (1.0 - m.poisson * m.poisson);
    const double kn = 2.0 * e_star * std::sqrt(kR * delta);
    const double c_n = 2.0 * beta * std::sqrt(disk_mass(w, kR) * kn);
    const double vn = -side * omega * arm;  // relative normal velocity, > 0 separating
    const double fn = hertz_wall(m, delta) - c_n * vn;
    CHECK(b.contacts == 1);
    CHECK(rel_err(-b.force.y, fn) < 1e-9);
    CHECK(rel_err(b.stiffness_sum, kn) < 1e-12);
    // Moment about the centre: the contact point sits at (x, ~0), so M = x Fy - y Fx.
    CHECK(rel_err(b.moment, side * arm * b.force.y) < 1e-3);
    CHECK(b.angle == doctest::Approx(omega * 1e-8).scale(0.0));
  }
}

TEST_CASE("a disk sliding over a tooth tip keeps its tangential spring") {
  // A held disk is moved on an arc around the convex vertex of a shallow roof, from the region
  // of the left face through the vertex's region to the right face. The contact passes face ->
  // vertex -> face; the spring must carry over, so once slipping the tangential force stays at
  // the Coulomb limit throughout instead of dropping to zero and rebuilding at each hand-over.
  const double mu = 0.4, delta = 2e-6, arm = kR - delta, speed = 0.01;  // m/s along the arc
  WorldConfig c = config();
  c.time_step.fixed = 0.0;
  // No dashpot: the spring alone must carry the force, so a reset would show at once.
  World w(c, glass(mu, 0.0));
  WallBody roof;
  roof.name = "roof";
  roof.polylines.push_back({{{-0.005, -0.0005}, {0.0, 0.0}, {0.005, -0.0005}}, false});
  w.walls().add(roof);
  const double phi_b = std::atan(0.1);  // face normals lean +-phi_b from the vertical
  double phi = -0.15;
  w.add_particle({arm * std::sin(phi), arm * std::cos(phi)}, kR);
  auto& p = w.particles();
  p.fix(0);
  bool slipping = false;
  double min_ratio = 1e9, max_ratio = 0.0;
  int regions_seen = 0, last_region = -1;
  while (phi < 0.15) {
    p.x[0] = arm * std::sin(phi);
    p.y[0] = arm * std::cos(phi);
    p.vx[0] = speed * std::cos(phi);
    p.vy[0] = -speed * std::sin(phi);
    // Normal of the owning feature, from the wall towards the disk.
    const double phi_n = std::clamp(phi, -phi_b, phi_b);
    w.invalidate();
    w.step();
    phi += speed * w.dt() / arm;
    const int region = phi_n <= -phi_b ? 0 : (phi_n >= phi_b ? 2 : 1);
    if (region != last_region) ++regions_seen;
    last_region = region;
    const WallBody& b = w.walls().bodies()[0];
    REQUIRE(b.contacts == 1);
    const double fn = -(b.force.x * std::sin(phi_n) + b.force.y * std::cos(phi_n));
    const double ft = std::abs(b.force.x * std::cos(phi_n) - b.force.y * std::sin(phi_n));
    if (ft > 0.999 * mu * fn) slipping = true;
    if (slipping) {
      min_ratio = std::min(min_ratio, ft / fn);
      max_ratio = std::max(max_ratio, ft / fn);
    }
  }
  CHECK(regions_seen == 3);
  CHECK(slipping);
  CHECK(min_ratio > 0.98 * mu);
  CHECK(max_ratio < 1.0001 * mu);
}

TEST_CASE("features follow their body's pose whether it turns, stops turning or turns back") {
  // WallSet::update_features turns a body's features only when its angle changed since the last
  // call: the features must still be those of a body set up at that pose from the start.
  const auto fresh = [](Vec2 position, double angle) {
    WallSet s;
    WallBody b = sawtooth(3, 0.5e-3);
    b.position = position;
    b.angle = angle;
    s.add(b);
    return s.features();
  };
  const auto same = [](const std::vector<WallFeature>& a, const std::vector<WallFeature>& b) {
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CAPTURE(k);
      CHECK(a[k].ax == b[k].ax);
      CHECK(a[k].ay == b[k].ay);
      if (a[k].kind != WallFeature::face) continue;
      CHECK(a[k].ex == b[k].ex);
      CHECK(a[k].ey == b[k].ey);
      CHECK(a[k].inv_len2 == b[k].inv_len2);
    }
  };
  WallSet walls;
  walls.add(sawtooth(3, 0.5e-3));
  WallBody& body = walls.bodies()[0];
  const struct {
    Vec2 position;
    double angle;
  } poses[] = {{{1e-3, 0.0}, 0.0}, {{1e-3, 2e-3}, 0.3}, {{2e-3, 2e-3}, 0.3}, {{2e-3, 0.0}, 0.0}};
  for (const auto& pose : poses) {
    CAPTURE(pose.angle);
    body.position = pose.position;
    body.angle = pose.angle;
    walls.update_features();
    same(walls.features(), fresh(pose.position, pose.angle));
  }
}
