#include "direct_shear.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>

#include "errors.hpp"
#include "packing.hpp"
#include "platen_servo.hpp"

namespace shearbox {

namespace {

constexpr std::size_t kUpper = 0, kLower = 1, kPlaten = 2;

using Sizes = DiameterRange;
Sizes sizes(const DirectShearSetup& s) { return diameter_range(s.d50, s.dmax_over_dmin); }

// Appends a sawtooth from x0 to x1 (exclusive of its first point, which the line already has):
// teeth of the given pitch with tips `tip` above (tip > 0) or below (tip < 0) the base y.
void append_sawtooth(Polyline& line, double x0, double x1, double y, double pitch, double tip) {
  const int teeth = std::max(1, static_cast<int>(std::lround((x1 - x0) / pitch)));
  for (int k = 1; k <= 2 * teeth; ++k)
    line.points.push_back({x0 + (x1 - x0) * k / (2.0 * teeth), y + ((k % 2) ? tip : 0.0)});
}

double flange_length(const DirectShearSetup& s) {
  return s.max_displacement + 2.0 * sizes(s).d_max;
}

void build_box(World& w, const DirectShearSetup& s) {
  const double L = s.box_length, half = 0.5 * s.box_height, h = s.tooth_height;
  const double top = half + 0.5 * s.box_height;  // room for the platen to rise
  const double flange = flange_length(s);
  WallBody upper;
  upper.name = "upper_box";
  upper.polylines.push_back({{{0.0, top}, {0.0, 0.0}}, false});
  upper.polylines.push_back({{{L + flange, 0.0}, {L, 0.0}, {L, top}}, false});
  WallBody lower;
  lower.name = "lower_box";
  Polyline low{{{-flange, 0.0}, {0.0, 0.0}, {0.0, -half}}, false};
  append_sawtooth(low, 0.0, L, -half, s.tooth_pitch, +h);
  low.points.push_back({L, 0.0});
  lower.polylines.push_back(low);
  WallBody platen;
  platen.name = "top_platen";
  platen.position = {0.5 * L, half};
  Polyline teeth{{{-0.5 * L, 0.0}}, false};
  append_sawtooth(teeth, -0.5 * L, 0.5 * L, 0.0, s.tooth_pitch, -h);
  platen.polylines.push_back(teeth);
  w.walls().add(upper);
  w.walls().add(lower);
  w.walls().add(platen);
}

WorldConfig world_config(const DirectShearSetup& s) {
  WorldConfig c;
  const double flange = flange_length(s), margin = 2.0 * sizes(s).d_max;
  c.thickness = s.thickness;
  c.domain_lo = {-flange - margin, -0.5 * s.box_height - margin};
  c.domain_hi = {s.box_length + flange + margin, s.box_height + margin};
  c.time_step.safety = s.time_step_safety;
  c.threads = s.threads;
  // Verlet skin: a quarter of the specimen's mean radius, d50 / 2 (diameters uniform by number),
  // about twice the engine's automatic one, which takes 0.2 of the mean radius at the first list
  // build, while the disks are still at their reduced generation size. The lists of a sheared
  // specimen are rebuilt every ~50 steps for its fastest disk's drift, and at twice the skin a
  // full-size preset D runs in 0.96x the time (docs/BENCHMARKS.md "What is skipped, measured").
  // A pure speed setting: the skin changes no result at any thread count (docs/NUMERICS.md §5).
  c.skin = 0.25 * 0.5 * s.d50;
  return c;
}

// The grains' material during radius growth and during consolidation (docs/SCENE.md).
Material with_friction(Material m, double friction) {
  m.friction = friction;
  m.wall_friction = friction;
  return m;
}
Material growth_material(const DirectShearSetup& s) {
  return with_friction(s.material, s.growth_friction);
}
Material consolidation_material(const DirectShearSetup& s) {
  return with_friction(s.material, s.consolidation_friction);
}

// Mean unbalanced force over mean contact force (MODEL.md §5.2).
double unbalanced_ratio(const World& w) {
  const Particles& p = w.particles();
  double sum = 0.0;
  // sqrt, not std::hypot (about twice as dear): forces are far from overflow; the sweep is serial.
  for (std::size_t i = 0; i < p.size(); ++i)
    sum += std::sqrt(p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i]);
  const double contacts = static_cast<double>(w.contact_count());
  if (contacts == 0.0) return 1.0;
  return (sum / static_cast<double>(p.size())) / (w.last_step().normal_force_sum / contacts);
}

double coordination(const World& w) {
  const StepStats& s = w.last_step();
  return static_cast<double>(2 * s.pair_contacts + s.wall_contacts) /
         static_cast<double>(w.particles().size());
}

SpecimenState measure_specimen(const World& w, const DirectShearSetup& s) {
  SpecimenState st;
  const Particles& p = w.particles();
  st.particle_count = p.size();
  double solids = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) solids += std::numbers::pi * p.radius[i] * p.radius[i];
  // Each sawtooth occupies half of its tooth band: measure between the mean lines.
  const double top = w.walls().bodies()[kPlaten].position.y - 0.5 * s.tooth_height;
  const double bottom = -0.5 * s.box_height + 0.5 * s.tooth_height;
  st.height = top - bottom;
  const double area = st.height * s.box_length;
  st.porosity = 1.0 - solids / area;
  st.void_ratio = st.porosity / (1.0 - st.porosity);
  st.coordination_number = coordination(w);
  st.unbalanced_ratio = unbalanced_ratio(w);
  st.order_psi6 = contact_order_psi6(w);
  return st;
}

