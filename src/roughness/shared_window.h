#pragma once
// Windows of up to 64 neighbouring centres built in one traversal (docs/algorithms.md §3).
//
// The centres of a group are consecutive in the Morton order of compute_roughness, so their
// windows overlap heavily. One worklist walks the union of the windows; every vertex carries a
// 64-bit mask of the windows it belongs to and a 64-bit mask of the balls it lies in. The ball
// test of a vertex is run once for all 64 centres (the floating-point test of WindowBuilder,
// lane by lane, so the decisions are the same bits), and a vertex is re-expanded only for the
// windows it has just joined, so each (vertex, window) pair is expanded once. Members and edge
// points of each window are exactly those of WindowBuilder::build; only their order differs
// (the union's worklist order instead of each window's breadth-first order).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/roughness/smoothing.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"

namespace asperity::detail {

/// The instruction set of the 64-lane ball test, the sphere exits, the segment lengths and
/// the bit counts. Results do not depend on it (IEEE double subtractions, products, sums,
/// quotients, square roots and comparisons in the same order in every lane, no FMA; integer
/// bit counts and lane lists). Avx2 includes POPCNT, BMI1, BMI2 and LZCNT (ASPERITY_V3);
/// Avx512 is those and AVX-512 F, DQ, BW and VBMI2 (eight lanes at a time, byte compression
/// for the lanes of a crossing).
enum class WindowIsa { Sse2, Avx2, Avx512 };

/// The target of the copies of the hot scalar loops that run from the Avx2 level on: x86-64-v3
/// without its FMA, i.e. AVX2 (three-operand VEX forms of the scalar code), BMI1, BMI2, LZCNT
/// and POPCNT (shifts by a register without the count in CL, and-not, bit scans). Without FMA
/// no product and sum can be contracted, whatever -ffp-contract says, so the floating-point
/// results are those of the baseline copies, bit for bit.
#define ASPERITY_V3 __attribute__((target("avx2,bmi,bmi2,lzcnt,popcnt")))

/// The instruction set in use: the best the CPU has, unless forced.
WindowIsa window_isa();
/// Forces the instruction set for the whole process (tests compare them bit for bit); one
/// the CPU lacks falls back to the best below it. Returns the one in use before.
WindowIsa force_window_isa(WindowIsa isa);
/// The name of an instruction set, for benchmarks ("SSE2", "AVX2", "AVX-512").
const char* window_isa_name(WindowIsa isa);

/// The number of set bits of x. std::popcount is a library call on the baseline x86-64
/// (no POPCNT instruction), too slow for the per-edge-point lookups.
constexpr int bit_count(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555u);
  x = (x & 0x3333333333333333u) + ((x >> 2) & 0x3333333333333333u);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Fu;
  return static_cast<int>((x * 0x0101010101010101u) >> 56);
}

/// A vertex touched by a SharedWindowBuilder build: the balls it lies in, the windows it
/// belongs to, the windows it joined since its last expansion (non-zero: it is queued), once
/// its neighbours have slots (and ball masks) where the slots of its neighbours are listed
/// (-1 before; every member has been expanded, and only members are), which is also where
/// the crossing indices of its neighbours start (SharedWindowBuilder::crossing_index). 32
/// bytes, so that no slot straddles two cache lines.
struct SharedWindowSlot {
  uint64_t inside, member, pending;
  int32_t vertex, neighbours;
};

/// An edge of the union that some windows of the group cross: `inside` belongs to each of
/// `lanes`, `outside` lies outside each of their balls. Lane l's edge point on it is
/// `exits()[first + popcount(lanes & (2^l - 1))]` (SharedWindowBuilder::point_index): the
/// edge points of a crossing are stored together, by increasing lane. `half_edge` is the
/// index of `outside` in adjacency.neighbors (in the row of `inside`), `row` where the
/// crossing indices of the neighbours of `inside` start (SharedWindowBuilder::crossing_at),
/// so that the crossings of the other edges of its faces are found without a search.
struct SharedCrossing {
  uint64_t lanes;
  int32_t inside, outside, edge, first, half_edge, row;
};

class SharedWindowBuilder {
 public:
  static constexpr int kMaxLanes = 64;
  /// Rows up to this length are scanned rather than bisected (row_rank).
  static constexpr int32_t kScanRow = 32;

  /// The number of entries of the sorted row [begin, end) below x (its lower bound): counted
  /// without branches in a row of up to kScanRow entries (a bisection's branches there are
  /// unpredictable), bisected in a longer one (a vertex of high valence would make a scan
  /// quadratic in the valence).
  static int32_t row_rank(const int32_t* begin, const int32_t* end, int32_t x) {
    if (end - begin > kScanRow)
      return static_cast<int32_t>(std::lower_bound(begin, end, x) - begin);
    int32_t j = 0;
    for (const int32_t* q = begin; q != end; ++q) j += *q < x;
    return j;
  }

  explicit SharedWindowBuilder(const Adjacency& adjacency);

