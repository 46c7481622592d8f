// Engine throughput: a dense, loaded, sheared packing of N disks; prints particle-steps per second
// over the shear stage. Usage:
//   engine_throughput [--particles N] [--threads T] [--steps S] [--rolling MU_R] [--seed K]
//                     [--skin S_OVER_MEAN_R] [--friction MU] [--state FILE]
//                     [--simd baseline|avx2|avx512|best] [--energy 0|1]
// --simd caps the instruction set of the vectorised passes (default best: the machine's).
// --state FILE keeps the grown packing there: a later run with the same size and seed starts
// from it instead of growing again (for A/B pairs of builds: growth is most of a run's time).
// --skin sets the Verlet skin as a multiple of the mean radius (default 0.2, the engine's);
// --friction the shearing friction (default 0.5; 0 takes the engine's frictionless path).
// --energy 1 keeps the energy accounts while shearing, as the scene does (default 0).
// The scene mirrors bench/lammps (diameters uniform 0.35–1.05 mm, Hertz–Mindlin with
// history, mu = 0.5, 100 kPa, shear at I ~ 1e-3), inside sawtooth platens and fixed side walls.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>

#include "engine/checkpoint.hpp"
#include "engine/packing.hpp"
#include "engine/world.hpp"
#include "tests/engine/support.hpp"

using namespace shearbox;

namespace {

struct Options {
  std::size_t particles = 10000;
  int threads = 1;
  std::int64_t steps = 20000;
  double rolling = 0.0;
  std::uint64_t seed = 1;
  double skin = 0.0;  // x mean radius; 0 = the engine's default
  double friction = 0.5;
  bool energy = false;  // the energy accounts, as the scene's shearing stage keeps them
  std::string state;  // file of the grown packing; empty: always grow
  SimdLevel simd = SimdLevel::best;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string a = argv[k];
    const char* v = argv[k + 1];
    if (a == "--particles")
      o.particles = std::strtoul(v, nullptr, 10);
    else if (a == "--threads")
      o.threads = std::atoi(v);
    else if (a == "--steps")
      o.steps = std::strtoll(v, nullptr, 10);
    else if (a == "--rolling")
      o.rolling = std::atof(v);
    else if (a == "--seed")
      o.seed = std::strtoull(v, nullptr, 10);
    else if (a == "--skin")
      o.skin = std::atof(v);
    else if (a == "--friction")
      o.friction = std::atof(v);
    else if (a == "--energy")
      o.energy = std::atoi(v) != 0;
    else if (a == "--state")
      o.state = v;
    else if (a == "--simd") {
      const auto level = parse_simd_level(v);
      if (!level) {
        std::fprintf(stderr, "--simd takes baseline, avx2, avx512 or best, not %s\n", v);
        std::exit(2);
      }
      o.simd = *level;
    } else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

// Appends sawtooth points after (x0, y) up to x1 at height y, teeth of pitch `tooth` pointing `dir`
// (+1 up, -1 down).
void add_sawtooth(Polyline& line, double x0, double x1, double y, double tooth, int dir) {
  const int n = 2 * static_cast<int>(std::ceil((x1 - x0) / tooth));  // even: ends at height y
  for (int k = 1; k <= n; ++k)  // k = 0 is the point the line already ends at
    line.points.push_back({x0 + (x1 - x0) * k / n, y + ((k % 2) ? dir * 0.5 * tooth : 0.0)});
}

// What the grown packing is kept under. Not the engine build, so that A/B pairs of two builds
// time the same shearing from the same packing; not the thread count either, so a 2-thread run
// may start from a packing grown on one thread (the last bits differ, the scene does not).
std::string state_key(const Options& o) {
  return "engine_throughput n=" + std::to_string(o.particles) + " seed=" + std::to_string(o.seed) +
         " skin=" + std::to_string(o.skin);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  const double r_min = 0.175e-3, r_max = 0.525e-3, stress = 100e3;
  // Box with the LAMMPS scene's aspect (88 x 58 mm at 10^4 disks), area fraction ~0.83 when dense.
  const double mean_area = M_PI * (r_min * r_min + r_min * r_max + r_max * r_max) / 3.0;
  const double area = static_cast<double>(o.particles) * mean_area / 0.83;
  const double width = std::sqrt(area * 88.0 / 58.0), height = area / width;
  const double tooth = 1.4e-3;

  WorldConfig c = test::test_world({-0.3 * width, -0.3 * height}, {1.3 * width, 1.3 * height});
  c.threads = o.threads;
  c.simd = o.simd;
  // Mean radius of the uniform size distribution: (r_min + r_max) / 2.
  if (o.skin > 0.0) c.skin = o.skin * 0.5 * (r_min + r_max);
  Material prep = test::grains();
  prep.friction = 0.1;
  prep.wall_friction = 0.1;
  World w(c, prep);
  // A small direct shear box: the upper box (side walls of the upper half, sawtooth roof and a
  // flange on the right) is fixed; the lower box (side walls, sawtooth floor, flange on the left)
  // moves right. Flanges close the gaps that open between the halves at the shear plane.
  const double mid = 0.5 * height, flange = 0.2 * width;
  WallBody upper, lower;
  upper.name = "upper";
  lower.name = "lower";
  Polyline up{{{0.0, mid}, {0.0, height}}, false};
  add_sawtooth(up, 0.0, width, height, tooth, +1);
  up.points.push_back({width, mid});
  up.points.push_back({width + flange, mid});
  Polyline low{{{-flange, mid}, {0.0, mid}, {0.0, 0.0}}, false};
  add_sawtooth(low, 0.0, width, 0.0, tooth, -1);
  low.points.push_back({width, mid});
  upper.polylines.push_back(up);
  lower.polylines.push_back(low);
  w.walls().add(upper);
  w.walls().add(lower);

  const auto t_prep = std::chrono::steady_clock::now();
  std::int64_t grow_steps = 0;
  std::optional<SpecimenCheckpoint> saved;
  if (!o.state.empty()) {
    std::ifstream in(o.state, std::ios::binary | std::ios::ate);
    std::string bytes;
    if (in) {
      bytes.resize(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())));
      in.seekg(0);
      in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    if (in) saved = decode_checkpoint(bytes);
    if (saved && saved->key != state_key(o)) saved.reset();  // another size or seed
  }
  if (saved) {
    w.restore_state(saved->world);
  } else {
    place_disks(w, {{0.0, 0.0}, {width, height}, o.particles, r_min, r_max, o.seed});
    GrowthSpec g;
    g.target_stress = stress;
    // Let a stress wave cross the box between growth events, or the walls lag the interior and
    // the growth overshoots into huge overlaps: ~20 steps per 10 mm of box height.
    g.steps_per_event = static_cast<std::int64_t>(20.0 * std::max(1.0, height / 0.01));
    grow_steps = grow_to_stress(w, g, [&](const World& world) {
      const auto& b = world.walls().bodies();
      return 0.5 * (std::abs(b[0].force.y) + std::abs(b[1].force.y)) / (width * c.thickness);
    });
    if (!o.state.empty()) {
      SpecimenCheckpoint cp;
      cp.key = state_key(o);
      cp.world = w.save_state();
      std::ofstream(o.state, std::ios::binary) << encode_checkpoint(cp);
    }
  }
  const double prep_s = seconds_since(t_prep);
  std::fprintf(stderr,
               "grown in %lld steps (%.1f s): max overlap ratio %.3f, kinetic energy %.3g J\n",
               static_cast<long long>(grow_steps), prep_s, w.last_step().max_overlap_ratio,
               w.last_step().kinetic_energy);

