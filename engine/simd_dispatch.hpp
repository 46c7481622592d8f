// Running a vectorised pass at a SimdLevel (engine/simd_level.hpp). Internal to the engine.
//
// at_simd_level(level, f) calls f() from a function compiled for that level's instruction set,
// with everything f calls inlined into it (gnu::flatten), so the loops inside f are vectorised
// for those registers. Only the passes written this way are built for AVX2 / AVX-512: the rest
// of the engine stays baseline x86-64 and the binary runs on any x86-64 CPU.
#pragma once

#include "simd_level.hpp"

// GCC and Clang on x86-64 Linux (the target attribute and __builtin_cpu_supports). Not in the
// sanitizer builds: instrumented code and per-ISA clones do not mix well, and those builds check
// correctness, not speed.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define SHEARBOX_HAS_CPU_DISPATCH 1
#else
#define SHEARBOX_HAS_CPU_DISPATCH 0
#endif

namespace shearbox::simd {

#if SHEARBOX_HAS_CPU_DISPATCH
// prefer-vector-width=512: without it GCC may keep AVX-512 code to 256-bit vectors.
template <class F>
[[gnu::target("avx512f,prefer-vector-width=512"), gnu::flatten]] inline void run_avx512(
    const F& f) {
  f();
}
template <class F>
[[gnu::target("avx2"), gnu::flatten]] inline void run_avx2(const F& f) {
  f();
}
#endif

template <class F>
inline void at_simd_level(SimdLevel level, const F& f) {
#if SHEARBOX_HAS_CPU_DISPATCH
  if (level == SimdLevel::avx512) return run_avx512(f);
  if (level == SimdLevel::avx2) return run_avx2(f);
#endif
  (void)level;
  f();
}

}  // namespace shearbox::simd
