// The DEM world: disks, rigid wall bodies, their contacts, and the time step.
//
// World::step is a sequence of stages, each a named function making plain passes over contiguous
// arrays (after Box2D v3's solver stages and LAMMPS):
//   1. broad_phase          - rebuild the Verlet lists if anything moved more than the skin
//                             allows (world_lists.cpp);
//   2. contact_forces       - per thread: particle pairs (pair_forces), then particle–wall
//                             features (wall_forces), each a Hertz–Mindlin pipeline
//                             (contact_law.hpp) that accumulates forces, torques and wall-body
//                             loads (world_contacts.cpp);
//   3. forces_within_limits - every thread, before anything moves: the stiffness against the
//                             stable bound, the overlaps (MODEL.md §4.4); past them no thread
//                             integrates;
//   4. integrate            - per thread: semi-implicit Euler for translation and rotation
//                             (MODEL.md §4.1) (world_integrate.cpp);
//   5. reduce_step          - the threads' sums into last_step(), in thread order;
//   6. check_step           - stops the run on a limit of stage 3, a kinetic energy that is not
//                             finite, or a step that moves a disk too far (MODEL.md §4.4);
//   7. reduce_wall_loads    - the wall bodies' loads, in thread order;
//   8. account_energy       - while tracking: the walls' work and the dissipation of the step
//                             (world_energy.cpp);
//   9. integrate_walls      - the wall bodies' poses;
//  10. next_time_step       - the time, and the next dt from the step's largest stiffness
//                             (MODEL.md §4.2).
// With threads > 1 each thread owns a block of particle rows in stage 2 and adds into their force
// arrays; shares for partners in later threads' rows go to a spill buffer that stage 4 adds in
// thread order (gather_spills, docs/NUMERICS.md §6), so results do not depend on timing. The
// stages after 4 are serial.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "material.hpp"
#include "neighbor_list.hpp"
#include "particles.hpp"
#include "simd_level.hpp"
#include "thread_team.hpp"
#include "vec2.hpp"
#include "walls.hpp"

