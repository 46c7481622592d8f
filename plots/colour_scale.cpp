#include "plots/colour_scale.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace shearbox::plots {

std::string viridis(double t) {
  static constexpr unsigned char kAnchors[9][3] = {{68, 1, 84},    {72, 40, 120},  {62, 73, 137},
                                                   {49, 104, 142}, {38, 130, 142}, {31, 158, 137},
                                                   {53, 183, 121}, {110, 206, 88}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 8.0;
  const int k = std::min(7, static_cast<int>(t));
  const double f = t - k;
  char out[8];
  int c[3];
  for (int i = 0; i < 3; ++i)
    c[i] =
        static_cast<int>(std::lround(kAnchors[k][i] + f * (kAnchors[k + 1][i] - kAnchors[k][i])));
  std::snprintf(out, sizeof out, "#%02x%02x%02x", c[0], c[1], c[2]);
  return out;
}

}  // namespace shearbox::plots
