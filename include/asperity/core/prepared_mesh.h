#pragma once
/// \file prepared_mesh.h
/// \brief A mesh checked and analysed once, with its box and adjacency: what every command
/// hands to the library's entry points so that no layer derives them a second time.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"

namespace asperity {

/// A read, checked mesh and what is derived from it once (prepare_mesh()): the report
/// (report.bbox is the bounding box, L its largest side), a spatial vertex order and the
/// adjacency of the mesh renumbered to that order, as the roughness pipeline walks it.
/// Entry points that accept a PreparedMesh (compute_roughness, ...) read these instead of
/// computing another box or adjacency; their plain-TriMesh overloads prepare what they need
/// themselves and give the same bits.
struct PreparedMesh {
  std::string path;         ///< where it was read from ("" when built in memory)
  double read_seconds = 0;  ///< time to read the file (0 when built in memory)
  TriMesh mesh;             ///< as given, input vertex order
  MeshReport report;        ///< analyze(mesh)
  /// order[i] = the input vertex at position i (detail::spatial_order of report.bbox).
  std::vector<int32_t> order;
  /// Of the mesh with vertex i = mesh vertex order[i]. Its vertex -> face table is dropped
  /// unless some edge has more than two faces (28 bytes per vertex; see roughness.cpp).
  Adjacency adjacency;

  double L() const { return report.bbox.max_side(); }
  Eigen::Vector3d centre() const { return report.bbox.center(); }
};

/// require_valid, analyze, the spatial order and the adjacency, with one bounding box and
/// one adjacency. \throws InvalidInput as require_valid and require_adjacency_fits.
PreparedMesh prepare_mesh(TriMesh mesh);

/// The adjacency of the mesh in its input numbering, equal field for field to
/// build_adjacency(p.mesh) (with its vertex -> face table), derived from p.adjacency by
/// renumbering its edges back and sorting them, not by finding the edges again: for the
/// entry points whose sums run in input vertex order (curvature, segmentation, the rival
/// estimators, scale suggestion, the continuous codec). Not counted as an adjacency build.
Adjacency input_order_adjacency(const PreparedMesh& p);

/// analyze() from a box and an adjacency already built: `adjacency` is that of the mesh with
/// its vertices renumbered by `rank` (rank[v] = the new index of vertex v; empty: the input
/// numbering), and must have its vertex -> face table. The same report as analyze(mesh).
MeshReport analyze(const TriMesh& mesh, const BoundingBox& box, const Adjacency& adjacency,
                   std::span<const int32_t> rank);

/// How many bounding boxes (bounding_box()) and adjacencies (build_adjacency()) this process
/// has computed: the tests check with it that a command derives them once per mesh. With the
/// environment variable ASPERITY_COUNT_PASSES set, the process prints them to stderr at exit
/// ("asperity: passes: B bounding boxes, A adjacencies").
struct PassCounts {
  int64_t bounding_boxes = 0, adjacencies = 0;
};
PassCounts pass_counts();

namespace detail {
void count_bounding_box();
void count_adjacency();
/// The mesh in the unit box of `box` (unit_box_positions) with its vertices renumbered to
/// `order` (vertex i = mesh vertex order[i]) and the faces renumbered to match.
TriMesh unit_mesh_in_order(const TriMesh& mesh, const BoundingBox& box,
                           std::span<const int32_t> order);
}  // namespace detail

}  // namespace asperity
