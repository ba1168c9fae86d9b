#include "asperity/core/adjacency.h"

#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"

#include <algorithm>
#include <atomic>
#include <climits>
#include <memory>
#include <string>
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

// Scatters items [0, n) into CSR rows so that every row lists its items in increasing order,
// without atomics and without sorting rows: the items are cut into contiguous pieces, one per
// thread, each counting the keys it emits in its own array over the window [lo, hi] of keys it
// touches; a prefix over the pieces then gives each (piece, key) its first slot. After
// prepare, the faces and the edges are in spatial order, so the windows are narrow; when they
// are not (their widths add up to more than 2 #V), one piece does it all, so the counts take at
// most 2 #V ints whatever the thread count. keys(i, g) calls g(v) for each key v of item i.
template <class Keys>
class InOrderScatter {
 public:
  InOrderScatter(int64_t n, int32_t nv, const Keys& keys) : keys_(keys) {
    const int64_t wanted = n > 0 ? std::clamp<int64_t>(n / 4096, 1, threads_.resolve()) : 0;
    pieces_.resize(static_cast<size_t>(wanted));
    for (int64_t p = 0; p < wanted; ++p)
      pieces_[p].begin = n * p / wanted, pieces_[p].end = n * (p + 1) / wanted;
    detail::parallel_for(
        threads_, wanted,
        [&](int64_t p) {
          Piece& piece = pieces_[p];
          for (int64_t i = piece.begin; i < piece.end; ++i)
            keys_(i, [&](int32_t v) {
              piece.lo = std::min(piece.lo, v);
              piece.hi = std::max(piece.hi, v);
            });
        },
        int64_t{1});
    int64_t width = 0;
    for (const Piece& piece : pieces_) width += std::max<int64_t>(piece.hi - piece.lo + 1, 0);
    if (wanted > 1 && width > 2 * int64_t{nv}) {
      Piece all{0, n, INT32_MAX, INT32_MIN, {}};
      for (const Piece& piece : pieces_)
        all.lo = std::min(all.lo, piece.lo), all.hi = std::max(all.hi, piece.hi);
      pieces_.assign(1, std::move(all));
    }
  }

  // Writes the number of keys v over all items to counts[v + 1] (counts: #V + 1, zero).
  void count(std::vector<int32_t>& counts, int32_t nv) {
    detail::parallel_for(
        threads_, static_cast<int64_t>(pieces_.size()),
        [&](int64_t p) {
          Piece& piece = pieces_[p];
          if (piece.lo > piece.hi) return;
          piece.count.assign(static_cast<size_t>(piece.hi - piece.lo + 1), 0);
          for (int64_t i = piece.begin; i < piece.end; ++i)
            keys_(i, [&](int32_t v) { ++piece.count[v - piece.lo]; });
        },
        int64_t{1});
    // Each piece's count becomes the number of keys v in the pieces before it.
    detail::parallel_for(
        threads_, nv,
        [&](int64_t v) {
          int32_t sum = 0;
          for (Piece& piece : pieces_) {
            if (v < piece.lo || v > piece.hi) continue;
            int32_t& c = piece.count[v - piece.lo];
            const int32_t here = c;
            c = sum;
            sum += here;
          }
          counts[v + 1] = sum;
        },
        int64_t{4096});
  }

  // After count(): calls write(slot, i) for each key v of each item i, with the slots of key v
  // running up from start[v] in increasing i.
  template <class Write>
  void fill(const int32_t* start, Write&& write) {
    detail::parallel_for(
        threads_, static_cast<int64_t>(pieces_.size()),
        [&](int64_t p) {
          Piece& piece = pieces_[p];
          for (int64_t i = piece.begin; i < piece.end; ++i)
            keys_(i, [&](int32_t v) { write(start[v] + piece.count[v - piece.lo]++, i); });
        },
        int64_t{1});
  }

 private:
  struct Piece {
    int64_t begin = 0, end = 0;
    int32_t lo = INT32_MAX, hi = INT32_MIN;
    std::vector<int32_t> count;  // over [lo, hi]
  };
  const detail::Threads threads_{};
  const Keys& keys_;
  std::vector<Piece> pieces_;
};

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
  // in increasing w, the edges (u, v) in increasing edge number have increasing u, and in
  // row v the edge numbers increase with the neighbour.
  const Threads threads{};
  const auto ne = static_cast<int64_t>(adj.edge_vertices.size());
  // upper_start[v]: the first edge (a, b) with a >= v (the edges are sorted by a).
  std::vector<int32_t> upper_start(static_cast<size_t>(nv) + 1);
  parallel_for(threads, ne + 1, [&](int64_t e) {
    const int32_t prev = e == 0 ? -1 : adj.edge_vertices[static_cast<size_t>(e - 1)][0];
    const int32_t cur = e == ne ? nv : adj.edge_vertices[static_cast<size_t>(e)][0];
    for (int32_t v = prev + 1; v <= cur; ++v) upper_start[v] = static_cast<int32_t>(e);
  });
  const auto higher_end = [&](int64_t e, auto&& g) { g(adj.edge_vertices[e][1]); };
  InOrderScatter lower_rows(ne, nv, higher_end);
  std::vector<int32_t> lower(static_cast<size_t>(nv) + 1, 0);  // lower[v + 1]: edges (u, v)
  lower_rows.count(lower, nv);
  adj.offsets.clear();
  resize_advised(adj.offsets, static_cast<size_t>(nv) + 1, 0);
  for (int32_t v = 0; v < nv; ++v)
    adj.offsets[v + 1] = adj.offsets[v] + lower[v + 1] + (upper_start[v + 1] - upper_start[v]);
  resize_advised(adj.neighbors, static_cast<size_t>(adj.offsets[nv]));
  resize_advised(adj.edge_of, static_cast<size_t>(adj.offsets[nv]));
  lower_rows.fill(adj.offsets.data(), [&](int32_t slot, int64_t e) {
    adj.neighbors[slot] = adj.edge_vertices[e][0];
    adj.edge_of[slot] = static_cast<int32_t>(e);
  });
  parallel_for(
      threads, nv,
      [&](int64_t v) {
        for (int32_t e = upper_start[v], k = adj.offsets[v] + lower[v + 1]; e < upper_start[v + 1];
             ++e, ++k) {
          adj.neighbors[k] = adj.edge_vertices[e][1];
          adj.edge_of[k] = e;
        }
      },
      int64_t{4096});
}

void detail::fill_vertex_faces(Adjacency& adj, const Triangles& F, int32_t nv) {
  const auto nf = static_cast<int64_t>(F.rows());
  // Vertex -> face CSR, faces in increasing order; a repeated index counts once per face.
  const auto distinct_corners = [&](int64_t f, auto&& g) {
    const int32_t i = F(f, 0), j = F(f, 1), k = F(f, 2);
    g(i);
    if (j != i) g(j);
    if (k != i && k != j) g(k);
  };
  InOrderScatter rows(nf, nv, distinct_corners);
  adj.face_offsets.clear();
  resize_advised(adj.face_offsets, static_cast<size_t>(nv) + 1, 0);
  rows.count(adj.face_offsets, nv);
  prefix_sum(adj.face_offsets);
  resize_advised(adj.faces, static_cast<size_t>(adj.face_offsets[nv]));
  rows.fill(adj.face_offsets.data(),
            [&](int32_t slot, int64_t f) { adj.faces[slot] = static_cast<int32_t>(f); });
}

bool Adjacency::has_non_manifold_edges() const {
  return std::any_of(edge_face_count.begin(), edge_face_count.end(),
                     [](uint8_t c) { return c > 2; });
}

}  // namespace asperity
