// Symmetric 2x2 tensors (stress, strain and their increments) and their principal values.
#pragma once

#include <cmath>
#include <numbers>

namespace shearbox {

struct Sym2 {
  double xx = 0.0, yy = 0.0, xy = 0.0;
};

inline Sym2 operator+(Sym2 a, Sym2 b) { return {a.xx + b.xx, a.yy + b.yy, a.xy + b.xy}; }
inline Sym2 operator-(Sym2 a, Sym2 b) { return {a.xx - b.xx, a.yy - b.yy, a.xy - b.xy}; }
inline Sym2 operator*(double s, Sym2 a) { return {s * a.xx, s * a.yy, s * a.xy}; }

struct Principal {
  double major = 0.0, minor = 0.0;  // major >= minor
  double angle = 0.0;               // direction of the major value, in (-pi/2, pi/2] (unit: rad)
};

// Mohr's circle: centre (xx + yy)/2, radius sqrt(((xx - yy)/2)^2 + xy^2); the major direction at
// half the angle of (xx - yy, 2 xy).
inline Principal principal(const Sym2& t) {
  const double c = 0.5 * (t.xx + t.yy), h = 0.5 * (t.xx - t.yy);
  const double r = std::hypot(h, t.xy);
  double angle = 0.5 * std::atan2(t.xy, h);  // in [-pi/2, pi/2]
  if (angle <= -0.5 * std::numbers::pi) angle += std::numbers::pi;
  return {c + r, c - r, angle};
}

// An angle between two directions (axes, not vectors), wrapped into (-pi/2, pi/2].
inline double wrap_axis_angle(double a) {
  const double pi = std::numbers::pi;
  a = std::fmod(a, pi);
  if (a > 0.5 * pi) a -= pi;
  if (a <= -0.5 * pi) a += pi;
  return a;
}

inline double deg(double rad) { return rad * (180.0 / std::numbers::pi); }
inline double rad(double deg) { return deg * (std::numbers::pi / 180.0); }

}  // namespace shearbox
