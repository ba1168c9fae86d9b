#pragma once
/// \file metric.h
/// \brief Perceptual distances between a reference mesh and a distorted version of it.

#include <Eigen/Core>

#include "asperity/mesh.h"

namespace asperity {

/// MSDM (Lavoué et al. 2006), with the constants of the author's implementation (spec §7.2)
/// and exact sample pairing (spec §7.3). All lengths are fractions of L, the largest side of
/// the reference's bounding box.
struct MsdmOptions {
  double curvature_radius = 0.005;  ///< ball radius of the curvature tensor (fixed, no rule)
  double window_radius = 0.015;     ///< radius of the local windows
  double sigma = 0.008;             ///< Gaussian weight sigma_w of the window samples
  /// Add 1 to the denominators of the three terms (the author's code); false gives the
  /// paper's eq. 9 with 0/0 taken as 0.
  bool stabilisers = true;
};

struct MsdmResult {
  double value = 0;       ///< MSDM in [0, 1): 0 for identical meshes
  Eigen::VectorXd local;  ///< LMSDM per vertex
};

/// MSDM(reference, test). The field is c = (|k_max| + |k_min|) / 2 in units of 1/L. For every
/// vertex, the window W_h is built on the reference and, separately, on the test mesh; each
/// window's samples (centre, members, edge points) are evaluated on both meshes at the same
/// combinatorial place, weighted by exp(-d^2 / (2 sigma^2)) with d measured on the mesh that
/// built the window; means and deviations come from each mesh's own window, the covariance is
/// the mean of the two windows' covariances. LMSDM = (0.4 L^3 + 0.4 C^3 + 0.2 S^3)^(1/3),
/// MSDM = (mean LMSDM^3)^(1/3).
/// \throws InvalidInput unless both meshes have the same vertex count and identical faces.
MsdmResult compute_msdm(const TriMesh& reference, const TriMesh& test,
                        const MsdmOptions& options = {});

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

/// MSDM2(reference, test). Identical meshes give exactly 0.
/// \throws InvalidInput for non-manifold input (the reference implementation silently
/// returns wrong numbers there) or invalid options.
Msdm2Result compute_msdm2(const TriMesh& reference, const TriMesh& test,
                          const Msdm2Options& options = {});

}  // namespace asperity
