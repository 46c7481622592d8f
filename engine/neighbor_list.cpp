#include "neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "errors.hpp"

namespace shearbox {

namespace {

// Carries history from `old` to `fresh` for the entries (owner, other) of rows [begin, end)
// present in both. Both lists have each row sorted by `other`, so a row is merged in one pass.
void carry_rows(const ContactList& old, ContactList& fresh, std::size_t begin, std::size_t end) {
  end = std::min(end, old.start.empty() ? 0 : old.start.size() - 1);
  const bool rolling = !fresh.mr.empty() && !old.mr.empty();
  const bool touching = !fresh.touching.empty() && !old.touching.empty();
  for (std::size_t i = begin; i < end; ++i) {
    std::uint32_t a = old.start[i];
    const std::uint32_t a_end = old.start[i + 1];
    for (std::uint32_t b = fresh.start[i]; b < fresh.start[i + 1] && a < a_end; ++b) {
      while (a < a_end && old.other[a] < fresh.other[b]) ++a;
      if (a < a_end && old.other[a] == fresh.other[b]) {
        fresh.ft[b] = old.ft[a];
        if (rolling) fresh.mr[b] = old.mr[a];
        if (touching) fresh.touching[b] = old.touching[a];
      }
    }
  }
}

void reset(ContactList& list, std::size_t owners) {
  list.start.assign(owners + 1, 0);
  list.other.clear();
}

void finish(ContactList& list, bool rolling, bool touching) {
  list.ft.assign(list.other.size(), 0.0);
  list.mr.assign(rolling ? list.other.size() : 0, 0.0);
  list.touching.assign(touching ? list.other.size() : 0, 0);
}

}  // namespace

void NeighborSearch::bin(const Particles& p, double cell, Vec2 lo, Vec2 hi) {
  lo_ = lo;
  const double w = hi.x - lo.x, h = hi.y - lo.y;
  // Keep the grid at most ~4 cells per particle: a tiny scene in a big domain stays cheap.
  const double max_cells = 4.0 * static_cast<double>(p.size()) + 64.0;
  cell = std::max(cell, std::sqrt(w * h / max_cells));
  cell_ = cell;
  nx_ = std::max(1, static_cast<int>(std::ceil(w / cell)));
  ny_ = std::max(1, static_cast<int>(std::ceil(h / cell)));
  const std::size_t ncells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  cell_start_.assign(ncells + 1, 0);
  particle_cell_.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int cx = std::clamp(static_cast<int>((p.x[i] - lo.x) / cell), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((p.y[i] - lo.y) / cell), 0, ny_ - 1);
    const auto c = static_cast<std::uint32_t>(cy * nx_ + cx);
    particle_cell_[i] = c;
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(p.size());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < p.size(); ++i)
    cell_items_[fill[particle_cell_[i]]++] = static_cast<std::uint32_t>(i);
  stats_.cells = ncells;
}

void NeighborSearch::build(const Particles& p, const WallSet& walls, double skin, Vec2 lo, Vec2 hi,
                           bool rolling, std::int64_t step, ThreadTeam& team, ContactList& pairs,
                           ContactList& wall_pairs) {
  const std::size_t n = p.size();
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p.x[i] >= lo.x && p.x[i] <= hi.x && p.y[i] >= lo.y && p.y[i] <= hi.y)) {
      const double outside = std::max({lo.x - p.x[i], p.x[i] - hi.x, lo.y - p.y[i], p.y[i] - hi.y});
      throw NumericalInstability(
          "particle_position", outside, 0.0, step,
          "particle " + std::to_string(i) + " left the domain (value: distance outside it, m)");
    }
    r_max = std::max(r_max, p.radius[i]);
  }
  bin(p, 2.0 * r_max + skin, lo, hi);
  build_pairs(p, skin, rolling, team, pairs);
  build_walls(p, walls, r_max, skin, rolling, wall_pairs);
  ++stats_.builds;
}

