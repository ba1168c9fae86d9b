#pragma once
// SplitMix64: a tiny, well-mixed 64-bit generator with a fixed definition, so a seed (or a
// watermark key) gives the same sequence on every platform, compiler and standard library,
// unlike std::uniform_real_distribution whose output is implementation-defined.

#include <cstdint>

namespace asperity::detail {

struct SplitMix64 {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) on a 53-bit grid.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [-1, 1] on a 53-bit grid, both ends reachable.
  double symmetric() {
    return static_cast<double>(next() >> 11) * (2.0 / 9007199254740991.0) - 1.0;
  }
};

}  // namespace asperity::detail