// The work budget's part in a stage's error message.
std::string budget_note(const RunControl& control) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "the run's work budget of %.3g particle-steps is spent",
                control.max_particle_steps);
  return buf;
}

// Lowers a stage's step cap to what is left of the work budget, and says so in its message.
void capped_by_budget(std::int64_t& max_steps, std::string_view& reason, std::int64_t left,
                      const std::string& note) {
  if (left >= max_steps) return;
  max_steps = left;
  reason = note;
}

// The consolidation's second criterion (DirectShearSetup::plateau_steps): a window of steps at
// stress, restarted whenever the stress leaves the tolerance or the unbalanced ratio passes its
// bound; at its end the platen's travel over it decides.
struct Plateau {
  std::int64_t steps = 0;
  double start_y = 0.0;
  bool reached(const DirectShearSetup& s, bool at_stress, bool looked, double ratio,
               double platen_y) {
    if (!at_stress || (looked && ratio > s.plateau_unbalanced_ratio)) {
      steps = 0;
      return false;
    }
    if (steps++ == 0) start_y = platen_y;
    if (steps < s.plateau_steps) return false;
    steps = 0;
    return std::abs(platen_y - start_y) < s.plateau_height_change * s.box_height;
  }
};

std::unique_ptr<World> new_world(const DirectShearSetup& s) {
  auto w = std::make_unique<World>(world_config(s), growth_material(s));
  build_box(*w, s);
  return w;
}

// What the stages of one run share: the setup as asked, the caller's control, the platen servo,
// and the world. A preparation to a density makes a new world per try; the steps of the earlier
// ones count in the progress and the work budget.
struct Run {
  Run(const DirectShearSetup& s, const RunControl& c)
      : setup(s), control(c), servo(s, kPlaten), world(new_world(s)), budget(budget_note(c)) {}
  const DirectShearSetup& setup;
  const RunControl& control;
  PlatenServo servo;
  std::unique_ptr<World> world;
  std::int64_t earlier_steps = 0;
  std::string budget;  // budget_note(control)

  std::int64_t steps() const { return earlier_steps + world->step_count(); }
  void report(Stage stage, double fraction) const {
    if (control.on_progress) control.on_progress({stage, fraction, steps(), world->time()});
  }
  // Lowers a stage's step cap to what is left of the budget for `particles`.
  void cap(std::int64_t& max_steps, std::string_view& reason, std::size_t particles) const {
    capped_by_budget(max_steps, reason, budget_steps_left(control, particles, steps()), budget);
  }
};

