#pragma once
// Disjoint sets with path halving and union by index (deterministic roots), and the same
// for unions made by several threads at once.

#include <atomic>
#include <cstdint>
#include <numeric>
#include <utility>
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

/// UnionFind whose unite() and find() may run on several threads at once (lock-free). A set's
/// root is its smallest element whatever the order of the unions, so the roots, and their
/// count, are those of the serial UnionFind once every union is done.
class ConcurrentUnionFind {
 public:
  explicit ConcurrentUnionFind(int64_t n) : parent_(static_cast<size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int32_t find(int32_t x) {
    for (int32_t p = load(x); p != x; p = load(x)) {
      // Path halving: x's grandparent is still an ancestor of x, whoever moved it.
      const int32_t g = load(p);
      if (g != p) link(x).compare_exchange_weak(p, g, std::memory_order_relaxed);
      x = g;
    }
    return x;
  }
  void unite(int32_t a, int32_t b) {
    while (true) {
      a = find(a);
      b = find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);  // hang the larger root under the smaller
      int32_t expected = a;
      if (link(a).compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
    }
  }
  /// Whether x is a root; exact once the unions are done.
  bool is_root(int32_t x) { return load(x) == x; }

 private:
  std::atomic_ref<int32_t> link(int32_t x) { return std::atomic_ref<int32_t>(parent_[x]); }
  int32_t load(int32_t x) { return link(x).load(std::memory_order_relaxed); }
  std::vector<int32_t> parent_;
};

}  // namespace asperity::detail
