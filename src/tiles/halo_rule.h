#pragma once
// The per-group halo rule (docs/algorithms.md section 10, "The rule (per group)"), written once
// for both planners: the in-memory one (tiles.cpp) hands it the whole mesh, the streaming
// splitter (tile_split.cpp) a source that reads the mesh from its files cell by cell, only
// where the rule looks. The rule's result is a set defined by the geometry alone (the order in
// which a source answers does not change it), so both give the same tiles byte for byte.
//
// A Source answers, by global rank (position in the spatial order):
//   Point position(int64_t r);  int64_t cluster(int64_t r)  (rank of its cluster's first member)
//   bool cell(const std::array<int64_t, 3>& c, Fn fn): fn(rank, position) for every vertex of
//     the rule cell c (cell_of() at the side rule_cell_side()), false when no vertex lies in it;
//   void faces(int64_t r, Fn fn): fn(const int32_t* corners) for every face of r, as ranks.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tiles/tiles_detail.h"

namespace asperity::tiles::detail {

using Point = std::array<double, 3>;

/// The side of the rule's cells: half the smallest ball, or 3 mean edges (about ten vertices
/// a cell: below that the cells, not the vertices, would cost the time). `edge_sum` is the sum
/// of the faces' three edge lengths in face order (distance()), the same bits in both planners.
inline double rule_cell_side(const Halo& h, double L, double edge_sum, int64_t faces) {
  double smallest = stages(h)[0].ball;
  for (const Stage& st : stages(h)) smallest = std::min(smallest, st.ball);
  const double mean_edge = edge_sum / static_cast<double>(std::max<int64_t>(1, 3 * faces));
  return std::max({smallest * L / 2, 3 * mean_edge, 1e-9 * L});
}

/// A rank the rule needs, with its depth: the number of the stage (from 0, outputs first) at
/// which the rule reached it, plus one; 0 for the core. The stage numbered s computes its values
/// for the vertices of depth at most s (GroupMask, compute_roughness_with_displacement()).
inline constexpr uint8_t kDeepest = kUnneeded - 1;
struct Needed {  // in 8 bytes, as many as a tile has rows: the rank above, the depth below
  uint64_t bits;
  Needed(int64_t rank, uint8_t depth) : bits(static_cast<uint64_t>(rank) << 8 | depth) {}
  int64_t rank() const { return static_cast<int64_t>(bits >> 8); }
  uint8_t depth() const { return static_cast<uint8_t>(bits); }
  bool operator<(const Needed& o) const { return bits < o.bits; }  // by rank: ranks differ
};

/// The ranks tile [begin, end) must hold at their true positions, increasing, with their
/// depths. Stage by stage from the core outward: every vertex whose value the stage must
/// produce exactly brings in its linked cluster (its summation order follows their windows);
/// the stage reads the ball around each of those centres and the face rings around the ball's
/// vertices. A centre cell against
/// a cell entirely within the ball takes that cell whole, a cell partly within it is tested
/// vertex by vertex; a centre is visited again only for a larger ball, a vertex expanded again
/// only for more rings.
template <class Source>
std::vector<Needed> rule_needed(Source& src, const Halo& h, const BoundingBox& box, double side,
                                int64_t n, int64_t begin, int64_t end) {
  const double L = box.max_side();
  struct State {
    int8_t rings = -1;  // rings expanded around it, -1: none
    bool need = false, cluster_seen = false;
    double applied = -1;  // the largest ball visited around it as a centre
  };
  // By traversal group: the vertices the rule reaches come in whole groups, mostly.
  std::unordered_map<int64_t, std::array<State, kGroup>> groups;
  auto state_of = [&](int64_t r) -> State& { return groups[r / kGroup][r % kGroup]; };
  auto known = [&](int64_t r) -> const State* {
    const auto it = groups.find(r / kGroup);
    return it == groups.end() ? nullptr : &it->second[r % kGroup];
  };
  std::unordered_map<uint64_t, int8_t> whole;  // by cell: the rings it was taken whole with
  std::vector<int64_t> fresh, centres, queue;
  std::vector<Needed> needed;
  // Of the vertices reached now: the stage being read, plus one; held at kDeepest beyond it
  // (more than 126 smoothing iterations), which only computes such a vertex at more stages.
  int depth = 0;
  auto reach = [&](int64_t v, int k) {  // v is read with k rings around it
    State& s = state_of(v);
    if (!s.need) {
      s.need = true;
      fresh.push_back(v);
      needed.emplace_back(v, static_cast<uint8_t>(std::min(depth, int{kDeepest})));
    }
    if (k <= s.rings) return;
    s.rings = static_cast<int8_t>(k);
    queue.push_back(v);
  };
  auto cell = [&](const Point& p) { return cell_of(p.data(), box, side); };
  for (int64_t r = begin; r < end; ++r) reach(r, 0);
  for (const Stage& st : stages(h)) {
    ++depth;
    for (const int64_t v : fresh) {
      const int64_t c = src.cluster(v);
      State& cs = state_of(c);
      if (cs.cluster_seen) continue;
      cs.cluster_seen = true;
      const int64_t g = c / kGroup * kGroup;
      for (int64_t m = g; m < std::min<int64_t>(g + kGroup, n); ++m)
        if (src.cluster(m) == c) centres.push_back(m);
    }
    fresh.clear();
    const double R = st.ball * L * (1 + 1e-9);  // a hair over: rounding never drops a vertex
    std::vector<std::pair<std::array<int64_t, 3>, int64_t>> pending;  // (cell, centre)
    for (const int64_t c : centres) {
      State& cs = state_of(c);
      if (cs.applied >= R) continue;
      cs.applied = R;
      pending.emplace_back(cell(src.position(c)), c);
    }
    std::sort(pending.begin(), pending.end());
    // The cell offsets within R: per axis, the gap is |d| - 1 cells and the span |d| + 1.
    const auto k = static_cast<int64_t>(std::ceil(R / side)) + 1;
    std::vector<std::pair<std::array<int64_t, 3>, bool>> offsets;  // (offset, entirely within)
    for (int64_t dx = -k; dx <= k; ++dx)
      for (int64_t dy = -k; dy <= k; ++dy)
        for (int64_t dz = -k; dz <= k; ++dz) {
          double gap = 0, span = 0;
          for (const int64_t d : {dx, dy, dz}) {
            const auto a = static_cast<double>(std::abs(d));
            gap += std::pow(std::max(0.0, a - 1) * side, 2);
            span += std::pow((a + 1) * side, 2);
          }
          if (gap <= R * R) offsets.push_back({{dx, dy, dz}, span <= R * R});
        }
    std::vector<Point> at;  // the positions of one cell's centres
    for (size_t a = 0; a < pending.size();) {
      size_t b = a;
      at.clear();
      while (b < pending.size() && pending[b].first == pending[a].first)
        at.push_back(src.position(pending[b++].second));
      const std::array<int64_t, 3>& cc = pending[a].first;
      for (const auto& [d, within] : offsets) {
        const std::array<int64_t, 3> y{cc[0] + d[0], cc[1] + d[1], cc[2] + d[2]};
        const uint64_t key = cell_key(y[0], y[1], y[2]);
        const auto w = whole.find(key);
        if (w != whole.end() && w->second >= st.rings) continue;
        const bool inside = within;  // a plain local: lambdas may not capture a binding
        const bool exists = src.cell(y, [&](int64_t v, const Point& p) {
          const State* s = known(v);
          if (s != nullptr && s->rings >= st.rings) return;
          bool near = inside;
          for (size_t j = 0; j < at.size() && !near; ++j) {
            const double x = p[0] - at[j][0], yy = p[1] - at[j][1], z = p[2] - at[j][2];
            near = x * x + yy * yy + z * z <= R * R;
          }
          if (near) reach(v, st.rings);
        });
        if (exists && within) whole[key] = static_cast<int8_t>(st.rings);
      }
      a = b;
    }
    // The rings: each vertex with k rings brings the vertices of its faces with k - 1.
    while (!queue.empty()) {
      const int64_t v = queue.back();
      queue.pop_back();
      const int rings = state_of(v).rings;
      src.faces(v, [&](const int32_t* corner) {
        for (int j = 0; j < 3; ++j) reach(corner[j], rings - 1);
      });
    }
  }
  std::sort(needed.begin(), needed.end());
  return needed;
}

}  // namespace asperity::tiles::detail
