#include "simd_level.hpp"

#include <algorithm>

#include "simd_dispatch.hpp"

namespace shearbox {

SimdLevel machine_simd_level() {
#if SHEARBOX_HAS_CPU_DISPATCH
  // A property of the machine: asked once.
  static const SimdLevel level = __builtin_cpu_supports("avx512f") ? SimdLevel::avx512
                                 : __builtin_cpu_supports("avx2")  ? SimdLevel::avx2
                                                                   : SimdLevel::baseline;
  return level;
#else
  return SimdLevel::baseline;
#endif
}

SimdLevel usable_simd_level(SimdLevel requested) {
  const SimdLevel machine = machine_simd_level();
  return requested == SimdLevel::best ? machine : std::min(requested, machine);
}

std::string_view simd_level_name(SimdLevel level) {
  switch (level) {
    case SimdLevel::baseline:
      return "baseline";
    case SimdLevel::avx2:
      return "avx2";
    case SimdLevel::avx512:
      return "avx512";
    case SimdLevel::best:
      break;
  }
  return "best";
}

std::optional<SimdLevel> parse_simd_level(std::string_view name) {
  for (const SimdLevel l :
       {SimdLevel::baseline, SimdLevel::avx2, SimdLevel::avx512, SimdLevel::best})
    if (simd_level_name(l) == name) return l;
  return std::nullopt;
}

}  // namespace shearbox