// Stage 1, generation (MODEL.md §5.1): disks at reduced size between the tooth tips, grown
// against the fixed platen to a fraction of the target stress. Returns false when cancelled.
bool prepare(Run& run, const DirectShearSetup& s) {
  World& w = *run.world;
  run.report(Stage::generating, 0.0);
  const Sizes d = sizes(s);
  const double half = 0.5 * s.box_height, h = s.tooth_height;
  const PlacementSpec placement{{0.0, -half + h},
                                {s.box_length, half - h},
                                direct_shear_particle_count(s),
                                0.5 * d.d_min,
                                0.5 * d.d_max,
                                s.seed};
  place_disks_random(w, placement);
  GrowthSpec growth;
  growth.target_stress = s.growth_stress_fraction * s.normal_stress;
  growth.steps_per_event = static_cast<std::int64_t>(20.0 * std::max(1.0, s.box_height / 0.01));
  run.cap(growth.max_steps, growth.limit_reason, direct_shear_particle_count(s));
  if (grow_to_stress(
          w, growth, [&](const World& world) { return run.servo.stress(world); },
          [&] { return run.control.cancelled(); }) < 0)
    return false;
  run.report(Stage::generating, 1.0);
  return true;
}

// Stage 2, consolidation (MODEL.md §5.2): under the servo with mu_p, PFC local damping 0.7 for
// static equilibrium. Returns false when cancelled; the world is left at consolidation's end,
// still damped, and `specimen` holds what was measured there.
bool consolidate(Run& run, const DirectShearSetup& s, SpecimenState& specimen) {
  World& w = *run.world;
  PlatenServo& servo = run.servo;
  w.set_material(consolidation_material(s));
  w.set_local_damping(0.7);
  std::int64_t held = 0;
  StagePlan consolidation;
  consolidation.stage = Stage::consolidating;
  consolidation.max_steps = s.max_consolidation_steps;
  run.cap(consolidation.max_steps, consolidation.limit_reason, direct_shear_particle_count(s));
  consolidation.before_step = [&](World& world) { servo(world); };
  Plateau plateau;
  consolidation.done = [&](const World& world) {
    const double err = std::abs(servo.stress(world) / s.normal_stress - 1.0);
    // The unbalanced-force pass costs a sweep over the particles: look every 50 steps.
    const bool look = world.step_count() % 50 == 0;
    const double ratio = look ? unbalanced_ratio(world) : 0.0;
    const bool at_stress = err <= s.equilibrium_stress_tolerance;
    held = (at_stress && (!look || ratio <= s.equilibrium_unbalanced_ratio)) ? held + 1 : 0;
    return held > s.equilibrium_hold_steps ||
           plateau.reached(s, at_stress, look, ratio, world.walls().bodies()[kPlaten].position.y);
  };
  consolidation.fraction = [&](const World& world) {
    return 0.9 * std::min(1.0, servo.stress(world) / s.normal_stress) +
           0.1 * static_cast<double>(held) / static_cast<double>(s.equilibrium_hold_steps);
  };
  const std::int64_t before_consolidation = w.step_count();
  if (run_stage(w, consolidation, run.control) == RunOutcome::cancelled) return false;
  specimen = measure_specimen(w, s);
  specimen.normal_stress = servo.stress(w);
  specimen.consolidation_steps = w.step_count() - before_consolidation;
  specimen.growth_friction = s.growth_friction;
  specimen.consolidation_friction = s.consolidation_friction;
  return true;
}

// Stages 1 and 2 in the run's world, for `s` (the run's setup or a try of a preparation to a
// density). Returns false when cancelled.
bool make_specimen(Run& run, const DirectShearSetup& s, SpecimenState& specimen) {
  return prepare(run, s) && consolidate(run, s, specimen);
}

