#pragma once
/// \file classes.h
/// \brief Two classes of a roughness map, rough and smooth: plain 2-means (the masking corpus
/// of Lavoué 2009 §4.4.1), and a spatially coherent version: K-means initialised,
/// then a Markov random field (Potts prior over the mesh edges, one Gaussian per class)
/// minimised by iterated conditional modes, as reconstructed in the spec §10 from Lavoué &
/// Wolf 2008. Used by the codec's two-level mode (Lavoué 2009 §5.1).

#include <cstdint>
#include <span>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"

namespace asperity {

/// 1-D 2-means (Lloyd) on per-vertex values, centres started at the minimum and maximum and
/// iterated until no label changes. A value goes to the nearer centre (ties: smooth).
struct TwoClasses {
  std::vector<uint8_t> rough;  ///< 1 for the class of the larger centre, per vertex
  double smooth_centre = 0, rough_centre = 0;
  int64_t rough_count = 0;
  int iterations = 0;
};
TwoClasses two_means(std::span<const double> values);

struct MrfOptions {
  /// Potts weight beta per disagreeing neighbour (dimensionless: the data term is a Gaussian
  /// negative log-likelihood). Default 1 (spec §10); range [0, 100]; 0 gives plain K-means.
  double beta = 1.0;
  /// Sweep limit; stops earlier when fewer than `tolerance` of the labels change. Defaults
  /// 30 and 0.001 (spec §10).
  int max_sweeps = 30;
  double tolerance = 0.001;
};

/// Labels each vertex rough (1) or smooth (0). Sweeps visit the vertices in index order and
/// update in place (Gauss-Seidel), re-estimating each class's mean and deviation after every
/// sweep, so the result is deterministic. `iterations` of the result counts the ICM sweeps.
/// \pre require_valid(mesh). \throws InvalidInput if values has not #V entries or options are
/// out of range.
TwoClasses mrf_two_classes(const TriMesh& mesh, std::span<const double> values,
                           const MrfOptions& options = {});
/// The same labels from a mesh prepared once (its adjacency, not another).
TwoClasses mrf_two_classes(const PreparedMesh& mesh, std::span<const double> values,
                           const MrfOptions& options = {});

}  // namespace asperity