// Particle pairs, on the team: each thread finds the entries of a block of consecutive rows into
// a buffer of its own (the rows are most of a build's time, ~1.6 ms at 10^4 disks, and were its
// serial part in a two-thread step); the blocks' sizes then fix where each goes in the list, and
// each thread places its block there and carries its rows' history. Every row is found as by one
// thread and the blocks go in row order, so the list is the same for any number of threads.
void NeighborSearch::build_pairs(const Particles& p, double skin, bool rolling, ThreadTeam& team,
                                 ContactList& pairs) {
  const std::size_t n = p.size();
  const auto threads = static_cast<std::size_t>(team.size());
  blocks_.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {  // rows cost about alike: as many rows each
    blocks_[t].begin = static_cast<std::uint32_t>(n * t / threads);
    blocks_[t].end = static_cast<std::uint32_t>(n * (t + 1) / threads);
  }
  ContactList& fresh = scratch_pairs_;
  fresh.start.resize(n + 1);
  fresh.start[0] = 0;
  team.run([&](int t) { find_rows(p, skin, blocks_[static_cast<std::size_t>(t)], fresh); });
  std::uint32_t entries = 0;
  for (RowBlock& block : blocks_) {
    block.base = entries;
    entries += static_cast<std::uint32_t>(block.other.size());
  }
  // Sized, not filled: each thread writes all of its block's part (place_rows).
  fresh.other.resize(entries);
  fresh.ft.resize(entries);
  fresh.mr.resize(rolling ? entries : 0);
  fresh.touching.clear();  // pair lists keep no touching flags
  team.run([&](int t) {
    const RowBlock& block = blocks_[static_cast<std::size_t>(t)];
    place_rows(block, fresh);
    // A block's first row begins where the previous block's last row ends, placed by its thread.
    team.barrier();
    carry_rows(pairs, fresh, block.begin, block.end);
  });
  std::swap(pairs, fresh);
}

// The 3x3 block of cells around each particle of the block's rows, keeping j > i. The rows'
// ends go to fresh.start counted from the block's first entry; place_rows adds the block's base.
// The three cells of one grid row are consecutive in cell_items_ (bin), so they are read as one
// run; each candidate is written to the row's buffer and kept or not without a branch: j > i
// holds for 1 in 2 candidates and "within reach" for 1 in 5 of those, in no predictable order,
// while the neighbours' data lie within a few KiB (space order), so the branches were the
// suspect (a rebuild-bound run 1.16x faster, docs/NUMERICS.md §9). The buffer is sized for every
// particle of the row's cells, and the kept ones are sorted, so the list is the same as a scan
// in any order gives.
void NeighborSearch::find_rows(const Particles& p, double skin, RowBlock& block,
                               ContactList& fresh) const {
  block.other.clear();
  const double* const x = p.x.data();
  const double* const y = p.y.data();
  const double* const r = p.radius.data();
  const std::uint32_t* const cell_start = cell_start_.data();
  const std::uint32_t* const items = cell_items_.data();
  const auto nx = static_cast<std::uint32_t>(nx_), ny = static_cast<std::uint32_t>(ny_);
  for (std::uint32_t i = block.begin; i < block.end; ++i) {
    const std::uint32_t cx = particle_cell_[i] % nx, cy = particle_cell_[i] / nx;
    const std::uint32_t gx0 = cx > 0 ? cx - 1 : 0, gx1 = std::min(nx - 1, cx + 1);
    const std::uint32_t gy0 = cy > 0 ? cy - 1 : 0, gy1 = std::min(ny - 1, cy + 1);
    std::size_t bound = 0;  // every particle of the row's cells
    for (std::uint32_t gy = gy0; gy <= gy1; ++gy)
      bound += cell_start[gy * nx + gx1 + 1] - cell_start[gy * nx + gx0];
    if (block.row.size() < bound) block.row.resize(2 * bound);
    std::uint32_t* const out = block.row.data();
    std::uint32_t m = 0;
    const double xi = x[i], yi = y[i], ri = r[i] + skin;
    for (std::uint32_t gy = gy0; gy <= gy1; ++gy) {
      const std::uint32_t k1 = cell_start[gy * nx + gx1 + 1];
      for (std::uint32_t k = cell_start[gy * nx + gx0]; k < k1; ++k) {
        const std::uint32_t j = items[k];
        const double dx = x[j] - xi, dy = y[j] - yi, reach = ri + r[j];
        out[m] = j;
        m += static_cast<std::uint32_t>((j > i) & (dx * dx + dy * dy < reach * reach));
      }
    }
    std::sort(out, out + m);
    block.other.insert(block.other.end(), out, out + m);
    fresh.start[i + 1] = static_cast<std::uint32_t>(block.other.size());
  }
}

