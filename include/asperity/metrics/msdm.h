#pragma once
/// \file msdm.h
/// \brief MSDM (Lavoué et al. 2006): perceptual distance between a reference mesh and a
/// distorted version with the same connectivity. Any connectivity: msdm2.h.

#include <Eigen/Core>

#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"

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
/// The same with the reference prepared once (its box, and its adjacency renumbered back to
/// the input order: the test mesh has the same faces), bit-identical.
MsdmResult compute_msdm(const PreparedMesh& reference, const TriMesh& test,
                        const MsdmOptions& options = {});

}  // namespace asperity
