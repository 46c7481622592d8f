#include "analysis/marked_columns.hpp"

#include <algorithm>
#include <cstddef>

namespace shearbox {

MarkedColumns marked_columns(const DirectShearResult& run, const ShearSnapshot& snap) {
  MarkedColumns out;
  out.displacement = snap.displacement;
  for (int c = 0; c < kMarkedColumns; ++c) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < run.column.size(); ++i)
      if (run.column[i] == c) idx.push_back(i);
    std::sort(idx.begin(), idx.end(),
              [&](std::size_t a, std::size_t b) { return run.y0[a] < run.y0[b]; });
    MarkedColumnProfile p;
    p.column = c;
    for (std::size_t i : idx) {
      p.x0.push_back(run.x0[i]);
      p.y0.push_back(run.y0[i]);
      p.x.push_back(snap.x[i]);
      p.y.push_back(snap.y[i]);
    }
    out.columns.push_back(std::move(p));
  }
  return out;
}

}  // namespace shearbox