// The block's entries into the list at its base, with empty history.
void NeighborSearch::place_rows(const RowBlock& block, ContactList& fresh) {
  for (std::uint32_t i = block.begin; i < block.end; ++i) fresh.start[i + 1] += block.base;
  const auto base = static_cast<std::ptrdiff_t>(block.base);
  const auto size = static_cast<std::ptrdiff_t>(block.other.size());
  std::copy(block.other.begin(), block.other.end(), fresh.other.begin() + base);
  std::fill(fresh.ft.begin() + base, fresh.ft.begin() + base + size, 0.0);
  if (!fresh.mr.empty()) std::fill(fresh.mr.begin() + base, fresh.mr.begin() + base + size, 0.0);
}

// Particle–wall features: each feature visits the cells its inflated bounding box covers. A few
// hundred features and entries: serial.
void NeighborSearch::build_walls(const Particles& p, const WallSet& walls, double r_max,
                                 double skin, bool rolling, ContactList& wall_pairs) {
  const std::size_t n = p.size();
  ContactList& wfresh = scratch_walls_;
  reset(wfresh, n);
  const auto& features = walls.features();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> found;  // (particle, feature)
  for (std::size_t f = 0; f < features.size(); ++f) {
    const WallFeature& w = features[f];
    const double x0 = std::min(w.ax, w.kind == WallFeature::face ? w.ax + w.ex : w.ax);
    const double x1 = std::max(w.ax, w.kind == WallFeature::face ? w.ax + w.ex : w.ax);
    const double y0 = std::min(w.ay, w.kind == WallFeature::face ? w.ay + w.ey : w.ay);
    const double y1 = std::max(w.ay, w.kind == WallFeature::face ? w.ay + w.ey : w.ay);
    const double pad = r_max + skin;
    const int gx0 = std::max(0, static_cast<int>(std::floor((x0 - pad - lo_.x) / cell_)));
    const int gx1 = std::min(nx_ - 1, static_cast<int>(std::floor((x1 + pad - lo_.x) / cell_)));
    const int gy0 = std::max(0, static_cast<int>(std::floor((y0 - pad - lo_.y) / cell_)));
    const int gy1 = std::min(ny_ - 1, static_cast<int>(std::floor((y1 + pad - lo_.y) / cell_)));
    for (int gy = gy0; gy <= gy1; ++gy) {
      for (int gx = gx0; gx <= gx1; ++gx) {
        const auto c = static_cast<std::size_t>(gy * nx_ + gx);
        for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const std::uint32_t i = cell_items_[k];
          if (distance_to_feature(w, p.x[i], p.y[i]) < p.radius[i] + skin)
            found.emplace_back(i, static_cast<std::uint32_t>(f));
        }
      }
    }
  }
  std::sort(found.begin(), found.end());
  for (const auto& [i, f] : found) {
    ++wfresh.start[i + 1];
    wfresh.other.push_back(f);
  }
  for (std::size_t i = 0; i < n; ++i) wfresh.start[i + 1] += wfresh.start[i];
  finish(wfresh, rolling, true);
  carry_rows(wall_pairs, wfresh, 0, n);
  std::swap(wall_pairs, wfresh);
}

}  // namespace shearbox
