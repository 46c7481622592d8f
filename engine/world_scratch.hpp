// World::ThreadScratch, internal to the engine's world_*.cpp: what each thread of a step writes
// for the serial stages after it (engine/world.hpp).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "pair_block.hpp"
#include "wall_block.hpp"
#include "wall_contact.hpp"
#include "world.hpp"

namespace shearbox {

// Per-thread output of the force pass and the integration pass. Threads never share a line.
struct alignas(64) World::ThreadScratch {
  // Spill buffer: partners' shares in later threads' rows (World::contact_forces), up to row
  // spill_end; empty if the thread's entries have no such partner (one thread).
  std::vector<double> fx, fy, torque, spill_contacts;
  std::uint32_t spill_end = 0;
  struct BodyLoad {
    double fx = 0.0, fy = 0.0, moment = 0.0, stiffness = 0.0, damping = 0.0;
    std::int32_t contacts = 0;
  };
  std::vector<BodyLoad> body;
  std::vector<FeatureContact> geometry;  // wall entries of one particle row
  wall_block::Buffer wall_touch;         // the owned wall contacts of its rows (wall_forces)
  // The touching pair entries of one block (pair_forces).
  std::unique_ptr<pair_block::Buffer> touch = std::make_unique<pair_block::Buffer>();
  double k_max = 0.0, overlap_max = 0.0, fn_sum = 0.0;
  std::int64_t pair_contacts = 0, wall_contacts = 0;
  double kinetic = 0.0, speed2_max = 0.0, drift2_max = 0.0;
  double d_normal = 0.0, d_tangential = 0.0, d_rolling = 0.0;  // this step, when tracking

  // A pair pass's sums (World::pair_forces), the dissipation only when tracking energy.
  template <bool Energy>
  void add_pair_sums(double k, double overlap, std::int64_t contacts, double fn, double normal,
                     double tangential, double rolling) {
    k_max = std::max(k_max, k);
    overlap_max = std::max(overlap_max, overlap);
    pair_contacts += contacts;
    fn_sum += fn;
    if constexpr (Energy) {
      d_normal += normal;
      d_tangential += tangential;
      d_rolling += rolling;
    }
  }
};

}  // namespace shearbox