namespace shearbox {

struct TimeStepConfig {
  // dt = safety * dt_c, dt_c the stability bound of the stiffest mode (the tangential-rotational
  // one) of the smallest disks at the largest stiffness k_max, sqrt(m_min / (3 k_max)): the
  // springs' bound, the dashpots being implicit on split masses (contact_law.hpp, MODEL.md §4.2,
  // docs/NUMERICS.md §1). Set by the caller (the job spec's numerics.time_step_safety, MODEL.md
  // §4.3); unset, the World refuses it.
  double safety = kUnset;
  // > 0: use this step (unit: s) instead, and stop with numerical_instability if it exceeds dt_c.
  double fixed = 0.0;
  // Stiffness floor for the automatic step while no contact is loaded yet: the normal stiffness
  // of the largest disk against a wall at this overlap / radius (dimensionless).
  double reference_overlap_ratio = 0.01;
};

// Thresholds past which a run is declared unstable (MODEL.md §4.4). [choice] values.
struct InstabilityLimits {
  // Overlap / smaller radius. [choice] 1.0, not the usual 0.5: at the shipped thickness
  // b = 1 m (3D Hertz on 2D disks, as PFC2D) force chains press the smallest disks of preset D
  // to 0.44 of their radius at 100 kPa (measured), ~0.9 expected at 300 kPa: large but physical,
  // reported as max_overlap_ratio. At 1.0 a small disk's centre reaches its neighbour's surface
  // and the contact geometry is meaningless (docs/NUMERICS.md §2).
  double max_overlap_ratio = 1.0;
  // A particle moving more than this fraction of the smallest radius in one step means the
  // contact dynamics are no longer resolved: in a stable run the figure is ~1e-4.
  double max_step_displacement_ratio = 0.1;
};

struct WorldConfig {
  double thickness = kUnset;   // out-of-plane thickness b (unit: m), MODEL.md §1; the caller's
  Vec2 domain_lo{-1.0, -1.0};  // a particle outside [lo, hi] stops the run (unit: m)
  Vec2 domain_hi{1.0, 1.0};
  Vec2 gravity;                // (unit: m/s^2); default 0 (MODEL.md §2.2)
  double local_damping = 0.0;  // non-viscous local damping alpha (PFC); 0 = off
  // Verlet skin (unit: m). 0 picks 0.2 x the mean radius at the first build.
  double skin = 0.0;
  TimeStepConfig time_step;
  InstabilityLimits limits;
  int threads = 1;
  // Instruction set of the vectorised passes (engine/simd_level.hpp): best = the widest the
  // machine has. Lower levels give the same results, slower; for benchmarks and tests.
  SimdLevel simd = SimdLevel::best;
};

// What the last step measured (the force pass and the integration pass).
struct StepStats {
  double k_max = 0.0;              // largest contact stiffness (unit: N/m)
  double max_overlap_ratio = 0.0;  // largest overlap / smaller radius
  std::int64_t pair_contacts = 0;
  std::int64_t wall_contacts = 0;
  double normal_force_sum = 0.0;  // sum of Fn over all contacts (unit: N)
  double kinetic_energy = 0.0;    // translational + rotational (unit: J)
  double max_speed = 0.0;         // (unit: m/s)
};

// One contact at the current state, for measurements (analysis/): geometry and force. The force
// on particle i is -fn n + ft t with t = (-n.y, n.x); the partner feels the opposite.
struct ContactSample {
  std::uint32_t i;  // particle
  std::int32_t j;   // partner particle, or -1 - b for a contact with wall body b
  Vec2 point;       // contact point, mid-way through the overlap (unit: m)
  Vec2 normal;      // unit normal from i towards the partner
  Vec2 branch;      // i's centre to the partner's centre, or to the contact point for a wall (m)
  double fn, ft;    // (unit: N)
};

// Energy accounts since tracking was switched on (unit: J): the work the walls did on the
// particles and what the contacts dissipated. With the kinetic and elastic energy of the state,
// boundary_work = delta(kinetic + elastic) + dissipation, up to the integrator's error
// (docs/NUMERICS.md §8). Local damping and gravity are not accounted: the shear stage has none.
struct EnergyTally {
  double boundary_work = 0.0;
  double normal_dissipation = 0.0;      // normal dashpots and the no-tension clamp
  double tangential_dissipation = 0.0;  // tangential dashpots and Coulomb slip
  double rolling_dissipation = 0.0;     // rolling dashpots and rolling slip
  double dissipation() const {
    return normal_dissipation + tangential_dissipation + rolling_dissipation;
  }
};

// The dynamic state of a world's wall body (its geometry is the world's own).
struct WallBodyState {
  Vec2 position;
  double angle;
  Vec2 velocity;
  double omega;
  Vec2 force;
  double moment, stiffness_sum, damping_sum;
  std::int32_t contacts;
};

// Everything a world carries from one step to the next: restoring it into a world built the same
// way (same walls, material, config) continues the run exactly as if it had never stopped.
struct WorldState {
  Particles particles;
  std::vector<WallBodyState> bodies;
  ContactList pairs, wall_pairs;  // the lists with their contact history
  std::vector<double> x_built, y_built;
  double wall_moved = 0.0, max_drift2 = 0.0, skin = 0.0, dt = 0.0, time = 0.0;
  std::int64_t steps = 0;
  bool rolling = false;
  StepStats last;
};

class World {
 public:
  World(const WorldConfig& config, const Material& material);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  WallSet& walls() { return walls_; }
  const WallSet& walls() const { return walls_; }
  const WorldConfig& config() const { return config_; }
  SimdLevel simd_level() const { return simd_; }  // what the vectorised passes run at
  const Material& material() const { return material_; }

  // Adds a disk of the world's thickness and material density; returns its index.
  std::size_t add_particle(Vec2 position, double radius);
  // Switches material constants, e.g. the friction switch after consolidation. Turning rolling
  // resistance on or off rebuilds the lists (the rolling history exists only while it is on).
  void set_material(const Material& material);
  // Non-viscous local damping alpha (PFC), e.g. 0.7 while a packing is grown to equilibrium.
  void set_local_damping(double alpha) { config_.local_damping = alpha; }
  // Time-step safety from the next step on, e.g. a shearing stage finer than its consolidation;
  // throws InvalidSetup outside (0, 2]. No effect while a fixed step is set.
  void set_time_step_safety(double safety);
  // Call after changing particles (positions, radii, count) other than through step().
  void invalidate() { stale_ = true; }

  // A copy of the state after the last step (a specimen checkpoint), and back. restore_state
  // checks the layout (particle count, wall bodies, rolling) and throws InvalidSetup on mismatch.
  WorldState save_state() const;
  void restore_state(const WorldState& state);

