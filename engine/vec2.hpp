// Small 2D vector value type for geometry outside the hot loops (the loops work on raw arrays).
#pragma once

#include <cmath>

namespace shearbox {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
// z-component of the 3D cross product (a, 0) x (b, 0).
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) { return std::sqrt(dot(a, a)); }
// a rotated by +90 degrees: the tangent t = perp(n) of a contact frame.
inline Vec2 perp(Vec2 a) { return {-a.y, a.x}; }
// a rotated by the angle whose cosine and sine are cs.x and cs.y (callers that turn many
// points by one angle take its cosine and sine once).
inline Vec2 rotate(Vec2 a, Vec2 cs) { return {cs.x * a.x - cs.y * a.y, cs.y * a.x + cs.x * a.y}; }

}  // namespace shearbox
