// MODEL.md §7.1: the window stress of eq. 1 and principal values, against tensors built by hand.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "analysis/window_stress.hpp"

using namespace shearbox;

namespace {
ContactSample pair_contact(Vec2 point, Vec2 n, double length, double fn, double ft) {
  return {0, 1, point, n, length * n, fn, ft};
}
}  // namespace

TEST_CASE("eq. 1: a few contacts with chosen forces and branch vectors give the exact tensor") {
  const double s = std::sqrt(0.5);
  std::vector<ContactSample> c = {
      pair_contact({0.1, 0.0}, {1.0, 0.0}, 2e-3, 10.0, 0.0),  // fn along x
      pair_contact({0.2, 0.1}, {0.0, 1.0}, 1e-3, 4.0, 2.0),   // fn along y, shear on i along -x
      pair_contact({0.3, 0.0}, {s, s}, 1.5e-3, 6.0, -1.0),
      pair_contact({5.0, 5.0}, {1.0, 0.0}, 1e-3, 1e6, 0.0),         // outside the window: ignored
      {2, -2, {0.4, -0.1}, {0.0, -1.0}, {0.0, -0.3e-3}, 3.0, 0.0},  // a wall contact
  };
  const Window w{0.0, 0.5, -0.2, 0.2};
  const double b = 0.01, v = w.area() * b;
  // By hand: f (on the partner) = fn n - ft t, t = (-n.y, n.x); sigma = sum f (x) l / V.
  double sxx = 10.0 * 2e-3, syy = 4.0 * 1e-3, sxy = 0.0;
  // contact 2: n = (0,1), t = (-1,0): f = (2, 4), l = (0, 1e-3): f_x l_y = 2e-3, f_y l_x = 0
  sxy += 0.5 * (2.0 * 1e-3 + 0.0);
  // contact 3: n = (s,s), t = (-s,s): f = 6 (s,s) + 1 (-s,s) = (5s, 7s), l = 1.5e-3 (s,s)
  sxx += 5 * s * 1.5e-3 * s;
  syy += 7 * s * 1.5e-3 * s;
  sxy += 0.5 * (5 * s * 1.5e-3 * s + 7 * s * 1.5e-3 * s);
  // wall contact: n = (0,-1), f = (0,-3), l = (0,-0.3e-3)
  syy += 3.0 * 0.3e-3;
  const Sym2 sigma = average_stress(c, w, b);
  CHECK(sigma.xx == doctest::Approx(sxx / v).epsilon(1e-12));
  CHECK(sigma.yy == doctest::Approx(syy / v).epsilon(1e-12));
  CHECK(sigma.xy == doctest::Approx(sxy / v).epsilon(1e-12));
}

TEST_CASE("principal values and directions of constructed tensors are exact") {
  // sigma = R diag(s1, s2) R^T with the major axis at angle a.
  for (double a_deg : {-80.0, -45.0, 0.0, 30.0, 60.0, 90.0}) {
    const double a = a_deg * std::numbers::pi / 180.0, s1 = 300.0, s2 = 100.0;
    const double c = std::cos(a), s = std::sin(a);
    const Sym2 t{s1 * c * c + s2 * s * s, s1 * s * s + s2 * c * c, (s1 - s2) * s * c};
    const StressState st = stress_state(t);
    CHECK(st.sigma1 == doctest::Approx(s1).epsilon(1e-12));
    CHECK(st.sigma2 == doctest::Approx(s2).epsilon(1e-12));
    const double expect = a_deg == -90.0 ? 90.0 : a_deg;
    CHECK(st.angle1 * 180.0 / std::numbers::pi == doctest::Approx(expect).epsilon(1e-12));
    CHECK(st.ratio_ps == doctest::Approx(0.5).epsilon(1e-12));  // (300-100)/(300+100)
    CHECK(st.ratio_ds == doctest::Approx(t.xy / t.yy).epsilon(1e-12));
    // beta: sin(beta) = (sxx - syy) / (2t) = cos(2a)
    CHECK(std::sin(st.beta) == doctest::Approx(std::cos(2.0 * a)).epsilon(1e-9));
  }
}