// The search of "Preparation to a density" (docs/SCENE.md): preparations at p in
// [0, kMaxPreparationFriction] until one lands within the tolerance of the target void ratio.
// e(p) rises with p, so each try narrows a bracket [lo, hi] around the target. While an end of
// the bracket is not measured, the next try is that end (which also shows a target out of
// reach); then the next p interpolates linearly between the ends (bisecting where the
// interpolation would hug an end). Each try runs in a new world, left in run.world: the one that
// landed is the specimen. Returns false when cancelled; run.earlier_steps counts the work of the
// tries before it.
bool prepare_to_void_ratio(Run& run, SpecimenState& specimen) {
  const DirectShearSetup& s = run.setup;
  struct End {
    double p, e;
    bool measured;
  };
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  End lo{0.0, kNaN, false}, hi{kMaxPreparationFriction, kNaN, false};
  double p = std::clamp(s.preparation_friction_guess, 0.0, kMaxPreparationFriction);
  double closest = kNaN;
  for (int tries = 1;; ++tries) {
    DirectShearSetup trial = s;
    const PreparationFrictions f = preparation_frictions(p);
    trial.growth_friction = f.growth;
    trial.consolidation_friction = f.consolidation;
    if (tries > 1) run.earlier_steps += run.world->step_count();
    run.world = new_world(trial);
    run.servo.restore(0.0, 0.0);
    if (!make_specimen(run, trial, specimen)) return false;
    const double e = specimen.void_ratio, gap = e - s.target_void_ratio;
    if (!(std::abs(closest - s.target_void_ratio) <= std::abs(gap))) closest = e;
    if (std::abs(gap) <= s.target_void_ratio_tolerance) {
      specimen.preparation_tries = tries;
      return true;
    }
    (gap < 0.0 ? lo : hi) = {p, e, true};
    const bool out_of_reach =
        (gap > 0.0 && p == 0.0) || (gap < 0.0 && p == kMaxPreparationFriction);
    if (out_of_reach || tries >= s.max_preparation_tries || hi.p - lo.p < 1e-3) {
      // The ends as measured by any try (a search that ran out of tries may have measured them).
      const double densest =
          lo.measured && lo.p == 0.0 ? lo.e : (hi.measured && hi.p == 0.0 ? hi.e : kNaN);
      const double loosest = hi.measured && hi.p == kMaxPreparationFriction
                                 ? hi.e
                                 : (lo.measured && lo.p == kMaxPreparationFriction ? lo.e : kNaN);
      throw PreparationOutOfReach(s.target_void_ratio, densest, loosest, closest);
    }
    if (!lo.measured) {
      p = lo.p;
    } else if (!hi.measured) {
      p = hi.p;
    } else {
      const double t = (s.target_void_ratio - lo.e) / (hi.e - lo.e);
      p = lo.p + std::clamp(t, 0.1, 0.9) * (hi.p - lo.p);
    }
  }
}

// The specimen: restored from the cache when it holds one under the setup's key, else prepared
// and consolidated (to a target density when one is set) and stored there. Returns false when
// cancelled; the world is left at consolidation's end.
bool obtain_specimen(Run& run, SpecimenCache* cache, DirectShearResult& r) {
  const DirectShearSetup& s = run.setup;
  const std::string key = cache ? specimen_key(s) : std::string();
  std::optional<SpecimenCheckpoint> cached;
  if (cache) {
    cached = cache->load(key);
    if (cached && cached->key != key) cached.reset();  // a store must not hand out another's
  }
  if (cached) {
    // The specimen as it was at the end of its consolidation: the run goes on from there.
    run.report(Stage::generating, 0.0);
    run.world->restore_state(cached->world);
    run.servo.restore(cached->servo_v_integral, cached->servo_w_integral);
    r.specimen = cached->specimen;
    r.specimen_from_cache = true;
    run.report(Stage::consolidating, 1.0);
    return true;
  }
  const auto t_specimen = std::chrono::steady_clock::now();
  if (s.target_void_ratio > 0.0) {
    if (!prepare_to_void_ratio(run, r.specimen)) return false;
  } else if (!make_specimen(run, s, r.specimen)) {
    return false;
  }
  if (cache) {
    SpecimenCheckpoint c;
    c.key = key;
    c.world = run.world->save_state();
    c.servo_v_integral = run.servo.v_integral();
    c.servo_w_integral = run.servo.w_integral();
    c.specimen = r.specimen;
    c.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_specimen).count();
    cache->store(c);
  }
  return true;
}

