#pragma once
/// \file toolkit.h
/// \brief Small mesh helpers every layer uses, each written once: unit-box normalisation,
/// mean edge lengths, a field as a span, referenced-vertex masks and the umbrella smoothing step.

#include <cstdint>
#include <span>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"

namespace asperity {

/// A per-vertex field as the span the statistics, writers and colour maps take.
inline std::span<const double> span_of(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<size_t>(v.size())};
}

/// Vertex v of P as a column vector.
inline Eigen::Vector3d position(const Positions& P, int32_t v) {
  return P.row(v).transpose();
}

/// Positions translated to the centre of `box` and divided by its largest side L, so that
/// every length is a fraction of L: row i is (V(order[i]) - centre) / L, or (V(i) - centre) / L
/// when `order` is empty. Dividing by a power of two times L gives the same bits, so scaling
/// the input by 8 changes nothing. \pre box.max_side() > 0 and order indices in range.
Positions unit_box_positions(const Positions& V, const BoundingBox& box,
                             std::span<const int32_t> order = {});

/// The mesh with unit_box_positions(mesh.V, bounding_box(mesh)) and the same faces.
TriMesh unit_box_mesh(const TriMesh& mesh);

/// Mean length of the undirected edges of the adjacency, summed in edge order (0 when there
/// are none): each edge counts once, whatever the number of faces using it.
double mean_edge_length(const Positions& V, const Adjacency& adjacency);

/// Mean length of the three sides of every face, summed in face order (0 without faces): an
/// interior edge counts twice, a boundary edge once. A cell size for closest-point grids,
/// cheaper than mean_edge_length when no adjacency exists.
double mean_face_side_length(const TriMesh& mesh);

/// mask[i] = 1 for every i in [0, n) that occurs in `indices` (others, and indices outside
/// [0, n), are ignored), else 0.
std::vector<uint8_t> index_mask(std::span<const int32_t> indices, size_t n);

/// index_mask of the face indices: 1 for each vertex referenced by at least one face.
std::vector<uint8_t> referenced_mask(const TriMesh& mesh);

/// The mesh without its unreferenced vertices (same faces, same vertex order otherwise): the
/// reference of the experiments and of `compress --target`, since surface distances and
/// MSDM2 also sample isolated vertices.
TriMesh compact(const TriMesh& mesh);

/// Root mean square of the displacements |b_v - a_v| over all rows (input units; a and b of
/// the same size): the watermark's distortion, in the CLI and the experiment.
double rms_displacement(const Positions& a, const Positions& b);

/// One Jacobi pass of the uniform umbrella operator: to(v) = from(v) + gamma (mean of the
/// graph neighbours' from - from(v)); a vertex without neighbours is copied. `to` must have
/// the size of `from` and be another array. Parallel over vertices, bit-identical for any
/// thread count.
void umbrella_step(const Adjacency& adjacency, const Positions& from, Positions& to, double gamma);

}  // namespace asperity
