#pragma once
/// \file adjacency.h
/// \brief Compressed (CSR) vertex adjacency with an undirected edge table, built once.

#include <array>
#include <cstdint>
#include <memory>
#include <new>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "asperity/core/mesh.h"

namespace asperity {

/// std::allocator whose resize(n) leaves the new elements default-initialised (for ints: not
/// written): build_adjacency writes every slot of its arrays on the threads, and a zero fill
/// first would be a serial pass, taking all the page faults of the new memory on one thread.
/// assign(n, value) and the other value-taking calls initialise as usual.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
/// A std::vector whose resize(n) does not zero the new elements (DefaultInitAllocator).
template <class T>
using UninitVector = std::vector<T, DefaultInitAllocator<T>>;

/// Read-only connectivity shared by every per-vertex algorithm.
///
/// Vertex v's neighbours are `neighbors[offsets[v] .. offsets[v+1])`, sorted by index; the
/// undirected edge joining v to `neighbors[k]` is `edge_of[k]`. Edge e joins
/// `edge_vertices[e] = {a, b}` with a < b; `edge_faces[e]` holds its first two incident faces
/// (-1 when absent) and `edge_face_count[e]` how many faces use it (1 = boundary, 2 = manifold,
/// 3+ = non-manifold; saturates at 255, one byte per edge). A face with a repeated index
/// contributes its one proper edge once.
/// The faces using vertex v are `faces[face_offsets[v] .. face_offsets[v+1])`, in increasing
/// order; a face with a repeated index is listed once at each of its distinct vertices. This
/// vertex -> face table is optional (28 bytes per vertex): drop_vertex_faces() frees it, and
/// has_vertex_faces() tells whether it is there.
struct Adjacency {
  std::vector<int32_t> offsets;                        ///< #V+1
  UninitVector<int32_t> neighbors;                     ///< 2 #E
  UninitVector<int32_t> edge_of;                       ///< 2 #E, parallel to neighbors
  UninitVector<std::array<int32_t, 2>> edge_vertices;  ///< #E
  UninitVector<std::array<int32_t, 2>> edge_faces;     ///< #E
  UninitVector<uint8_t> edge_face_count;               ///< #E, min(count, 255)
  std::vector<int32_t> face_offsets;                   ///< #V+1
  UninitVector<int32_t> faces;                         ///< vertex -> face, <= 3 #F

  int32_t num_vertices() const { return static_cast<int32_t>(offsets.size()) - 1; }
  int32_t num_edges() const { return static_cast<int32_t>(edge_vertices.size()); }
  std::span<const int32_t> neighbors_of(int32_t v) const {
    return {neighbors.data() + offsets[v], neighbors.data() + offsets[v + 1]};
  }
  std::span<const int32_t> edges_of(int32_t v) const {
    return {edge_of.data() + offsets[v], edge_of.data() + offsets[v + 1]};
  }
  /// \pre has_vertex_faces().
  std::span<const int32_t> faces_of(int32_t v) const {
    return {faces.data() + face_offsets[v], faces.data() + face_offsets[v + 1]};
  }
  bool has_vertex_faces() const { return !face_offsets.empty(); }
  /// Frees the vertex -> face table (for algorithms that do not need it).
  void drop_vertex_faces() {
    std::vector<int32_t>().swap(face_offsets);
    UninitVector<int32_t>().swap(faces);
  }
  /// Whether some edge has more than two faces.
  bool has_non_manifold_edges() const;
};

/// The largest face count whose tables fit the 32-bit offsets: the vertex -> face table has
/// up to 3 #F entries and the neighbour table 2 #E <= 3 #F, so 3 #F must not exceed INT32_MAX
/// (715,827,882 faces). A larger mesh is refused rather than indexed with a wrapped offset;
/// tile it instead.
inline constexpr int64_t kMaxAdjacencyFaces = INT32_MAX / 3;

/// \throws InvalidInput when a mesh of `vertices` and `faces` exceeds the 32-bit tables
/// (more than INT32_MAX vertices or kMaxAdjacencyFaces faces), naming both counts.
void require_adjacency_fits(int64_t vertices, int64_t faces);

/// Builds the adjacency (edges and vertex -> face lists) by count, prefix sum and scatter;
/// O(#F log valence).
/// Requires indices in range (see require_valid).
/// \throws InvalidInput as require_adjacency_fits.
Adjacency build_adjacency(const TriMesh& mesh);

namespace detail {
/// build_adjacency's last steps: the vertex rows (offsets, neighbors, edge_of) from
/// edge_vertices, which must be in increasing (a, b) order with a < b; and the vertex -> face
/// table of faces F. Every field of an Adjacency is thus a function of its edges and faces
/// alone, whatever order they were found in.
void fill_vertex_rows(Adjacency& adjacency, int32_t vertices);
void fill_vertex_faces(Adjacency& adjacency, const Triangles& F, int32_t vertices);
}  // namespace detail

}  // namespace asperity
