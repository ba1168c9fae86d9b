#pragma once
// Windows of up to 32 neighbouring centres built in one traversal (docs/algorithms.md §3).
//
// The centres of a group are consecutive in the Morton order of compute_roughness, so their
// windows overlap heavily. One worklist walks the union of the windows; every vertex carries a
// 32-bit mask of the windows it belongs to and a 32-bit mask of the balls it lies in. The ball
// test of a vertex is run once for all 32 centres (the floating-point test of WindowBuilder,
// lane by lane, so the decisions are the same bits), and a vertex is re-expanded only for the
// windows it has just joined, so each (vertex, window) pair is expanded once. Members and edge
// points of each window are exactly those of WindowBuilder::build; only their order differs
// (the union's worklist order instead of each window's breadth-first order).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"

namespace asperity::detail {

/// The instruction set of the 32-lane ball test. Results do not depend on it (IEEE double
/// subtractions, products, sums and comparisons in the same order in every lane, no FMA).
enum class WindowIsa { Sse2, Avx2 };

/// The instruction set in use: AVX2 when the CPU has it, unless forced.
WindowIsa window_isa();
/// Forces the instruction set for the whole process (tests compare the two bit for bit);
/// AVX2 on a CPU without it falls back to SSE2. Returns the one in use before.
WindowIsa force_window_isa(WindowIsa isa);

/// A vertex touched by a SharedWindowBuilder build: the balls it lies in, the windows it
/// belongs to, the windows it joined since its last expansion (non-zero: it is queued), and
/// whether its neighbours have slots (and ball masks) yet.
struct SharedWindowSlot {
  int32_t vertex;
  uint32_t inside, member, pending, ready;
};

class SharedWindowBuilder {
 public:
  static constexpr int kMaxLanes = 32;

  explicit SharedWindowBuilder(const Adjacency& adjacency);

  /// Builds W_r around each of `centres` (at most 32 distinct vertices; lane l is
  /// centres[l]) on positions `P`. Requires r > 0.
  void build(const Positions& P, std::span<const int32_t> centres, double r);

  int lanes() const { return lanes_; }
  /// The edge points of lane l: those of WindowBuilder::build, grouped by their member
  /// (`inside`), each group in the order of that member's neighbours.
  std::span<const EdgePoint> edge_points(int lane) const { return edges_[lane]; }
  /// Whether v belongs to the window of lane l.
  bool is_member(int lane, int32_t v) const {
    const int32_t s = slot_of_[v];
    return s != 0 && ((slots_[s - 1].member >> lane) & 1u) != 0;
  }
  /// Members of lane l (the centre first, then in the union's worklist order).
  void members(int lane, std::vector<int32_t>& out) const;
  /// sums[l] = the sum of values over the members of lane l (in the union's worklist order),
  /// counts[l] = their number.
  void member_sums(std::span<const double> values, double* sums, int64_t* counts) const;

  /// Neighbour expansions of the last build (each expansion scans a vertex's neighbours
  /// once for every window that vertex has just joined) and the neighbours they scanned,
  /// for benchmarks.
  int64_t expansions() const { return expansions_; }
  int64_t scans() const { return scans_; }

 private:
  const Adjacency& adjacency_;
  int lanes_ = 0;
  std::array<int32_t, kMaxLanes> centres_{};
  using Slot = SharedWindowSlot;
  std::vector<int32_t> slot_of_;  // #V: 1 + the slot of a vertex touched by this build, or 0
  std::vector<Slot> slots_;       // the first nslots_ are in use
  size_t nslots_ = 0;
  std::vector<int32_t> queue_;   // slots, first in first out
  std::vector<int32_t> joined_;  // slots in the order they joined their first window
  size_t njoined_ = 0;
  std::vector<double> stage_;  // coordinates of edge points for the AVX2 sphere exits
  std::array<std::vector<EdgePoint>, kMaxLanes> edges_;
  int64_t expansions_ = 0, scans_ = 0;
};

/// kav-style means of `values` over W_r(v) for every vertex v: the centre, each member once
/// and each edge point once (window_mean). `shared`: groups of 32 consecutive vertices
/// share one traversal (SharedWindowBuilder); otherwise one WindowBuilder window per vertex.
/// The two differ only in summation order.
Eigen::VectorXd window_means(const Positions& P, const Adjacency& adjacency,
                             std::span<const double> values, double r, Threads threads,
                             bool shared);

}  // namespace asperity::detail
