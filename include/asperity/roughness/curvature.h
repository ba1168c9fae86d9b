#pragma once
/// \file curvature.h
/// \brief Normal-cycle curvature tensor integrated over a ball (Cohen-Steiner & Morvan 2003,
/// geodesic-disk form of Alliez et al. 2003), as used by Lavoué 2009 §3.2.
///
/// T(v) = 1/(pi rho^2) * sum over edges e of beta(e) |e ∩ B| ê êᵀ, where B is the window
/// W_rho(v) (connected vertices inside the ball of radius rho), every edge with an end in B
/// counts with the length of its part inside the ball, and beta(e) is the signed dihedral
/// angle (full range, atan2). Principal curvatures are the two eigenvalues of T whose
/// eigenvectors are tangent; the eigenvector of the larger one is the direction of *minimum*
/// curvature (dihedral angles accumulate across the bending direction).

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/threads.h"  // kMaxThreads
#include "asperity/core/toolkit.h"  // mean_edge_length, the AtLeastMeanEdge rule

namespace asperity {

/// How the integration radius follows the mesh resolution.
enum class RadiusRule {
  /// rho = max(radius L, mean edge length): below one edge length the ball sees only the
  /// incident edges and the estimate scales like h / rho (spec §14 item 3, paper-faithful).
  /// Default of compute_curvature().
  AtLeastMeanEdge,
  /// rho = radius L exactly.
  Fixed,
};

/// "auto", "fixed": the names of the CLI's curvature --radius-rule and of core/fields.h.
std::span<const std::pair<std::string_view, RadiusRule>> enum_names(RadiusRule);

/// The smallest CurvatureOptions::radius (and RoughnessOptions::curvature_radius), a fraction
/// of L: the CLI's lower bound; below it the ball sees nothing but rounding.
inline constexpr double kMinCurvatureRadius = 1e-6;

struct CurvatureOptions {
  /// Ball radius rho as a fraction of L (largest bounding-box side). Default 0.005 (the
  /// MSDM default); range [kMinCurvatureRadius, 1].
  double radius = 0.005;
  /// When > 0, rho in the mesh's own units, overriding `radius` and `rule`.
  double radius_absolute = 0.0;
  RadiusRule rule = RadiusRule::AtLeastMeanEdge;
  /// Also return the principal directions (two #V by 3 arrays).
  bool directions = true;
  /// Also return k_min (the roughness pipeline needs only k_max; without it k_min is empty).
  bool k_min = true;
  /// Threads of the per-vertex loops; 0 (default) = the process setting (set_thread_count).
  /// Results do not depend on it.
  int threads = 0;
};

/// Per-vertex principal curvatures, in inverse units of the positions they were computed on.
struct Curvature {
  Eigen::VectorXd k_max;  ///< largest absolute principal curvature, >= 0
  /// The other principal curvature, signed relative to the largest: > 0 on elliptic points,
  /// < 0 on hyperbolic ones; |k_min| <= k_max.
  Eigen::VectorXd k_min;
  Positions dir_max;  ///< unit direction of maximum curvature (empty unless requested)
  Positions dir_min;  ///< unit direction of minimum curvature (empty unless requested)
  double radius = 0;  ///< rho actually used, in the mesh's units
};

/// \throws InvalidInput naming the field unless: radius_absolute is 0 or a positive finite
/// length, else radius is in [kMinCurvatureRadius, 1]; rule is a RadiusRule; threads in
/// [0, kMaxThreads]. compute_curvature() and curvature_radius() call it.
void validate(const CurvatureOptions& options);

/// The radius compute_curvature() will use, in the mesh's units.
/// \throws InvalidInput when options.radius or radius_absolute is out of range.
double curvature_radius(const TriMesh& mesh, const Adjacency& adjacency,
                        const CurvatureOptions& options = {});

/// Curvature at every vertex. Edges on a boundary or shared by more than two faces, edges of
/// zero length and edges of zero-area faces carry no dihedral angle; an isolated vertex gets
/// 0. Parallel over vertices; bit-identical for any thread count.
/// \pre require_valid(mesh).
/// \throws InvalidInput for invalid options.
Curvature compute_curvature(const TriMesh& mesh, const Adjacency& adjacency,
                            const CurvatureOptions& options = {});

/// compute_curvature(p.mesh, build_adjacency(p.mesh), options), bit for bit, from the
/// prepared box, spatial order and adjacency (input_order_adjacency): no box or adjacency
/// built again.
Curvature compute_curvature(const PreparedMesh& p, const CurvatureOptions& options = {});

}  // namespace asperity