  Material shear = test::grains();  // mu 0.5 / 0.9, damping ratios 1
  shear.rolling_friction = o.rolling;
  shear.friction = o.friction;
  w.set_material(shear);
  // Shear at inertial number I = gamma_dot d50 sqrt(rho / sigma) = 1e-3 with gamma_dot = v /
  // h_band, h_band = 10 d50 (MODEL.md §5.4).
  const double d50 = 0.7e-3, v = 1e-3 * 10.0 * d50 / (d50 * std::sqrt(shear.density / stress));
  w.walls().bodies()[1].velocity = {v, 0.0};
  w.set_energy_tracking(o.energy);
  w.run(1000);  // warm-up: the shear front starts, the lists settle

  const std::int64_t builds0 = w.neighbor_builds();
  const auto t0 = std::chrono::steady_clock::now();
  w.run(o.steps);
  const double wall = seconds_since(t0);
  const double rate = static_cast<double>(o.particles) * static_cast<double>(o.steps) / wall;
  std::printf(
      "scene: %zu disks, box %.1f x %.1f mm, threads %d, rolling %.2f; prep %.1f s (%lld growth "
      "steps)\n",
      o.particles, width * 1e3, height * 1e3, o.threads, o.rolling, prep_s,
      static_cast<long long>(grow_steps));
  std::printf(
      "shear: %lld steps in %.2f s, dt %.3g s, contacts/particle %.2f, list entries/particle "
      "%.2f, rebuilds %lld, max overlap ratio %.3f\n",
      static_cast<long long>(o.steps), wall, w.dt(),
      static_cast<double>(w.contact_count()) / static_cast<double>(o.particles),
      static_cast<double>(w.pair_list().entries()) / static_cast<double>(o.particles),
      static_cast<long long>(w.neighbor_builds() - builds0), w.last_step().max_overlap_ratio);
  std::printf("skin %.3g mm, friction %.3g, simd %s\n", w.skin() * 1e3, o.friction,
              std::string(simd_level_name(w.simd_level())).c_str());
  std::printf("particle_steps_per_s=%.4g\n", rate);
  return 0;
}
