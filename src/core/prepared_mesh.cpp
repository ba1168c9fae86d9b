#include "asperity/core/prepared_mesh.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "asperity/core/toolkit.h"
#include "core/huge_pages.h"
#include "core/parallel.h"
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
// rank[order[i]] = i, on the process's threads (order is a permutation: one writer a slot).
std::vector<int32_t> rank_of(std::span<const int32_t> order) {
  std::vector<int32_t> rank;
  detail::resize_advised(rank, order.size());
  detail::parallel_for(detail::Threads{}, static_cast<int64_t>(order.size()),
                       [&](int64_t i) { rank[order[i]] = static_cast<int32_t>(i); });
  return rank;
}

Triangles faces_renumbered(const Triangles& F, std::span<const int32_t> order) {
  const std::vector<int32_t> rank = rank_of(order);
  Triangles out(F.rows(), 3);
  detail::advise_huge_pages(out.data(), static_cast<size_t>(out.size()) * sizeof(int32_t));
  detail::parallel_for(detail::Threads{}, F.rows(), [&](int64_t f) {
    for (int k = 0; k < 3; ++k) out(f, k) = rank[F(f, k)];
  });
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
  const std::vector<int32_t> rank = rank_of(p.order);
  p.report = analyze(p.mesh, box, p.adjacency, rank);
  // As compute_roughness keeps it: the vertex -> face table only where an edge has more than
  // two faces (the curvature's normals need it there).
  if (!p.adjacency.has_non_manifold_edges()) p.adjacency.drop_vertex_faces();
  return p;
}

Adjacency input_order_adjacency(const PreparedMesh& p) {
  // An Adjacency is a function of its edge set, each edge's face count and first two faces
  // (by increasing face index, which a vertex renumbering keeps) and the faces: renaming the
  // ends of p.adjacency's edges to input numbers and sorting the edges by (lower, higher)
  // end gives build_adjacency(p.mesh)'s edge arrays; its vertex rows and vertex -> face
  // table follow from those (fill_vertex_rows, fill_vertex_faces) as in build_adjacency.
  const Adjacency& s = p.adjacency;
  const int32_t nv = s.num_vertices(), ne = s.num_edges();
  std::vector<std::array<int32_t, 2>> ends(static_cast<size_t>(ne));
  std::vector<int32_t> start(static_cast<size_t>(nv) + 1, 0);
  for (int32_t e = 0; e < ne; ++e) {
    int32_t a = p.order[s.edge_vertices[e][0]], b = p.order[s.edge_vertices[e][1]];
    if (a > b) std::swap(a, b);
    ends[e] = {a, b};
    ++start[a + 1];
  }
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  // Counting sort by the lower end, then by the higher within each (edges are distinct).
  std::vector<int32_t> sorted(static_cast<size_t>(ne));
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t e = 0; e < ne; ++e) sorted[fill[ends[e][0]]++] = e;
  }
  for (int32_t v = 0; v < nv; ++v)
    std::sort(sorted.begin() + start[v], sorted.begin() + start[v + 1],
              [&](int32_t x, int32_t y) { return ends[x][1] < ends[y][1]; });
  Adjacency out;
  out.edge_vertices.resize(static_cast<size_t>(ne));
  out.edge_faces.resize(static_cast<size_t>(ne));
  out.edge_face_count.resize(static_cast<size_t>(ne));
  for (int32_t i = 0; i < ne; ++i) {
    const int32_t e = sorted[i];
    out.edge_vertices[i] = ends[e];
    out.edge_faces[i] = s.edge_faces[e];
    out.edge_face_count[i] = s.edge_face_count[e];
  }
  detail::fill_vertex_rows(out, nv);
  detail::fill_vertex_faces(out, p.mesh.F, nv);
  return out;
}

}  // namespace asperity
