#pragma once
/// \file estimators.h
/// \brief The roughness estimators Lavoué 2009 compares against (spec §6): Karni-Gotsman
/// geometric Laplacian, Corsini M1 and M2, Lavoué 2006 curvature variance, and the FMPD
/// local roughness of Wang, Torkhani & Montanvert 2012.
///
/// Every estimator is computed on the mesh translated to its bounding-box centre and divided
/// by L (largest bounding-box side), so lengths are fractions of L and the values are
/// invariant under translation and uniform scaling (bit-identical for powers of two).
/// Results are per vertex, never NaN, and bit-identical for any thread count. The formulas
/// as implemented are in docs/estimators.md.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "asperity/core/mesh.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/roughness.h"

namespace asperity {

/// A roughness estimator: Lavoue2009 is compute_roughness() (roughness.h), the others are
/// the rivals of spec §6. estimate_roughness() computes any of them.
enum class RoughnessMethod { Lavoue2009, GeometricLaplacian, M1, M2, CurvatureVariance, Fmpd };

/// The command-line name: "lavoue2009", "gl", "m1", "m2", "curvature-variance", "fmpd".
std::string_view method_name(RoughnessMethod method);

/// Comma-separated list of every method name, for help texts and error messages.
std::string method_names();

/// Inverse of method_name(). \throws InvalidInput naming the valid names for anything else.
RoughnessMethod parse_method(std::string_view name);

/// Neighbourhood of M1's dihedral-angle variance (spec §6.2 leaves it open).
enum class DihedralStar {
  Incident,  ///< the edges incident to v
  Closed,    ///< incident edges plus the edges opposite v in its triangles. Default.
};

struct EstimatorOptions {
  /// M1: which edges around v enter the variance. Default Closed.
  DihedralStar m1_star = DihedralStar::Closed;
  /// M2: number of scales S; scale s uses 5 s Taubin iterations and the s-ring.
  /// Default 3; range [1, 10].
  int m2_scales = 3;
  /// M2: Taubin shrinking factor, in (0, 1). Default 0.6307.
  double m2_lambda = 0.6307;
  /// M2: Taubin inflating factor, in (-1, 0) with |mu| > lambda. Default -0.6732.
  double m2_mu = -0.6732;
  /// Curvature variance: curvature ball radius (fraction of L, default 0.005) and its rule
  /// (default: at least the mean edge length, spec §14 item 3).
  CurvatureOptions cv_curvature = {.radius = 0.005, .directions = false};
  /// Curvature variance: window radius, fraction of L. Default 0.015; range (0, 1].
  double cv_window = 0.015;
  /// Curvature variance: Gaussian sigma of the sample weights, fraction of L. Default
  /// 0.008; range (0, 1].
  double cv_sigma = 0.008;
  /// Lavoue2009: the options of compute_roughness() (defaults of RoughnessOptions).
  RoughnessOptions lavoue2009 = {};
};

/// Per-vertex values of any estimator. Lavoue2009 is compute_roughness(mesh,
/// options.lavoue2009).roughness (in 1/L; call compute_roughness() itself for its other
/// fields). The rivals' units are in docs/estimators.md; all but FMPD are 0 where the surface
/// is smooth or flat, FMPD is in [0.0005^0.15, 0.2^0.15]. Isolated vertices get the
/// estimator's "no roughness" value (0; the floor 0.0005^0.15 for FMPD).
/// \pre require_valid(mesh).
/// \throws InvalidInput for invalid options.
Eigen::VectorXd estimate_roughness(const TriMesh& mesh, RoughnessMethod method,
                                   const EstimatorOptions& options = {});
/// The same bits from a prepared mesh's box and adjacency (input_order_adjacency).
Eigen::VectorXd estimate_roughness(const PreparedMesh& p, RoughnessMethod method,
                                   const EstimatorOptions& options = {});

}  // namespace asperity
