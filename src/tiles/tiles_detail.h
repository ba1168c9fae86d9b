#pragma once
// What the streaming splitter (tile_split.cpp) shares with the in-memory planner (tiles.cpp),
// so that both cut a mesh into the same tiles: the checks, the halo terms known before the
// positions, one traversal group's cluster extent, the core ranges and the grid cells.

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "asperity/tiles/tiles.h"
#include "roughness/shared_window.h"

namespace asperity::tiles::detail {

constexpr int64_t kGroup = asperity::detail::SharedWindowBuilder::kMaxLanes;  // its lanes
// Cells of side H/4: a vertex within H of a core vertex lies in a cell at most 5 cells away
// from the core vertex's cell along each axis.
constexpr int kReach = 5;

/// \throws InvalidInput for options the tiles cannot reproduce.
void check_tileable(const RoughnessOptions& options, const TileOptions& to);
/// The halo terms that need no positions: eps (of `resolved`), rho, passes, D.
Halo halo_terms(const RoughnessOptions& resolved, const TileOptions& to);
// The windowed stages a core vertex's fields read through, last to first (docs/algorithms.md
// §10): the kav_s window (2 eps) of k_max_s; k_max_s at each member (ball rho, its edge
// points, their vertex normals); the smoothing passes (eps) back to the input. Each stage
// reads a ball around each centre, in the input positions (a stage on moved positions reads
// 2D farther), and then the face rings the crossed edges and faces add: one for a window, two
// for the curvature (edge points, then their normals). A ring is at most the longest edge l.
struct Stage {
  double ball;  // fraction of L
  int rings;
};
std::vector<Stage> stages(const Halo& h);
/// Two lanes whose centres are closer than this can share a window vertex: twice the largest
/// reach of a stage (ball and rings), 2 (2 eps + l + 2D) for the defaults.
double group_link(const Halo& h);
/// |a - b|, the one length formula of both planners (l_max and g).
double distance(const std::array<double, 3>& a, const std::array<double, 3>& b);
/// The widest linked cluster of one traversal group of m positions (fractions of L); with
/// `first`, also each member's cluster as the index of its first member.
double cluster_extent(const std::array<double, 3>* p, int m, double L, double link,
                      int32_t* first = nullptr);
/// tile k's core: ranks [begin[k], begin[k + 1]).
std::vector<int64_t> core_begins(int64_t vertices, const TileOptions& to);

inline std::array<int64_t, 3> cell_of(const double* p, const BoundingBox& box, double side) {
  std::array<int64_t, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = static_cast<int64_t>(std::floor((p[k] - box.min[k]) / side));
  return c;
}
inline uint64_t cell_key(int64_t x, int64_t y, int64_t z) {
  constexpr int64_t kBias = 1 << 20;
  return static_cast<uint64_t>(x + kBias) << 42 | static_cast<uint64_t>(y + kBias) << 21 |
         static_cast<uint64_t>(z + kBias);
}

}  // namespace asperity::tiles::detail
