// Specimen generation by radius expansion (MODEL.md §5.1): disks placed without overlap at
// a reduced size, then grown inside their walls until a target stress is reached.
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "vec2.hpp"
#include "world.hpp"

namespace shearbox {

struct PlacementSpec {
  Vec2 lo, hi;  // region to fill (unit: m)
  std::size_t count = 0;
  double r_min = 0.0, r_max = 0.0;  // final radii, uniform by number in [r_min, r_max] (unit: m)
  std::uint64_t seed = 1;
};

// Adds `count` disks on a jittered grid filling the region. Radii are drawn from the size
// distribution and then multiplied by one common factor <= 1 so that no two disks overlap and none
// touches the region's edge; returns that factor (grow by its inverse to reach the drawn sizes).
double place_disks(World& world, const PlacementSpec& spec);

// Adds `count` disks at uniformly random positions, no two overlapping and none touching the
// region's edge (random sequential addition). Radii are drawn from the size distribution and
// scaled by one common factor (at most 1) so that they cover `area_fraction` of the region; returns
// that factor. Unlike the grid of place_disks, it seeds no lattice: near-equal disks grown from a
// grid keep its square order (docs/SCENE.md, "Preparation"). [choice] 0.35, well below random
// sequential addition's jamming limit (0.547 for equal disks), so that every disk finds room
// within a few tries; throws InvalidSetup if one does not within 10 000.
double place_disks_random(World& world, const PlacementSpec& spec, double area_fraction = 0.35);

struct GrowthSpec {
  double target_stress = 0.0;          // stop when measure() reaches it (unit: Pa)
  double max_growth_per_event = 2e-3;  // relative radius growth per event, far from the target
  std::int64_t steps_per_event = 20;   // relaxation steps between growth events
  std::int64_t max_steps = 2'000'000;  // a growth that has not reached the target by then fails
  std::string_view limit_reason;       // why max_steps is what it is, for the error message
  // Local damping while growing: growth pumps energy into the packing, and without it a large
  // box heats up and the grains collide hard (PFC's usual 0.7 for static equilibration).
  double local_damping = 0.7;
};

// Grows all radii by a common factor in small events until measure(world) >= target_stress.
// The growth slows as the stress approaches the target. Returns the steps taken, or -1 when
// `cancelled` (checked between events, every steps_per_event steps) returned true.
std::int64_t grow_to_stress(World& world, const GrowthSpec& spec,
                            const std::function<double(const World&)>& measure,
                            const std::function<bool()>& cancelled = {});

// Bond-orientational order of a contact network (Steinhardt et al. 1983, in 2D): for each disk
// with at least `min_contacts` contacts to other disks, psi6 = |(1/n) sum_j exp(6 i theta_ij)|,
// theta_ij the direction of the contact normal; returns the mean over those disks (0 if none).
// A hexagonal crystal gives 1, n random directions about sqrt(pi / 4n). [choice] min_contacts 3:
// one or two contacts say nothing of a lattice (one contact gives 1 whatever the packing).
struct ContactPair {
  std::uint32_t i, j;
  double nx, ny;  // unit normal from i to j
};
double mean_psi6(std::size_t particles, const std::vector<ContactPair>& contacts,
                 int min_contacts = 3);
// The same for the world's particle-particle contacts at its current state.
double contact_order_psi6(const World& world);

}  // namespace shearbox
