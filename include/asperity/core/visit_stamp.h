#pragma once
/// \file visit_stamp.h
/// \brief The one visited-set of asperity's graph walks: a stamp per index instead of a set.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace asperity {

/// Marks indices in [0, n) during one walk; begin() starts the next walk with every index
/// unmarked in O(1) (a fresh stamp value; the array is cleared once every 2^32 - 1 walks,
/// when the stamp wraps around). One per thread: walks with a per-thread VisitStamp write no
/// shared state.
class VisitStamp {
 public:
  VisitStamp() = default;
  explicit VisitStamp(size_t n) : stamp_(n, 0) {}

  size_t size() const { return stamp_.size(); }

  /// Starts a new walk: no index is marked.
  void begin() {
    if (++current_ == 0) {  // wrapped around: forget every old mark once
      std::fill(stamp_.begin(), stamp_.end(), 0);
      current_ = 1;
    }
  }
  bool marked(int32_t i) const { return stamp_[static_cast<size_t>(i)] == current_; }
  void mark(int32_t i) { stamp_[static_cast<size_t>(i)] = current_; }
  /// Marks i; true when it was not marked yet in this walk.
  bool visit(int32_t i) {
    uint32_t& s = stamp_[static_cast<size_t>(i)];
    if (s == current_) return false;
    s = current_;
    return true;
  }

  /// Raw access for branch-free inner loops: index i is marked iff data()[i] == current().
  uint32_t* data() { return stamp_.data(); }
  uint32_t current() const { return current_; }

 private:
  std::vector<uint32_t> stamp_;
  uint32_t current_ = 0;
};

}  // namespace asperity