// The reference configuration of the shearing stage and the marked columns (MODEL.md §5.4).
void mark_reference(const World& w, const DirectShearSetup& s, DirectShearResult& r) {
  const Particles& p = w.particles();
  r.x0 = p.x;
  r.y0 = p.y;
  r.theta0 = p.theta;
  r.radius = p.radius;
  r.column.assign(p.size(), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double k = p.x[i] / s.box_length * 16.0 - 0.5;  // columns at (k + 0.5) L / 16
    const double c = std::round(k);
    if (c >= 0.0 && c < 16.0 && std::abs(k - c) * s.box_length / 16.0 < 0.5 * s.d50)
      r.column[i] = static_cast<std::int8_t>(c);
  }
}

// Stage 3, shearing (MODEL.md §5.4, §5.5): friction switch, reference configuration, marked
// columns; the lower box moves at the shear speed under the servo, with records of the boundary
// forces and the energy accounts. Returns false when cancelled.
bool shear(Run& run, ShearObserver* observer, DirectShearResult& r) {
  const DirectShearSetup& s = run.setup;
  World& w = *run.world;
  w.set_local_damping(0.0);
  w.set_material(s.material);
  if (s.shear_time_step_safety > 0.0) w.set_time_step_safety(s.shear_time_step_safety);
  mark_reference(w, s, r);
  auto& bodies = w.walls().bodies();
  const double platen_y0 = bodies[kPlaten].position.y, platen_a0 = bodies[kPlaten].angle;
  const double lower_x0 = bodies[kLower].position.x;
  bodies[kLower].velocity = {s.shear_velocity, 0.0};
  auto displacement = [&](const World& world) {
    return world.walls().bodies()[kLower].position.x - lower_x0;
  };
  // Forces are averaged over each record interval, as a logger sampling a load cell would, so a
  // record does not depend on which step it falls on; positions are taken at the record.
  struct Sums {
    double fx_upper = 0.0, fx_lower = 0.0, fy = 0.0, z = 0.0;
    std::int64_t n = 0;
  } sums;
  auto accumulate = [&](const World& world) {
    const auto& b = world.walls().bodies();
    sums.fx_upper += b[kUpper].force.x + b[kPlaten].force.x;
    sums.fx_lower -= b[kLower].force.x;
    sums.fy += b[kPlaten].force.y;
    sums.z += coordination(world);
    ++sums.n;
  };
  auto record = [&](const World& world) {
    const auto& b = world.walls().bodies();
    const double n = static_cast<double>(std::max<std::int64_t>(1, sums.n));
    const EnergyTally& e = world.energy();
    r.records.push_back({displacement(world), sums.fx_upper / n, sums.fx_lower / n, sums.fy / n,
                         b[kPlaten].position.y - platen_y0, b[kPlaten].angle - platen_a0,
                         sums.z / n, e.boundary_work, world.kinetic_energy(),
                         world.elastic_energy(), e.normal_dissipation, e.tangential_dissipation,
                         e.rolling_dissipation});
    sums = {};
    const ShearRecord& first = r.records.front();
    const ShearRecord& last = r.records.back();
    const double scale = std::max(std::abs(last.boundary_work - first.boundary_work),
                                  first.elastic_energy + first.kinetic_energy);
    const double residual = std::abs(energy_residual(first, last));
    if (residual > s.max_energy_residual * scale)
      throw NumericalInstability("energy_balance_error", residual / scale, s.max_energy_residual,
                                 world.step_count(),
                                 "energy residual over the work done since shearing began");
    if (observer) observer->on_record(world, r.records.size() - 1, last.displacement);
  };
  if (observer) observer->on_shear_start(w);
  w.set_energy_tracking(true);
  std::vector<double> snaps = s.snapshots;
  std::sort(snaps.begin(), snaps.end());
  std::size_t next_snap = 0;
  double next_record = 0.0;
  const std::int64_t before_shear = w.step_count();
  const auto t_shear = std::chrono::steady_clock::now();
  StagePlan shearing;
  shearing.stage = Stage::shearing;
  shearing.before_step = [&](World& world) { run.servo(world); };
  shearing.done = [&](const World& world) { return displacement(world) >= s.max_displacement; };
  shearing.fraction = [&](const World& world) { return displacement(world) / s.max_displacement; };
  shearing.record_due = [&](const World& world) {
    const double u = displacement(world);
    accumulate(world);
    r.max_overlap_ratio = std::max(r.max_overlap_ratio, world.last_step().max_overlap_ratio);
    while (next_snap < snaps.size() && u >= snaps[next_snap]) {
      r.snapshots.push_back({u, world.particles().x, world.particles().y, world.particles().theta});
      ++next_snap;
    }
    if (u + 1e-12 < next_record) return false;
    record(world);
    next_record += s.record_interval;
    return true;
  };
  // Shearing at a given speed takes a known number of steps; the step may shrink as contacts
  // stiffen, so allow three times that.
  shearing.max_steps =
      static_cast<std::int64_t>(3.0 * s.max_displacement / (s.shear_velocity * w.dt())) + 100000;
  run.cap(shearing.max_steps, shearing.limit_reason, w.particles().size());
  if (run_stage(w, shearing, run.control) == RunOutcome::cancelled) return false;
  if (r.records.empty() || r.records.back().displacement < displacement(w) - 1e-12) record(w);
  r.shear_steps = w.step_count() - before_shear;
  const double shear_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_shear).count();
  r.particle_steps_per_s =
      static_cast<double>(w.particles().size()) * static_cast<double>(r.shear_steps) / shear_s;
  return true;
}