  void step();
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  double dt() const { return dt_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  const StepStats& last_step() const { return last_; }
  std::int64_t neighbor_builds() const { return search_.stats().builds; }
  double skin() const { return skin_; }
  // Stability bound of the stiffest mode at the stiffness of the last step (unit: s).
  double critical_time_step() const;
  // Number of live contacts as of the last step.
  std::int64_t contact_count() const { return last_.pair_contacts + last_.wall_contacts; }
  // Read access for analysis and tests: the lists and their contact history.
  const ContactList& pair_list() const { return pairs_; }
  const ContactList& wall_list() const { return wall_pairs_; }
  // The contacts at the current positions and velocities with the tangential springs of the last
  // step (contact_samples.cpp); `out` is cleared first. Costs one contact pass; call it at records.
  void contact_samples(std::vector<ContactSample>& out) const;
  // Energy accounting (a compile-time branch of the contact loops: no cost while off).
  void set_energy_tracking(bool on) { energy_on_ = on; }
  const EnergyTally& energy() const { return energy_; }
  // State energies now (unit: J): translational + rotational; Hertz + tangential + rolling springs.
  double kinetic_energy() const;
  double elastic_energy() const;

 private:
  struct ThreadScratch;  // world_scratch.hpp
  // The stages of step(), in their order (the list at the top of this file); those taking t run
  // on every thread t of the team.
  void broad_phase();
  void contact_forces(int t);
  bool forces_within_limits() const;
  void integrate(int t);
  void reduce_step();
  void check_step(bool within_limits) const;
  void reduce_wall_loads();
  void account_energy();
  void integrate_walls();
  void next_time_step();
  // Their parts.
  void prepare();         // (re)build the lists, then derive()
  void derive();          // constants derived from particles and lists, thread partition, scratch
  void pair_constants();  // derive's per-entry constants of the pair law
  template <bool Rolling, bool Energy>
  void contact_passes(int t);
  template <bool Rolling, bool Energy, bool Frictional>
  void pair_forces(int t);
  template <bool Rolling, bool Energy, bool Frictional>
  void wall_forces(int t);
  void gather_spills(int t);
  void integrate_ranges();
  DiskArrays disk_arrays() const;  // the particles' arrays and the dashpot sides
  template <bool Applied, bool Damped>
  void integrate_rows(int t);
  double stiffness_floor() const;
  double critical_step_for(double k) const;

  WorldConfig config_;
  Material material_;
  ContactCoefficients pair_coef_, wall_coef_;
  Particles particles_;
  WallSet walls_;
  NeighborSearch search_;
  ContactList pairs_, wall_pairs_;
  // Per pair entry, computed at each list build: R*, m*, 1 / min(r), and while rolling the
  // rolling dashpot coefficient over the damping scale and 1 / R*^2.
  std::vector<double> pair_r_star_, pair_m_star_, pair_inv_r_min_, pair_roll_damp_,
      pair_inv_r_star2_;
  std::vector<std::uint32_t> pair_row_;  // each entry's first disk, for pair_constants
  // Each disk's contacts in this step, counted by the force passes (a thread's partners beyond
  // its rows go to its spill buffer); the integration pass makes them Particles::contacts.
  std::vector<double> contacts_now_;
  // Each disk's dashpot sides (DiskArrays::dashpot_translation, _rotation) from
  // Particles::contacts: by the integration pass each step, and at each derive().
  std::vector<double> dashpot_translation_, dashpot_rotation_;
  SimdLevel simd_ = SimdLevel::baseline;  // the level the passes run at (config, machine)
  std::unique_ptr<ThreadTeam> team_;
  std::vector<ThreadScratch> scratch_;
  std::vector<std::uint32_t> row_begin_;  // thread t owns particle rows [row_begin_[t], [t+1])
  // Thread t integrates rows [integrate_begin_[t], [t+1]): its own rows but those the thread
  // before it spills into, which that thread gathers and integrates (World::integrate_ranges).
  std::vector<std::uint32_t> integrate_begin_;
  // The rows with wall entries, ascending, and where each thread's share of them begins: the
  // wall pass visits these few hundred rows, not every row of the thread.
  std::vector<std::uint32_t> wall_rows_, wall_row_begin_;

  bool stale_ = true;
  bool rolling_ = false;
  bool energy_on_ = false;
  EnergyTally energy_;
  double skin_ = 0.0;
  double r_min_ = 0.0, m_min_ = 0.0, r_max_ = 0.0;
  std::vector<double> x_built_, y_built_;  // positions at the last list build
  double wall_moved_ = 0.0;                // largest wall-point travel since the last build
  double max_drift2_ = 0.0;                // largest particle travel^2 since the last build
  double dt_ = 0.0;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  StepStats last_;
};

}  // namespace shearbox
