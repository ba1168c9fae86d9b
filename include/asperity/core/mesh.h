#pragma once
/// \file mesh.h
/// \brief TriMesh (two arrays), its bounding box, input checks and a topology report.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace asperity {

/// #V by 3 vertex positions, row-major so that x, y, z of a vertex are contiguous.
using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 3 vertex indices (0-based), counter-clockwise seen from outside.
using Triangles = Eigen::Matrix<int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// The precision in which a mesh's positions were stored where they came from: a writer
/// that keeps it loses nothing.
enum class PositionPrecision : uint8_t {
  Double,  ///< text formats, PLY with double (or int32) coordinates, computed positions
  Float,   ///< STL, PLY with float (or 8/16-bit integer) coordinates
};

/// A triangle mesh: plain data, no hidden state. Treated as immutable once checked.
struct TriMesh {
  Positions V;
  Triangles F;
  /// Set by the readers; write_ply and write_mesh(.ply) store float positions only when it is
  /// Float and every coordinate is exactly a float, double positions otherwise.
  PositionPrecision precision = PositionPrecision::Double;
};

/// Axis-aligned bounding box.
struct BoundingBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  /// L, the largest side: the paper's "length of the cubic bounding box". Every relative
  /// length in asperity (radii, scales, noise) is a fraction of it.
  double max_side() const { return (max - min).maxCoeff(); }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};

/// Bounding box of the vertices referenced by at least one face (unreferenced vertices,
/// common in scans, do not change L). Falls back to all vertices when F is empty.
BoundingBox bounding_box(const TriMesh& mesh);

/// Checks the preconditions of every algorithm: at least one face, every index in range,
/// every coordinate finite, a bounding box of non-zero size whose sides are finite (a box
/// from -1e308 to 1e308 overflows: the message names the two vertices) and at least
/// DBL_MIN (smaller boxes cannot be normalised to L = 1 without losing precision).
/// Returns the bounding box it checked (bounding_box(mesh)).
/// \throws InvalidInput naming the first offending element.
BoundingBox require_valid(const TriMesh& mesh);

/// What a mesh holds and what is unusual about it (`asperity info`). None of these
/// conditions is an error: each has a defined result, see docs/algorithms.md.
struct MeshReport {
  int64_t vertices = 0;
  int64_t faces = 0;
  int64_t unreferenced_vertices = 0;  ///< used by no face
  int64_t duplicate_vertices = 0;     ///< same position as an earlier vertex
  int64_t degenerate_faces = 0;       ///< a repeated index or zero area
  int64_t duplicate_faces = 0;        ///< same vertex set as an earlier face
  int64_t edges = 0;                  ///< undirected, from non-repeated index pairs
  int64_t boundary_edges = 0;         ///< used by one face
  int64_t non_manifold_edges = 0;     ///< used by three faces or more
  int64_t non_manifold_vertices = 0;  ///< whose incident faces do not form one fan
  int64_t boundary_loops = 0;
  int64_t components = 0;            ///< connected components of the faces
  int64_t euler_characteristic = 0;  ///< V_used - E + F
  BoundingBox bbox;

  /// True when the mesh is a clean manifold: nothing above but boundaries and components.
  bool clean() const {
    return unreferenced_vertices == 0 && duplicate_vertices == 0 && degenerate_faces == 0 &&
           duplicate_faces == 0 && non_manifold_edges == 0 && non_manifold_vertices == 0;
  }
  /// One line naming what is off ("" when clean()).
  std::string warnings() const;
  /// The counts from unreferenced vertices to the Euler characteristic with their names, in
  /// the order of `asperity info` (its table and its JSON keys both read them from here).
  std::vector<std::pair<const char*, int64_t>> counts() const;
};

/// Computes the report. Requires indices in range (see require_valid).
MeshReport analyze(const TriMesh& mesh);

/// Refuses a mesh whose report counts non-manifold edges or vertices, for the computations
/// that need a manifold: InvalidInput "WHAT: non-manifold mesh (E edges, V vertices); WHY".
void require_manifold(const MeshReport& report, const std::string& what, const std::string& why);

}  // namespace asperity