// Stage 4, evaluation of the run (MODEL.md §8): the energy balance over the shearing stage from
// the first record (after the first shear step: the friction switch may rebuild the contact
// lists, so the state energies are taken once they exist), the largest residual of any record
// against the work the walls did in the stage; the step counts.
void evaluate(const Run& run, DirectShearResult& r) {
  const ShearRecord& r0 = r.records.front();
  auto dissipated = [](const ShearRecord& q) {
    return q.normal_dissipation + q.tangential_dissipation + q.rolling_dissipation;
  };
  r.initial_energy = r0.kinetic_energy + r0.elastic_energy;
  // The scale is the largest energy in play, the same one the stop rule at every record uses
  // (there: the work so far or the stored energy at the start): in a normal test the work grows
  // and the scale is the stage's work; in one that does almost no work (a frictionless specimen
  // that slides) the stored energy keeps the ratio meaningful instead of dividing by ~0.
  double scale = r.initial_energy;
  for (const ShearRecord& q : r.records)
    scale = std::max(scale, std::abs(q.boundary_work - r0.boundary_work));
  for (const ShearRecord& q : r.records) {
    const double residual =
        (q.boundary_work - r0.boundary_work) -
        (q.kinetic_energy + q.elastic_energy - r.initial_energy + dissipated(q) - dissipated(r0));
    r.energy_balance_error = std::max(r.energy_balance_error, std::abs(residual) / scale);
  }
  r.steps = run.steps();
  r.time_step = run.world->dt();
}

}  // namespace

