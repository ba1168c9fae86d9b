#pragma once
// The curvature tensor exactly as the author's MEPP / MEPP2 code integrates it (spec §2.2),
// which MSDM2 uses instead of the project's exact variant (include/asperity/curvature.h):
// a depth-first walk from the vertex that only follows edges pointing away from the centre,
// each edge clipped to the ball, beta = asin of the clamped sine of the dihedral angle, the
// sum divided by pi rho^2. On a sphere it is biased low by about 15-25 %; that bias is part
// of the reference values MSDM2 is compared against.

#include <Eigen/Core>
#include <cmath>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"

namespace asperity::detail {

/// MEPP2's segment / sphere intersection, shared by the curvature walk and the MSDM2 window
/// (each applies its own guards, see their clip functions): for the segment p + s v and the
/// sphere (o, r), a = |v|^2, the discriminant delta of a s^2 + b s + c = 0 and its larger
/// root t (meaningless when a = 0 or delta < 0).
struct MeppRoot {
  double a, delta, t;
};
inline MeppRoot mepp_sphere_root(const Eigen::Vector3d& o, double r, const Eigen::Vector3d& p,
                                 const Eigen::Vector3d& v) {
  const Eigen::Vector3d w = p - o;
  const double a = v.dot(v);
  const double b = 2.0 * v.dot(w);
  const double c = w.dot(w) - r * r;
  const double delta = b * b - 4. * a * c;
  return {a, delta, (-b + std::sqrt(delta)) / (2.0 * a)};
}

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
