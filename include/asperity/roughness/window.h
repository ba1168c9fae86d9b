#pragma once
/// \file window.h
/// \brief Local windows W_r(v) (Lavoué 2009 §3.3): the vertices connected to v inside the
/// sphere of centre p(v) and radius r, plus the points where that sphere cuts the edges
/// leaving them ("edge points"), each carrying linearly interpolated values (eq. 2).

#include <cstdint>
#include <span>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/core/visit_stamp.h"

namespace asperity {

/// The sphere cuts edge `edge` joining `inside` (in the window) to `outside` (not in it) at
/// p(inside) + t (p(outside) - p(inside)), t in (0, 1]. A value interpolates as
/// (1 - t) value(inside) + t value(outside): the paper's eq. 2.
struct EdgePoint {
  int32_t inside;
  int32_t outside;
  int32_t edge;
  double t;
};

/// W_r(v): `vertices[0]` is the centre; every member is strictly inside the ball
/// (|p - p(v)| < r) and connected to the centre through members. Each edge from a member to a
/// vertex outside the ball gives exactly one edge point. `inner_edges` (filled on request)
/// lists each edge joining two members once.
struct Window {
  std::vector<int32_t> vertices;
  std::vector<EdgePoint> edge_points;
  std::vector<int32_t> inner_edges;
};

/// Reusable window construction: owns a visit-stamp array of #V entries, so building a
/// window costs O(|W|) with no allocation once warm. One builder per thread.
class WindowBuilder {
 public:
  explicit WindowBuilder(const Adjacency& adjacency);

  /// Builds W_r around vertex `center` on positions `P` (#V by 3, need not be the positions
  /// the adjacency was built from: smoothing moves them). The reference is valid until the
  /// next call. Requires r > 0.
  const Window& build(const Positions& P, int32_t center, double r, bool with_inner_edges = false);

  /// Whether v belongs to the window last built.
  bool is_member(int32_t v) const { return members_.marked(v); }

 private:
  const Adjacency& adjacency_;
  struct Crossing {
    int32_t inside, outside, edge;
  };
  VisitStamp members_;
  std::vector<int32_t> queue_;
  std::vector<Crossing> crossing_;
  Window window_;
};

/// Builds one window (convenience for tests and tools; allocates).
Window local_window(const TriMesh& mesh, const Adjacency& adjacency, int32_t center, double r);

/// Mean of `values` over W: the centre, each member once and each edge point once with its
/// interpolated value (the paper's eq. 3 with eq. 2 edge values). 0 for an empty window.
double window_mean(const Window& window, std::span<const double> values);

}  // namespace asperity