double energy_residual(const ShearRecord& first, const ShearRecord& q) {
  auto dissipated = [](const ShearRecord& x) {
    return x.normal_dissipation + x.tangential_dissipation + x.rolling_dissipation;
  };
  return (q.boundary_work - first.boundary_work) -
         (q.kinetic_energy + q.elastic_energy - first.kinetic_energy - first.elastic_energy +
          dissipated(q) - dissipated(first));
}

PreparationFrictions preparation_frictions(double p) {
  if (p <= 1.0) return {0.0, std::max(0.0, p)};
  return {std::min(p, kMaxPreparationFriction) - 1.0, 1.0};
}

std::size_t direct_shear_particle_count(const DirectShearSetup& s) {
  const Sizes d = sizes(s);
  const double mean_area =
      std::numbers::pi / 4.0 * (d.d_min * d.d_min + d.d_min * d.d_max + d.d_max * d.d_max) / 3.0;
  return static_cast<std::size_t>(
      std::lround(s.target_area_fraction * s.box_length * s.box_height / mean_area));
}

std::string specimen_key(const DirectShearSetup& s) {
  std::string key = "shearbox-specimen engine=";
  key += engine_fingerprint();
  auto add = [&](const char* name, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %s=%a", name, v);  // exact: hexadecimal floating point
    key += buf;
  };
  add("box_length", s.box_length);
  add("box_height", s.box_height);
  add("thickness", s.thickness);
  add("d50", s.d50);
  add("dmax_over_dmin", s.dmax_over_dmin);
  add("tooth_height", s.tooth_height);
  add("tooth_pitch", s.tooth_pitch);
  const Material& m = s.material;
  add("density", m.density);
  add("shear_modulus", m.shear_modulus);
  add("poisson", m.poisson);
  add("rolling_friction", m.rolling_friction);
  add("damping_ratio_normal", m.damping_ratio_normal);
  add("damping_ratio_shear", m.damping_ratio_shear);
  add("rolling_damping_ratio", m.rolling_damping_ratio);
  add("consolidation_friction", s.consolidation_friction);
  add("growth_friction", s.growth_friction);
  add("growth_stress_fraction", s.growth_stress_fraction);
  if (s.target_void_ratio > 0.0) {  // the frictions are then searched, not given
    add("target_void_ratio", s.target_void_ratio);
    add("target_void_ratio_tolerance", s.target_void_ratio_tolerance);
    add("preparation_friction_guess", s.preparation_friction_guess);
    key += " max_preparation_tries=" + std::to_string(s.max_preparation_tries);
  }
  add("normal_stress", s.normal_stress);
  add("time_step_safety", s.time_step_safety);
  // The summation order, hence the last bits, depends on the thread count.
  key += " threads=" + std::to_string(s.threads);
  key += " seed=" + std::to_string(s.seed);
  add("target_area_fraction", s.target_area_fraction);
  add("equilibrium_stress_tolerance", s.equilibrium_stress_tolerance);
  add("equilibrium_unbalanced_ratio", s.equilibrium_unbalanced_ratio);
  key += " equilibrium_hold_steps=" + std::to_string(s.equilibrium_hold_steps);
  key += " plateau_steps=" + std::to_string(s.plateau_steps);
  add("plateau_height_change", s.plateau_height_change);
  add("plateau_unbalanced_ratio", s.plateau_unbalanced_ratio);
  key += " max_consolidation_steps=" + std::to_string(s.max_consolidation_steps);
  add("servo_gain", s.servo_gain);
  add("servo_integral_steps", s.servo_integral_steps);
  return key;
}

std::optional<DirectShearResult> run_direct_shear(const DirectShearSetup& s,
                                                  const RunControl& control,
                                                  ShearObserver* observer, SpecimenCache* cache) {
  if (!(s.shear_velocity > 0.0)) throw InvalidSetup("shear_velocity must be > 0");
  const auto t_start = std::chrono::steady_clock::now();
  Run run(s, control);
  DirectShearResult r;
  if (!obtain_specimen(run, cache, r) || !shear(run, observer, r)) return std::nullopt;
  evaluate(run, r);
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return r;
}

}  // namespace shearbox
