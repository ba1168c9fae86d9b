#pragma once
/// \file msdm2.h
/// \brief MSDM2 (Lavoué 2011): multiscale perceptual distance between a reference mesh and a
/// distorted version of it, with any connectivity.

#include <Eigen/Core>

#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"

namespace asperity {

/// MSDM2 (Lavoué 2011): multiscale, no connectivity correspondence needed; each vertex of
/// the evaluated mesh is matched to its closest point on the other surface. Follows the
/// author's public implementation (spec §8); see docs/metrics.md for every choice.
enum class Msdm2Direction {
  Symmetric,        ///< mean of the two directions (default, as in the author's tool)
  TestToReference,  ///< local values on the test mesh, matched onto the reference
  ReferenceToTest,  ///< local values on the reference, matched onto the test mesh
};

struct Msdm2Options {
  int scales = 3;  ///< number of scales n: curvature radii (0.002 + 0.001 i) L, windows 5x that
  Msdm2Direction direction = Msdm2Direction::Symmetric;
};

struct Msdm2Result {
  double value = 0;  ///< MSDM2 per `direction`, in [0, 1)
  double test_to_reference = 0;
  double reference_to_test = 0;
  Eigen::VectorXd local;  ///< LMSDM2 per vertex of the test mesh (test -> reference)
};

/// MSDM2(reference, test). Identical meshes give exactly 0. `reference_report` and
/// `test_report`, when given, are analyze() of the meshes (a caller that has them saves the
/// analysis; they are trusted).
/// \throws InvalidInput for non-manifold input (the reference implementation silently
/// returns wrong numbers there) or invalid options.
Msdm2Result compute_msdm2(const TriMesh& reference, const TriMesh& test,
                          const Msdm2Options& options = {},
                          const MeshReport* reference_report = nullptr,
                          const MeshReport* test_report = nullptr);
/// The same with the reference prepared once (its report, box, and adjacency renumbered back
/// to the input order instead of a second one), bit-identical.
Msdm2Result compute_msdm2(const PreparedMesh& reference, const TriMesh& test,
                          const Msdm2Options& options = {},
                          const MeshReport* test_report = nullptr);

}  // namespace asperity
