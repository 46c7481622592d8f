// Numerical heating against the time step (docs/NUMERICS.md §1). The loaded 400-disk box of the
// stability test (tests/engine/support.hpp), 100 kPa, then 10^5 steps of cyclic shear (roof
// +-0.3 mm at 20 Hz). Prints the peak kinetic energy of each block of 10^4 steps; a time step
// that over-runs a damped mode shows as kinetic energy far above the physical level.
// Usage: timestep_heating [--safety S] [--damping BETA] [--rolling MU_R] [--seed K]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/errors.hpp"
#include "tests/engine/support.hpp"

using namespace shearbox;

int main(int argc, char** argv) {
  double safety = 0.5, damping = 1.0, rolling = 0.1;
  std::uint64_t seed = 3;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string a = argv[k];
    if (a == "--safety")
      safety = std::atof(argv[k + 1]);
    else if (a == "--damping")
      damping = std::atof(argv[k + 1]);
    else if (a == "--rolling")
      rolling = std::atof(argv[k + 1]);
    else if (a == "--seed")
      seed = std::strtoull(argv[k + 1], nullptr, 10);
    else
      return std::fprintf(stderr, "unknown option %s\n", a.c_str()), 2;
  }
  const double side = 0.014;
  WorldConfig c = test::box_world_config(side);
  c.time_step.safety = safety;
  Material prep = test::grains();
  prep.friction = 0.1;
  World w(c, prep);
  test::fill_loaded_box(w, side, 400, 0.175e-3, 0.525e-3, seed, 100e3);
  Material m = test::grains();
  m.rolling_friction = rolling;
  m.damping_ratio_normal = m.damping_ratio_shear = damping;
  w.set_material(m);
  const double amplitude = 0.3e-3, omega = 2.0 * M_PI / 0.05;
  double ke = 0.0, overlap = 0.0;
  try {
    for (int s = 1; s <= 100000; ++s) {
      w.walls().bodies()[2].velocity = {amplitude * omega * std::cos(omega * w.time()), 0.0};
      w.step();
      ke = std::max(ke, w.last_step().kinetic_energy);
      overlap = std::max(overlap, w.last_step().max_overlap_ratio);
      if (s % 10000 == 0) {
        std::printf(
            "steps %6d  dt %.3g s  peak kinetic energy %.3g J  max overlap ratio %.3f  "
            "wall stress %.0f Pa\n",
            s, w.dt(), ke, overlap, test::mean_wall_stress(w, side));
        ke = overlap = 0.0;
      }
    }
  } catch (const NumericalInstability& e) {
    std::printf("stopped: %s\n", e.what());
    return 1;
  }
  return 0;
}
