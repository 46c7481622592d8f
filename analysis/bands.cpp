#include "bands.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace shearbox {

StrainFieldSnapshot strain_field_snapshot(const StrainGrid& grid, const ParticleState& current,
                                          double displacement) {
  StrainFieldSnapshot s;
  s.displacement = displacement;
  s.grid = grid.grid();
  std::vector<double> ux, uy;
  grid.displacement(current, ux, uy);
  const Gradient h = displacement_gradient(s.grid, ux, uy);
  const std::size_t n = s.grid.size();
  s.e12.resize(n);
  s.volumetric.resize(n);
  s.deviatoric.resize(n);
  for (std::size_t g = 0; g < n; ++g) {
    const Sym2 e = green_strain(h, g);
    const Principal p = principal(e);
    s.e12[g] = e.xy;
    s.volumetric[g] = p.major + p.minor;
    s.deviatoric[g] = p.major - p.minor;
  }
  return s;
}

namespace {

// Where a straight line through (y0, v0) and (y1, v1) crosses `level`.
double crossing(double y0, double v0, double y1, double v1, double level) {
  return v1 == v0 ? 0.5 * (y0 + y1) : y0 + (level - v0) / (v1 - v0) * (y1 - y0);
}

}  // namespace

BandSnapshot detect_band(const StrainFieldSnapshot& f, double half_height) {
  BandSnapshot b;
  b.displacement = f.displacement;
  const GridSpec& g = f.grid;
  int j_lo = g.ny, j_hi = -1;
  for (int j = 0; j < g.ny; ++j) {
    if (std::abs(g.y0 + j * g.dy) > half_height) continue;
    j_lo = std::min(j_lo, j);
    j_hi = std::max(j_hi, j);
  }
  if (j_hi - j_lo < 2) return b;
  std::vector<double> column;
  std::size_t localised = 0;
  for (int i = 0; i < g.nx; ++i) {
    column.clear();
    for (int j = j_lo; j <= j_hi; ++j)
      column.push_back(f.deviatoric[static_cast<std::size_t>(j * g.nx + i)]);
    const auto top = std::max_element(column.begin(), column.end());
    const int k = static_cast<int>(top - column.begin());
    const double peak = *top;
    std::vector<double> sorted = column;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double median = sorted[sorted.size() / 2];
    BandColumnProfile c;
    c.x = g.x0 + i * g.dx;
    c.peak = peak;
    auto y_of = [&](int kk) { return g.y0 + (j_lo + kk) * g.dy; };
    // Peak height refined by the parabola through the peak and its neighbours.
    c.y_peak = y_of(k);
    const int last = static_cast<int>(column.size()) - 1;
    if (k > 0 && k < last) {
      const double a = column[static_cast<std::size_t>(k - 1)], m = peak,
                   z = column[static_cast<std::size_t>(k + 1)];
      const double den = a - 2.0 * m + z;
      if (den < 0.0) c.y_peak += 0.5 * (a - z) / den * g.dy;
    }
    // Width at half the peak, the two crossings interpolated between grid rows.
    const double half = 0.5 * peak;
    int lo = k, hi = k;
    while (lo > 0 && column[static_cast<std::size_t>(lo - 1)] > half) --lo;
    while (hi < last && column[static_cast<std::size_t>(hi + 1)] > half) ++hi;
    const double y_lo = lo > 0 ? crossing(y_of(lo - 1), column[static_cast<std::size_t>(lo - 1)],
                                          y_of(lo), column[static_cast<std::size_t>(lo)], half)
                               : y_of(lo);
    const double y_hi = hi < last
                            ? crossing(y_of(hi), column[static_cast<std::size_t>(hi)], y_of(hi + 1),
                                       column[static_cast<std::size_t>(hi + 1)], half)
                            : y_of(hi);
    c.width = y_hi - y_lo;
    c.localised = peak > 0.0 && peak >= kLocalisationRatio * std::max(median, 0.0);
    if (c.localised) ++localised;
    b.columns.push_back(c);
  }
  b.localised_fraction = static_cast<double>(localised) / static_cast<double>(b.columns.size());
  b.spans = b.localised_fraction >= kSpanFraction;
  if (localised < 3) return b;
  // Line y = c0 + c1 x and parabola y = q0 + q1 x + q2 x^2 through the localised peaks.
  const auto n = static_cast<Eigen::Index>(localised);
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd y(n);
  std::vector<double> widths;
  double x_min = 1e300, x_max = -1e300;
  Eigen::Index r = 0;
  for (const BandColumnProfile& c : b.columns) {
    if (!c.localised) continue;
    a(r, 0) = 1.0;
    a(r, 1) = c.x;
    a(r, 2) = c.x * c.x;
    y(r) = c.y_peak;
    widths.push_back(c.width);
    x_min = std::min(x_min, c.x);
    x_max = std::max(x_max, c.x);
    ++r;
  }
  const Eigen::Vector2d line = a.leftCols(2).colPivHouseholderQr().solve(y);
  b.has_line = true;
  b.intercept = line(0);
  b.angle = std::atan(line(1));
  const Eigen::Vector3d quad = a.colPivHouseholderQr().solve(y);
  const double xm = 0.5 * (x_min + x_max), slope = quad(1) + 2.0 * quad(2) * xm;
  b.curvature = 2.0 * quad(2) / std::pow(1.0 + slope * slope, 1.5);
  std::nth_element(widths.begin(), widths.begin() + static_cast<long>(widths.size() / 2),
                   widths.end());
  b.thickness = widths[widths.size() / 2] * std::cos(b.angle);
  return b;
}

std::vector<std::pair<double, double>> localised_spans(const BandSnapshot& b) {
  std::vector<std::pair<double, double>> spans;
  const std::vector<BandColumnProfile>& c = b.columns;
  for (std::size_t i = 0; i < c.size();) {
    if (!c[i].localised) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < c.size() && c[j + 1].localised) ++j;
    spans.emplace_back(c[i].x, c[j].x);
    i = j + 1;
  }
  return spans;
}

BandSummary band_summary(const std::vector<BandSnapshot>& snapshots, double d50) {
  BandSummary s;
  const BandSnapshot* reported = nullptr;
  for (const BandSnapshot& b : snapshots)
    if (b.spans && b.has_line) {
      reported = &b;
      if (!s.onset_mm) s.onset_mm = b.displacement * 1e3;
    }
  if (reported) {
    s.angle_deg = deg(reported->angle);
    s.thickness_d50 = reported->thickness / d50;
    s.curvature_per_mm = reported->curvature * 1e-3;
  }
  return s;
}

}  // namespace shearbox
