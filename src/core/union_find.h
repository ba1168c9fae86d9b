#pragma once
// Disjoint sets with path halving and union by index (deterministic roots).

#include <cstdint>
#include <numeric>
#include <vector>

namespace asperity::detail {

class UnionFind {
 public:
  explicit UnionFind(int64_t n = 0) { reset(n); }
  /// n singletons again, reusing the storage.
  void reset(int64_t n) {
    parent_.resize(static_cast<size_t>(n));
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int32_t find(int32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(int32_t a, int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b)
      parent_[b] = a;
    else
      parent_[a] = b;
  }

 private:
  std::vector<int32_t> parent_;
};

}  // namespace asperity::detail