  /// Builds W_r around each of `centres` (at most 64 distinct vertices; lane l is
  /// centres[l]) on positions `P`. Requires r > 0. The edge points are stored by crossing
  /// (crossings(), exits()); `lane_lists` also copies them into one list per lane
  /// (edge_points), which the callers that work by crossing do without; `point_positions`
  /// asks for the edge points themselves where they come with the exits
  /// (point_positions()).
  void build(const Positions& P, std::span<const int32_t> centres, double r, bool lane_lists = true,
             bool point_positions = false);

  int lanes() const { return lanes_; }
  int32_t centre(int lane) const { return centres_[lane]; }
  /// The edge points of lane l (built with lane_lists): those of WindowBuilder::build,
  /// grouped by their member (`inside`), each group in the order of that member's neighbours.
  std::span<const EdgePoint> edge_points(int lane) const { return edges_[lane]; }
  /// Number of edge points of lane l (whether or not built with lane_lists).
  size_t edge_point_count(int lane) const { return counts_[lane]; }

  /// The crossed edges of the union, in the order of their members' worklist and then of
  /// each member's neighbours, so each lane meets its edge points in the order of
  /// edge_points(lane). One crossing serves every window that crosses that edge from that
  /// side, which is what lets the callers share per-edge work (faces, normals) among them.
  std::span<const SharedCrossing> crossings() const { return {crossings_.data(), ncrossings_}; }
  /// Exit parameters t of the edge points, by crossing (see SharedCrossing).
  std::span<const double> exits() const { return {exits_.data(), npoints_}; }
  /// The edge points themselves (a + t (b - a), parallel to exits()) when built with
  /// point_positions and the AVX-512 instruction set, which forms them with the exits;
  /// otherwise empty (the caller forms them).
  std::span<const Eigen::Vector3d> point_positions() const {
    return {positions_.data(), npositions_};
  }
  /// The lane and the crossing of each edge point (parallel to exits()), so that callers can
  /// work in one flat loop over the points.
  std::span<const uint8_t> point_lanes() const { return {point_lane_.data(), npoints_}; }
  std::span<const int32_t> point_crossings() const { return {point_crossing_.data(), npoints_}; }
  static int32_t point_index(const SharedCrossing& c, int lane) {
    return c.first + bit_count(c.lanes & ((uint64_t{1} << lane) - 1u));
  }
  /// The index in crossings() of the edge from `inside` to its neighbour `outside`, or -1 when
  /// no window crosses it from that side (or they are not neighbours).
  int32_t crossing_index(int32_t inside, int32_t outside) const {
    const int32_t s = slot_of_[inside];
    const int32_t base = s != 0 ? slots_[s - 1].neighbours : -1;
    if (base < 0) return -1;
    const int32_t* const nb = adjacency_.neighbors.data();
    const int32_t begin = adjacency_.offsets[inside], end = adjacency_.offsets[inside + 1];
    // The position of `outside` among the (sorted) neighbours (a vertex of high valence is
    // asked once per crossing of its window).
    const int32_t j = row_rank(nb + begin, nb + end, outside);
    row_probes_ +=
        end - begin <= kScanRow ? end - begin : std::bit_width(static_cast<uint32_t>(end - begin));
    return begin + j < end && nb[begin + j] == outside ? crossing_at_[base + j] : -1;
  }

  /// crossing_index(inside, x) for the neighbour x at position j of the (sorted) row of a
  /// member `inside`, given the `row` of one of its crossings.
  int32_t crossing_at(int32_t row, int32_t j) const { return crossing_at_[row + j]; }
  /// crossing_index(v, x) for the neighbour x at position j of the row of v.
  int32_t crossing_at_position(int32_t v, int32_t j) const {
    const int32_t s = slot_of_[v];
    const int32_t base = s != 0 ? slots_[s - 1].neighbours : -1;
    return base < 0 ? -1 : crossing_at_[base + j];
  }

  /// The windows v belongs to (a bit per lane).
  uint64_t member_mask(int32_t v) const {
    const int32_t s = slot_of_[v];
    return s != 0 ? slots_[s - 1].member : uint64_t{0};
  }
  /// Whether v belongs to the window of lane l.
  bool is_member(int lane, int32_t v) const { return ((member_mask(v) >> lane) & 1u) != 0; }
  /// Members of lane l (the centre first, then in the union's worklist order).
  void members(int lane, std::vector<int32_t>& out) const;
  /// f(vertex, windows) for every vertex that belongs to some window of the group, in the
  /// union's worklist order (the order of members() and member_sums()), with the windows it
  /// belongs to (a bit per lane).
  template <class F>
  void for_each_member(F&& f) const {
    for (size_t i = 0; i < njoined_; ++i) {
      const Slot& s = slots_[joined_[i]];
      f(s.vertex, s.member);
    }
  }
  /// sums[l] = the sum of values over the members of lane l (in the union's worklist order),
  /// counts[l] = their number.
  void member_sums(std::span<const double> values, double* sums, int64_t* counts) const;

  /// Neighbour expansions of the last build (each expansion scans a vertex's neighbours
  /// once for every window that vertex has just joined) and the neighbours they scanned,
  /// for benchmarks.
  int64_t expansions() const { return expansions_; }
  int64_t scans() const { return scans_; }
  /// Neighbour entries crossing_index() has compared since the last build (a bisection
  /// counts its steps): the test that a vertex of high valence costs no more than its window.
  int64_t row_probes() const { return row_probes_; }

