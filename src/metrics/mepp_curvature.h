#pragma once
// The curvature tensor exactly as the author's MEPP / MEPP2 code integrates it (spec §2.2),
// which MSDM2 uses instead of the project's exact variant (include/asperity/curvature.h):
// a depth-first walk from the vertex that only follows edges pointing away from the centre,
// each edge clipped to the ball, beta = asin of the clamped sine of the dihedral angle, the
// sum divided by pi rho^2. On a sphere it is biased low by about 15-25 %; that bias is part
// of the reference values MSDM2 is compared against.

#include <Eigen/Core>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"

namespace asperity::detail {

struct MeppCurvature {
  /// |lambda_1|: the eigenvalue of largest magnitude, always >= 0.
  Eigen::VectorXd k_max;
  /// lambda_2 * sign(lambda_1) (with sign(0) = -1, as in MEPP2).
  Eigen::VectorXd k_min;
};

/// Unit face normals normalize((q - p) x (r - q)); zero for a zero-area face.
Positions mepp_face_normals(const TriMesh& mesh);

/// Curvature at every vertex with ball radius rho (mesh units). Parallel over vertices;
/// bit-identical for any thread count. Edges that are not shared by exactly two faces carry
/// no dihedral angle but are still walked through, as in MEPP; zero-length edges carry none
/// either (MEPP2 would divide 0 by 0 there).
MeppCurvature mepp_curvature(const TriMesh& mesh, const Adjacency& adjacency,
                             const Positions& face_normals, double rho);

}  // namespace asperity::detail
