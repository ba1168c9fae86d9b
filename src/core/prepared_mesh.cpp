#include "asperity/core/prepared_mesh.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "asperity/core/toolkit.h"
#include "core/spatial_order.h"

namespace asperity {
namespace {

std::atomic<int64_t> bounding_box_passes{0}, adjacency_builds{0};

// Prints the counts at exit when ASPERITY_COUNT_PASSES is set: the CLI tests read them from a
// child process, which has no other way to report them.
struct ReportAtExit {
  ~ReportAtExit() {
    if (std::getenv("ASPERITY_COUNT_PASSES"))
      std::fprintf(stderr, "asperity: passes: %lld bounding boxes, %lld adjacencies\n",
                   static_cast<long long>(bounding_box_passes.load()),
                   static_cast<long long>(adjacency_builds.load()));
  }
} report_passes_at_exit;

}  // namespace

void detail::count_bounding_box() {
  bounding_box_passes.fetch_add(1, std::memory_order_relaxed);
}
void detail::count_adjacency() {
  adjacency_builds.fetch_add(1, std::memory_order_relaxed);
}
PassCounts pass_counts() {
  return {bounding_box_passes.load(), adjacency_builds.load()};
}

namespace {
// The faces with vertex v renamed rank[v]; rank is the inverse of `order`.
Triangles faces_renumbered(const Triangles& F, std::span<const int32_t> order) {
  std::vector<int32_t> rank(order.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int32_t>(i);
  Triangles out(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out(f, k) = rank[F(f, k)];
  return out;
}
}  // namespace

TriMesh detail::unit_mesh_in_order(const TriMesh& mesh, const BoundingBox& box,
                                   std::span<const int32_t> order) {
  return {unit_box_positions(mesh.V, box, order), faces_renumbered(mesh.F, order)};
}

PreparedMesh prepare_mesh(TriMesh mesh) {
  PreparedMesh p;
  p.mesh = std::move(mesh);
  const BoundingBox box = require_valid(p.mesh);
  p.order = detail::spatial_order(p.mesh.V, box);
  {
    // The adjacency reads the vertex count and the faces only: no unit positions here.
    TriMesh renamed{Positions(p.mesh.V.rows(), 3), faces_renumbered(p.mesh.F, p.order)};
    p.adjacency = build_adjacency(renamed);
  }
  std::vector<int32_t> rank(p.order.size());
  for (size_t i = 0; i < p.order.size(); ++i) rank[p.order[i]] = static_cast<int32_t>(i);
  p.report = analyze(p.mesh, box, p.adjacency, rank);
  // As compute_roughness keeps it: the vertex -> face table only where an edge has more than
  // two faces (the curvature's normals need it there).
  if (!p.adjacency.has_non_manifold_edges()) p.adjacency.drop_vertex_faces();
  return p;
}

}  // namespace asperity