 private:
  // build() and member_sums() in two copies of one body: for the baseline x86-64 and, from
  // the AVX2 level on, for ASPERITY_V3 (the same bits).
  void build_body(const Positions& P, std::span<const int32_t> centres, double r, bool lane_lists,
                  bool point_positions);
  void build_v3(const Positions& P, std::span<const int32_t> centres, double r, bool lane_lists,
                bool point_positions);
  void member_sums_v3(std::span<const double> values, double* sums, int64_t* counts) const;

  const Adjacency& adjacency_;
  int lanes_ = 0;
  std::array<int32_t, kMaxLanes> centres_{};
  using Slot = SharedWindowSlot;
  std::vector<int32_t> slot_of_;  // #V: 1 + the slot of a vertex touched by this build, or 0
  std::vector<Slot> slots_;       // the first nslots_ are in use
  size_t nslots_ = 0;
  std::vector<int32_t> neighbour_slots_;  // the slots of the neighbours of expanded slots
  std::vector<int32_t> queue_;            // slots, first in first out
  std::vector<int32_t> joined_;           // slots in the order they joined their first window
  size_t njoined_ = 0;
  std::vector<SharedCrossing> crossings_;  // the first ncrossings_ are in use
  size_t ncrossings_ = 0;
  std::vector<int32_t> crossing_at_;        // parallel to neighbour_slots_: its crossing or -1
  std::vector<double> ends_;                // AVX-512: a and b - a of each crossing, by coordinate
  std::vector<Eigen::Vector3d> positions_;  // point_positions(), with room written ahead
  size_t npositions_ = 0;
  std::vector<double> exits_;        // the first npoints_ are in use
  std::vector<uint8_t> point_lane_;  // parallel to exits_, with room written ahead
  std::vector<int32_t> point_crossing_;
  size_t npoints_ = 0;
  static constexpr size_t kStage = 256;   // edge points per chunk of the AVX2 sphere exits
  std::array<double, 6 * kStage> stage_;  // their operands
  std::array<size_t, kMaxLanes> counts_{};
  std::array<std::vector<EdgePoint>, kMaxLanes> edges_;
  int64_t expansions_ = 0, scans_ = 0;
  mutable int64_t row_probes_ = 0;  // crossing_index() is a query; the count is bookkeeping
};

/// weights[p] = 0.5 |y0 - x| + 0.5 |y1 - x| for each p in [0, n), with x = points[p],
/// yk = points[others[2 p + k]] (each a valid index) and |d| = sqrt((dx dx + dy dy) + dz dz),
/// the order of Eigen's norm(): the two half segments of the curve weighting of each edge
/// point, four points at a time with AVX2, the same bits in both instruction sets.
void half_segment_sums(const Eigen::Vector3d* points, const int32_t* others, size_t n,
                       double* weights);

/// The curve weight of the robust smoothing (the trapezoidal weight of an edge point on the
/// curve where the sphere meets the surface) of every edge point of the last build of
/// `builder` (radius r, on P), in the order of its exits(), as the smoothing computes it from
/// the crossings; defined in smoothing.cpp, for tests (each must equal the one-centre weight).
void shared_curve_weights(const SharedWindowBuilder& builder, const Positions& P,
                          const Triangles& F, const Adjacency& adjacency, double r,
                          std::vector<double>& out);

/// Which traversal groups (64 consecutive vertices) a stage of the pipeline computes. A tile
/// (src/tiles/) needs each stage's values only near its core: `depth[g]` is the smallest of
/// group g's members' depths (the first stage, counted from the outputs, whose value at the
/// vertex a core vertex reads; docs/algorithms.md §10), and the stage numbered `stage`
/// computes the groups of depth at most `stage`. The others get placeholders (no move, a zero
/// field) that nothing computed exactly reads. Empty `depth`: every group, as one run.
struct GroupMask {
  std::span<const uint8_t> depth;
  int stage = 0;
  bool computes(int64_t g) const { return depth.empty() || depth[static_cast<size_t>(g)] <= stage; }
};

/// smooth_adaptive() whose pass p (from 0) computes the groups of depth at most
/// 2 iterations + 1 - p (the passes are the stages 2 to 2 iterations + 1, the last pass
/// first; GroupMask), the others' vertices staying where they are for that pass.
SmoothingResult smooth_groups(const TriMesh& mesh, const Adjacency& adjacency,
                              const SmoothingOptions& options, std::span<const uint8_t> depth);

/// kav-style means of `values` over W_r(v) for every vertex v: the centre, each member once
/// and each edge point once (window_mean). `shared`: groups of 64 consecutive vertices
/// share one traversal (SharedWindowBuilder); otherwise one WindowBuilder window per vertex.
/// The two differ only in summation order. The groups `mask` leaves out get 0.
Eigen::VectorXd window_means(const Positions& P, const Adjacency& adjacency,
                             std::span<const double> values, double r, Threads threads, bool shared,
                             GroupMask mask = {});

}  // namespace asperity::detail
