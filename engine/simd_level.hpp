// Which SIMD instruction set the engine's vectorised passes run with (docs/NUMERICS.md §9). The
// build compiles each of those passes for baseline x86-64 (SSE2), AVX2 and AVX-512F and chooses
// at run time, so one binary runs on any x86-64 and uses the widest vectors the CPU has. None of
// the builds contracts to fused multiply-adds and every root and quotient is correctly rounded,
// so all levels give the same results bit for bit (tested); a level is a speed setting only.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace shearbox {

enum class SimdLevel : std::uint8_t { baseline, avx2, avx512, best };

// The widest level this machine and this build can run: baseline where the build has no run-time
// dispatch (the sanitizer builds, other compilers and architectures).
SimdLevel machine_simd_level();
// `requested` lowered to what the machine can run (best: the machine's level).
SimdLevel usable_simd_level(SimdLevel requested);

std::string_view simd_level_name(SimdLevel level);
std::optional<SimdLevel> parse_simd_level(std::string_view name);

}  // namespace shearbox
