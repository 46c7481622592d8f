// Seeded random numbers with results fixed by the seed alone: std::mt19937_64 is specified bit
// for bit by the standard, while the std distributions are not, so the doubles are made here.
#pragma once

#include <cstdint>
#include <random>

namespace shearbox {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1): the top 53 bits of one draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace shearbox
