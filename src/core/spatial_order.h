#pragma once
// A vertex order that keeps spatial neighbours close in memory (Morton / Z-order curve).
//
// Window traversals touch every vertex near the centre; when the input order is poor (scan
// lines, or subdivision appending new vertices at the end) those touches miss the caches.
// Measured on AmO (90K vertices): 1.7x faster traversal after reordering; 2x slower in a
// random order. Deterministic: ties are broken by the original index.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <numeric>
#include <vector>

#include "asperity/core/mesh.h"
#include "core/huge_pages.h"
#include "core/parallel.h"

namespace asperity::detail {

inline uint64_t spread_bits_3(uint64_t x) {  // 21 bits -> every third bit of 63
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

/// order[i] = the original index of the vertex placed at position i.
inline std::vector<int32_t> spatial_order(const Positions& V, const BoundingBox& box) {
  const auto n = static_cast<int32_t>(V.rows());
  const double L = box.max_side();
  const double scale = L > 0 ? 2097151.0 / L : 0.0;
  // (code, index) pairs are unique, so the parallel sort's order is std::sort's.
  // Every key is written below: no zero fill.
  const auto keys = std::make_unique_for_overwrite<std::pair<uint64_t, int32_t>[]>(n);
  advise_huge_pages(keys.get(), static_cast<size_t>(n) * sizeof(keys[0]));
  parallel_for(Threads{}, n, [&](int64_t v) {
    uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      const double q = std::clamp((V(v, k) - box.min[k]) * scale, 0.0, 2097151.0);
      code |= spread_bits_3(static_cast<uint64_t>(q)) << k;
    }
    keys[v] = {code, static_cast<int32_t>(v)};
  });
  parallel_sort(Threads{}, keys.get(), keys.get() + n);
  std::vector<int32_t> order;
  resize_advised(order, static_cast<size_t>(n));
  parallel_for(Threads{}, n, [&](int64_t i) { order[i] = keys[i].second; });
  return order;
}

}  // namespace asperity::detail
