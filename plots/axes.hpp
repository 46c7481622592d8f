// Linear axes of the plots: "nice" ticks (1, 2 or 5 times a power of ten) over a range that
// covers the data, and the map from data to pixels.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace shearbox::plots {

// Data [d0, d1] onto pixels [p0, p1] (p1 < p0 for a y axis, whose pixels grow downwards).
struct Scale {
  double d0 = 0.0, d1 = 1.0, p0 = 0.0, p1 = 1.0;
  double operator()(double v) const { return p0 + (v - d0) / (d1 - d0) * (p1 - p0); }
};

struct Ticks {
  double lo = 0.0, hi = 1.0;  // the axis range: whole steps (or the data, a hair beyond one)
  double step = 0.2;
  std::vector<double> values;  // the ticks: whole multiples of step from lo to hi
  int decimals = 1;            // for the labels: enough to tell neighbouring ticks apart
};

// Ticks over [lo, hi] with about `target` intervals. An empty or degenerate range (lo == hi, or
// no finite data) is widened around its value so the axis still has a length.
Ticks nice_ticks(double lo, double hi, int target = 5);

// The label of a tick value at the axis's decimals ("-0" written as "0").
std::string tick_label(double v, int decimals);

// Finite minimum and maximum of values (NaN and infinities ignored); {NaN, NaN} when none.
struct Extent {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  bool empty() const { return !(lo <= hi); }
  void add(double v);
};
Extent extent_of(const std::vector<double>& v);

// The shortest text that reads back as the same double (data attributes for tests and tools).
std::string exact(double v);

}  // namespace shearbox::plots
