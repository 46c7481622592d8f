#include "plots/axes.hpp"

#include <charconv>
#include <cmath>

#include "plots/svg.hpp"

namespace shearbox::plots {

Ticks nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) lo = 0.0, hi = 1.0;
  if (hi - lo <= 1e-12 * std::max(1.0, std::fabs(hi))) {
    const double pad = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / mag;
  const double nice = m <= 1.0 ? 1.0 : m <= 2.0 ? 2.0 : m <= 5.0 ? 5.0 : 10.0;
  Ticks t;
  t.step = nice * mag;
  // Data within 1e-4 of a step past a tick (a record at 1.5000018 mm) does not open a further
  // step; the range still takes it in, a fraction of a pixel past the end tick.
  const double eps = 1e-4 * t.step;
  const double first = std::floor((lo + eps) / t.step);
  const double last = std::ceil((hi - eps) / t.step);
  t.lo = std::min(first * t.step, lo);
  t.hi = std::max(last * t.step, hi);
  for (double k = first; k <= last + 0.5; k += 1.0) t.values.push_back(k * t.step);
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + 1e-9)));
  return t;
}

std::string tick_label(double v, int decimals) {
  char buf[64];
  const auto [end, ec] =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  std::string s(buf, ec == std::errc() ? end : buf);
  // "-0.0" -> "0.0": a rounded zero has no sign.
  if (!s.empty() && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  // The typographic minus reads better than a hyphen in print.
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

void Extent::add(double v) {
  if (!std::isfinite(v)) return;
  if (empty()) {
    lo = hi = v;
    return;
  }
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

Extent extent_of(const std::vector<double>& v) {
  Extent e;
  for (const double x : v) e.add(x);
  return e;
}

std::string exact(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ec == std::errc() ? end : buf);
}

}  // namespace shearbox::plots
