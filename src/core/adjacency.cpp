#include "asperity/core/adjacency.h"

#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"

#include <algorithm>
#include <atomic>
#include <climits>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/huge_pages.h"
#include "core/parallel.h"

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

// Adds 1 to a counter (or takes a slot) that other threads may touch at the same time. Which
// thread takes which slot varies; every user sorts each row afterwards by a unique key.
int32_t fetch_increment(int32_t& counter) {
  return std::atomic_ref<int32_t>(counter).fetch_add(1, std::memory_order_relaxed);
}

// Turns counts c[1..n] into the prefix sums c[v] = c[0] + ... (c[0] stays 0).
void prefix_sum(std::vector<int32_t>& c) {
  for (size_t v = 1; v < c.size(); ++v) c[v] += c[v - 1];
}

// Sorts row [first, last) of two parallel arrays by `key`, which is unique in the row. Rows
// are mostly a few entries long: an insertion sort; a long one (a vertex of high valence,
// whose entries come in runs from each thread) by std::sort of pairs, not in quadratic time.
void sort_row(int32_t* key, int32_t* other, int32_t first, int32_t last) {
  constexpr int32_t kInsertionMax = 32;
  if (last - first > kInsertionMax) {
    std::vector<std::pair<int32_t, int32_t>> row(static_cast<size_t>(last - first));
    for (int32_t i = first; i < last; ++i) row[static_cast<size_t>(i - first)] = {key[i], other[i]};
    std::sort(row.begin(), row.end());
    for (int32_t i = first; i < last; ++i)
      std::tie(key[i], other[i]) = row[static_cast<size_t>(i - first)];
    return;
  }
  for (int32_t i = first + 1; i < last; ++i) {
    const int32_t k = key[i], o = other[i];
    int32_t j = i;
    for (; j > first && key[j - 1] > k; --j) {
      key[j] = key[j - 1];
      other[j] = other[j - 1];
    }
    key[j] = k;
    other[j] = o;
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

  // The passes run on the process's threads. Rows filled through shared counters are sorted
  // afterwards by a unique key, so the result does not depend on which thread took which slot.
  const detail::Threads threads{};

  // 1. Bucket every proper face edge at its smaller endpoint (count, prefix sum, scatter),
  //    so deduplication is a sort of a few entries per vertex instead of a global sort.
  std::vector<int32_t> bucket_start(nv + 1, 0);
  detail::parallel_for(threads, nf, [&](int64_t f) {
    for_each_face_edge(mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2), [&](int32_t a, int32_t b) {
      fetch_increment(bucket_start[std::min(a, b) + 1]);
    });
  });
  prefix_sum(bucket_start);
  struct Entry {
    int32_t other, face;
  };
  // Every slot is written by the scatter: no zero fill.
  const auto bucket = std::make_unique_for_overwrite<Entry[]>(bucket_start[nv]);
  detail::advise_huge_pages(bucket.get(), static_cast<size_t>(bucket_start[nv]) * sizeof(Entry));
  {
    std::vector<int32_t> fill(bucket_start.begin(), bucket_start.end() - 1);
    detail::parallel_for(threads, nf, [&](int64_t f) {
      for_each_face_edge(mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2), [&](int32_t a, int32_t b) {
        bucket[fetch_increment(fill[std::min(a, b)])] = {std::max(a, b), static_cast<int32_t>(f)};
      });
    });
  }

  // 2. Unique edges in (a, b) order; each edge's faces in increasing index order: every
  //    bucket sorted by (other end, face), which is unique, then one edge per run of equal
  //    other ends, counted first so that each vertex knows where its edges go.
  const auto by_other_then_face = [](const Entry& x, const Entry& y) {
    return x.other != y.other ? x.other < y.other : x.face < y.face;
  };
  std::vector<int32_t> edge_start(nv + 1, 0);
  detail::parallel_for(
      threads, nv,
      [&](int64_t a) {
        Entry* first = bucket.get() + bucket_start[a];
        Entry* last = bucket.get() + bucket_start[a + 1];
        std::sort(first, last, by_other_then_face);
        int32_t distinct = 0;
        for (Entry* it = first; it != last; ++it)
          distinct += it == first || it->other != it[-1].other;
        edge_start[a + 1] = distinct;
      },
      int64_t{4096});
  prefix_sum(edge_start);
  Adjacency adj;
  const auto ne = static_cast<size_t>(edge_start[nv]);
  detail::resize_advised(adj.edge_vertices, ne);
  detail::resize_advised(adj.edge_faces, ne);
  detail::resize_advised(adj.edge_face_count, ne);
  detail::parallel_for(
      threads, nv,
      [&](int64_t a) {
        Entry* const last = bucket.get() + bucket_start[a + 1];
        auto e = static_cast<size_t>(edge_start[a]);
        for (Entry* it = bucket.get() + bucket_start[a]; it != last; ++e) {
          Entry* run_end = it;
          while (run_end != last && run_end->other == it->other) ++run_end;
          const auto count = static_cast<int32_t>(run_end - it);
          adj.edge_vertices[e] = {static_cast<int32_t>(a), it->other};
          adj.edge_faces[e] = {it->face, count > 1 ? (it + 1)->face : -1};
          adj.edge_face_count[e] = static_cast<uint8_t>(std::min(count, 255));
          it = run_end;
        }
      },
      int64_t{4096});

  // 3. The vertex -> (neighbour, edge) rows, 4. the vertex -> face rows.
  detail::fill_vertex_rows(adj, nv);
  detail::fill_vertex_faces(adj, mesh.F, nv);
  return adj;
}

