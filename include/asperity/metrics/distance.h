#pragma once
/// \file distance.h
/// \brief Geometric surface distances between two meshes (any connectivity), sampled on the
/// surfaces: one-sided and symmetric RMS and Hausdorff distances, as Metro reports them.

#include <Eigen/Core>
#include <cstdint>

#include "asperity/core/mesh.h"

namespace asperity {

struct SurfaceDistanceOptions {
  /// Samples per vertex of the sampled mesh, spread over its faces in proportion to their
  /// areas (the vertices themselves are always samples). Default 10; range [0, 1000].
  double samples_per_vertex = 10;
  uint64_t seed = 1;  ///< sample placement seed (deterministic)
};

struct SurfaceDistance {
  /// One-sided distances from the samples of `a` to the surface of `b` and back, as
  /// fractions of L (computed in a's unit box, so the same at any scale of the input).
  /// Symmetric values are the larger of the two directions (Metro).
  double rms_ab = 0, rms_ba = 0, hausdorff_ab = 0, hausdorff_ba = 0;
  double rms() const { return std::max(rms_ab, rms_ba); }
  double hausdorff() const { return std::max(hausdorff_ab, hausdorff_ba); }
  double L = 1;  ///< largest bounding-box side of `a`: times a value gives input units
  /// Distance of every vertex of `b` to the surface of `a` (the per-vertex map), in L.
  Eigen::VectorXd vertex_distance_b;
  int64_t samples_a = 0, samples_b = 0;
};

/// Surface distances between `a` (reference) and `b`. Identical meshes give exactly 0.
/// Parallel over samples; bit-identical for any thread count.
/// \pre require_valid on both. \throws InvalidInput for invalid options.
SurfaceDistance surface_distance(const TriMesh& a, const TriMesh& b,
                                 const SurfaceDistanceOptions& options = {});

}  // namespace asperity
