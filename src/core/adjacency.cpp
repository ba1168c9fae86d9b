#include "asperity/core/adjacency.h"

#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"

#include <algorithm>
#include <climits>
#include <string>
#include <utility>

namespace asperity {
namespace {

// Calls f(a, b) for each distinct proper edge of face (i, j, k): three for a triangle, one
// for a face with a repeated index (its two half-edges are the same edge), none for a point.
template <class F>
void for_each_face_edge(int32_t i, int32_t j, int32_t k, F&& f) {
  if (i != j && j != k && i != k) {
    f(i, j);
    f(j, k);
    f(k, i);
  } else if (i != j) {
    f(i, j);
  } else if (j != k) {
    f(j, k);
  }
}

}  // namespace

void require_adjacency_fits(int64_t vertices, int64_t faces) {
  if (vertices > INT32_MAX || faces > kMaxAdjacencyFaces)
    throw InvalidInput("mesh too large for one process: " + std::to_string(vertices) +
                       " vertices, " + std::to_string(faces) + " faces (at most " +
                       std::to_string(INT32_MAX) + " vertices and " +
                       std::to_string(kMaxAdjacencyFaces) + " faces)");
}

Adjacency build_adjacency(const TriMesh& mesh) {
  detail::count_adjacency();
  require_adjacency_fits(mesh.V.rows(), mesh.F.rows());
  const int32_t nv = static_cast<int32_t>(mesh.V.rows());
  const int32_t nf = static_cast<int32_t>(mesh.F.rows());

  // 1. Bucket every proper face edge at its smaller endpoint (count, prefix sum, scatter),
  //    so deduplication is a sort of a few entries per vertex instead of a global sort.
  std::vector<int32_t> bucket_start(nv + 1, 0);
  for (int32_t f = 0; f < nf; ++f)
    for_each_face_edge(mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2),
                       [&](int32_t a, int32_t b) { ++bucket_start[std::min(a, b) + 1]; });
  for (int32_t v = 0; v < nv; ++v) bucket_start[v + 1] += bucket_start[v];
  struct Entry {
    int32_t other, face;
  };
  std::vector<Entry> bucket(bucket_start[nv]);
  {
    std::vector<int32_t> fill(bucket_start.begin(), bucket_start.end() - 1);
    for (int32_t f = 0; f < nf; ++f)
      for_each_face_edge(mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2), [&](int32_t a, int32_t b) {
        bucket[fill[std::min(a, b)]++] = {std::max(a, b), f};
      });
  }

  // 2. Unique edges in (a, b) order; faces stay in increasing index order (stable sort).
  Adjacency adj;
  adj.edge_vertices.reserve(bucket.size() / 2 + 1);
  adj.edge_faces.reserve(bucket.size() / 2 + 1);
  adj.edge_face_count.reserve(bucket.size() / 2 + 1);
  for (int32_t a = 0; a < nv; ++a) {
    const auto first = bucket.begin() + bucket_start[a],
               last = bucket.begin() + bucket_start[a + 1];
    std::stable_sort(first, last, [](const Entry& x, const Entry& y) { return x.other < y.other; });
    for (auto it = first; it != last;) {
      auto run_end = it;
      while (run_end != last && run_end->other == it->other) ++run_end;
      const auto count = static_cast<int32_t>(run_end - it);
      adj.edge_vertices.push_back({a, it->other});
      adj.edge_faces.push_back({it->face, count > 1 ? (it + 1)->face : -1});
      adj.edge_face_count.push_back(static_cast<uint8_t>(std::min(count, 255)));
      it = run_end;
    }
  }

  // 3. The vertex -> (neighbour, edge) rows, 4. the vertex -> face rows.
  detail::fill_vertex_rows(adj, nv);
  detail::fill_vertex_faces(adj, mesh.F, nv);
  return adj;
}

void detail::fill_vertex_rows(Adjacency& adj, int32_t nv) {
  std::vector<int32_t> degree(nv + 1, 0);
  for (const auto& [a, b] : adj.edge_vertices) {
    ++degree[a + 1];
    ++degree[b + 1];
  }
  // Vertex -> (neighbour, edge) CSR. The edges are in increasing (a, b) order with a < b, so
  // scattering them in edge order leaves every row sorted by neighbour: for row v the
  // neighbours below v come first (from edges (u, v), increasing u), then those above.
  adj.offsets.assign(nv + 1, 0);
  for (int32_t v = 0; v < nv; ++v) adj.offsets[v + 1] = adj.offsets[v] + degree[v + 1];
  adj.neighbors.resize(adj.offsets[nv]);
  adj.edge_of.resize(adj.offsets[nv]);
  std::vector<int32_t> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  // Pass over edges twice so that, within a row, lower neighbours precede higher ones.
  const auto ne = static_cast<int32_t>(adj.edge_vertices.size());
  for (int32_t e = 0; e < ne; ++e) {  // row b receives a (< b), in increasing a
    const auto [a, b] = adj.edge_vertices[e];
    adj.neighbors[fill[b]] = a;
    adj.edge_of[fill[b]++] = e;
  }
  for (int32_t e = 0; e < ne; ++e) {  // row a receives b (> a), in increasing b
    const auto [a, b] = adj.edge_vertices[e];
    adj.neighbors[fill[a]] = b;
    adj.edge_of[fill[a]++] = e;
  }
}

void detail::fill_vertex_faces(Adjacency& adj, const Triangles& F, int32_t nv) {
  const auto nf = static_cast<int32_t>(F.rows());
  // Vertex -> face CSR, faces in increasing order; a repeated index counts once per face.
  auto for_each_distinct_corner = [&](int32_t f, auto&& g) {
    const int32_t i = F(f, 0), j = F(f, 1), k = F(f, 2);
    g(i);
    if (j != i) g(j);
    if (k != i && k != j) g(k);
  };
  adj.face_offsets.assign(nv + 1, 0);
  for (int32_t f = 0; f < nf; ++f)
    for_each_distinct_corner(f, [&](int32_t v) { ++adj.face_offsets[v + 1]; });
  for (int32_t v = 0; v < nv; ++v) adj.face_offsets[v + 1] += adj.face_offsets[v];
  adj.faces.resize(adj.face_offsets[nv]);
  std::vector<int32_t> fill(adj.face_offsets.begin(), adj.face_offsets.end() - 1);
  for (int32_t f = 0; f < nf; ++f)
    for_each_distinct_corner(f, [&](int32_t v) { adj.faces[fill[v]++] = f; });
}

bool Adjacency::has_non_manifold_edges() const {
  return std::any_of(edge_face_count.begin(), edge_face_count.end(),
                     [](uint8_t c) { return c > 2; });
}

}  // namespace asperity
