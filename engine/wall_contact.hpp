// A disk against a wall feature: the contact frame, the contact point and the kinematics the
// contact law needs, shared by the force pass and the measurements (world_contacts.cpp,
// world_energy.cpp, contact_samples.cpp).
#pragma once

#include <cmath>

#include "contact_law.hpp"
#include "walls.hpp"

namespace shearbox {

struct WallContactFrame {
  double nx, ny;  // unit normal from the disk's centre towards the wall
  double delta;   // overlap (unit: m)
  double ai;      // lever arm r - delta/2: the contact point lies mid-way through the overlap
  double cx, cy;  // contact point (unit: m)
  double rx, ry;  // contact point relative to the body's reference point (unit: m)
  ContactKinematics kin;
};

// (gdx, gdy): the feature's closest point relative to the disk's centre, owned and within the
// radius. The wall's velocity at the contact point includes its rotation (MODEL.md §3.5);
// R* = r and m* = m against a rigid wall. The body's pose and motion come as plain numbers (px,
// py its reference point, bvx, bvy, bw its velocity and spin) so that the wall law can gather
// them per contact from small arrays; the overload below takes the body and the feature.
inline WallContactFrame wall_contact_frame(double px, double py, double bvx, double bvy, double bw,
                                           double gdx, double gdy, double xi, double yi, double vxi,
                                           double vyi, double wi, double ri, double mi) {
  WallContactFrame w;
  const double dist = std::sqrt(gdx * gdx + gdy * gdy);
  w.nx = gdx / dist;
  w.ny = gdy / dist;
  w.delta = ri - dist;
  w.ai = ri - 0.5 * w.delta;
  w.cx = xi + w.ai * w.nx;
  w.cy = yi + w.ai * w.ny;
  w.rx = w.cx - px;
  w.ry = w.cy - py;
  const double dvx = bvx - bw * w.ry - vxi;
  const double dvy = bvy + bw * w.rx - vyi;
  w.kin.delta = w.delta;
  w.kin.r_star = ri;
  w.kin.m_star = mi;
  w.kin.vn = dvx * w.nx + dvy * w.ny;
  w.kin.vt = -dvx * w.ny + dvy * w.nx - wi * w.ai;
  return w;
}
inline WallContactFrame wall_contact_frame(const WallBody& body, const FeatureContact& g, double xi,
                                           double yi, double vxi, double vyi, double wi, double ri,
                                           double mi) {
  return wall_contact_frame(body.position.x, body.position.y, body.velocity.x, body.velocity.y,
                            body.omega, g.dx, g.dy, xi, yi, vxi, vyi, wi, ri, mi);
}

}  // namespace shearbox
