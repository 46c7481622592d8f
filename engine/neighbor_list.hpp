// Broad phase: a cell grid that builds Verlet lists with a skin (particle pairs and particle–wall
// features), rebuilt only when something has moved far enough to make the lists stale. Contact
// history lives beside the list entries and is carried across rebuilds (MODEL.md §3.6: history
// persists while a pair stays in contact).
#pragma once

#include <cstdint>
#include <vector>

#include "particles.hpp"
#include "thread_team.hpp"
#include "vec2.hpp"
#include "walls.hpp"

namespace shearbox {

// Compressed rows: the entries of particle i are [start[i], start[i+1]). `other` is the partner
// particle (j > i) or the wall feature index; the history arrays run parallel to `other`.
struct ContactList {
  std::vector<std::uint32_t> start;
  std::vector<std::uint32_t> other;
  std::vector<double> ft;  // tangential spring force on the owner, along t (unit: N)
  std::vector<double> mr;  // rolling spring moment on the owner (unit: N m); empty if rolling off
  std::vector<std::uint8_t> touching;  // wall lists: in contact at the last step

  std::size_t entries() const { return other.size(); }
};

struct NeighborSearchStats {
  std::int64_t builds = 0;
  std::size_t cells = 0;
};

class NeighborSearch {
 public:
  // Rebuilds both lists for the current positions. Entries within `skin` of contact are kept;
  // history of entries present before and after is carried over. Throws NumericalInstability
  // (quantity particle_position) for a particle outside [lo, hi]. The particle rows are found on
  // the team's threads; the lists come out the same for any team size.
  void build(const Particles& p, const WallSet& walls, double skin, Vec2 lo, Vec2 hi, bool rolling,
             std::int64_t step, ThreadTeam& team, ContactList& pairs, ContactList& wall_pairs);
  const NeighborSearchStats& stats() const { return stats_; }

 private:
  // One thread's consecutive particle rows [begin, end) and their pair entries while they are
  // found, before they are placed in the list. Aligned: the threads never share a line.
  struct alignas(64) RowBlock {
    std::uint32_t begin = 0, end = 0, base = 0;  // base: where its entries go in the list
    std::vector<std::uint32_t> other, row;       // row: a buffer for one row's candidates
  };
  void bin(const Particles& p, double cell, Vec2 lo, Vec2 hi);
  void build_pairs(const Particles& p, double skin, bool rolling, ThreadTeam& team,
                   ContactList& pairs);
  void find_rows(const Particles& p, double skin, RowBlock& block, ContactList& fresh) const;
  static void place_rows(const RowBlock& block, ContactList& fresh);
  void build_walls(const Particles& p, const WallSet& walls, double r_max, double skin,
                   bool rolling, ContactList& wall_pairs);
  NeighborSearchStats stats_;
  // Grid scratch, kept to avoid reallocating at each build.
  int nx_ = 0, ny_ = 0;
  double cell_ = 0.0;
  Vec2 lo_;
  std::vector<std::uint32_t> cell_start_, cell_items_, particle_cell_;
  ContactList scratch_pairs_, scratch_walls_;
  std::vector<RowBlock> blocks_;  // one per thread of the team
};

}  // namespace shearbox