void detail::fill_vertex_rows(Adjacency& adj, int32_t nv) {
  // Vertex -> (neighbour, edge) CSR, every row sorted by neighbour: for row v the neighbours
  // below v (from edges (u, v)) come first, then those above (from edges (v, w)). The edges
  // are in increasing (a, b) order with a < b, so the edges (v, w) are one contiguous run
  // in increasing w, and in row v the edge numbers increase with the neighbour.
  const Threads threads{};
  const auto ne = static_cast<int64_t>(adj.edge_vertices.size());
  std::vector<int32_t> lower(nv + 1, 0), upper(nv + 1, 0);  // counts, then prefix sums
  parallel_for(threads, ne, [&](int64_t e) {
    const auto [a, b] = adj.edge_vertices[static_cast<size_t>(e)];
    fetch_increment(lower[b + 1]);
    fetch_increment(upper[a + 1]);
  });
  adj.offsets.clear();
  resize_advised(adj.offsets, static_cast<size_t>(nv) + 1, 0);
  for (int32_t v = 0; v < nv; ++v)
    adj.offsets[v + 1] = adj.offsets[v] + lower[v + 1] + upper[v + 1];
  prefix_sum(lower);
  prefix_sum(upper);
  resize_advised(adj.neighbors, static_cast<size_t>(adj.offsets[nv]));
  resize_advised(adj.edge_of, static_cast<size_t>(adj.offsets[nv]));
  // Row b's lower part: the edges (a, b), in any order here, sorted below.
  std::vector<int32_t> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  parallel_for(threads, ne, [&](int64_t e) {
    const auto [a, b] = adj.edge_vertices[static_cast<size_t>(e)];
    const int32_t slot = fetch_increment(fill[b]);
    adj.neighbors[slot] = a;
    adj.edge_of[slot] = static_cast<int32_t>(e);
  });
  parallel_for(
      threads, nv,
      [&](int64_t v) {
        const int32_t row = adj.offsets[v], below = lower[v + 1] - lower[v];
        sort_row(adj.neighbors.data(), adj.edge_of.data(), row, row + below);
        for (int32_t e = upper[v], k = row + below; e < upper[v + 1]; ++e, ++k) {
          adj.neighbors[k] = adj.edge_vertices[e][1];
          adj.edge_of[k] = e;
        }
      },
      int64_t{4096});
}

void detail::fill_vertex_faces(Adjacency& adj, const Triangles& F, int32_t nv) {
  const auto nf = static_cast<int64_t>(F.rows());
  // Vertex -> face CSR, faces in increasing order; a repeated index counts once per face.
  auto for_each_distinct_corner = [&](int64_t f, auto&& g) {
    const int32_t i = F(f, 0), j = F(f, 1), k = F(f, 2);
    g(i);
    if (j != i) g(j);
    if (k != i && k != j) g(k);
  };
  const Threads threads{};
  adj.face_offsets.clear();
  resize_advised(adj.face_offsets, static_cast<size_t>(nv) + 1, 0);
  parallel_for(threads, nf, [&](int64_t f) {
    for_each_distinct_corner(f, [&](int32_t v) { fetch_increment(adj.face_offsets[v + 1]); });
  });
  prefix_sum(adj.face_offsets);
  resize_advised(adj.faces, static_cast<size_t>(adj.face_offsets[nv]));
  std::vector<int32_t> fill(adj.face_offsets.begin(), adj.face_offsets.end() - 1);
  parallel_for(threads, nf, [&](int64_t f) {
    for_each_distinct_corner(
        f, [&](int32_t v) { adj.faces[fetch_increment(fill[v])] = static_cast<int32_t>(f); });
  });
  parallel_for(
      threads, nv,
      [&](int64_t v) {
        std::sort(adj.faces.begin() + adj.face_offsets[v],
                  adj.faces.begin() + adj.face_offsets[v + 1]);
      },
      int64_t{4096});
}

bool Adjacency::has_non_manifold_edges() const {
  return std::any_of(edge_face_count.begin(), edge_face_count.end(),
                     [](uint8_t c) { return c > 2; });
}

}  // namespace asperity
