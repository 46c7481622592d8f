#include "window_stress.hpp"

#include <algorithm>
#include <cmath>

namespace shearbox {

Sym2 average_stress(const std::vector<ContactSample>& contacts, const Window& window,
                    double thickness) {
  double sxx = 0.0, syy = 0.0, sxy = 0.0, syx = 0.0;
  for (const ContactSample& c : contacts) {
    if (!window.contains(c.point)) continue;
    // The force on i is -fn n + ft t, so i exerts fn n - ft t on its partner; t = (-n.y, n.x).
    const double fx = c.fn * c.normal.x + c.ft * c.normal.y;
    const double fy = c.fn * c.normal.y - c.ft * c.normal.x;
    sxx += fx * c.branch.x;
    syy += fy * c.branch.y;
    sxy += fx * c.branch.y;
    syx += fy * c.branch.x;
  }
  const double inv_v = 1.0 / (window.area() * thickness);
  return {sxx * inv_v, syy * inv_v, 0.5 * (sxy + syx) * inv_v};
}

StressState stress_state(const Sym2& sigma) {
  StressState st;
  st.sigma = sigma;
  const Principal p = principal(sigma);
  st.sigma1 = p.major;
  st.sigma2 = p.minor;
  st.angle1 = p.angle;
  st.s = 0.5 * (p.major + p.minor);
  st.t = 0.5 * (p.major - p.minor);
  st.ratio_ps = st.s != 0.0 ? st.t / st.s : 0.0;
  st.ratio_ds = sigma.yy != 0.0 ? sigma.xy / sigma.yy : 0.0;
  st.phi_ps = std::asin(std::clamp(st.ratio_ps, -1.0, 1.0));
  st.phi_ds = std::atan(st.ratio_ds);
  st.beta =
      st.t > 0.0 ? std::asin(std::clamp((sigma.xx - sigma.yy) / (2.0 * st.t), -1.0, 1.0)) : 0.0;
  return st;
}

}  // namespace shearbox
