#pragma once
/// \file simplification.h
/// \brief The simplification experiment of Lavoué 2009 (Fig. 11): every mesh is simplified
/// by meshoptimizer's edge-collapse simplifier (from the original each time) to each target
/// vertex count, and lavoue2009 and the rival estimators are computed on every level: max,
/// 99th percentile and their variation in % relative to the first level, plus one histogram
/// per estimator over the levels.

#include <cstdint>
#include <string>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/experiments/charts.h"
#include "asperity/experiments/report.h"
#include "asperity/metrics/estimators.h"

namespace asperity::experiments {

/// A simplification of a mesh: a subset of its vertices (in their original order and
/// positions), new faces.
struct Simplified {
  TriMesh mesh;
  int64_t requested = 0;  ///< the target vertex count
  float error = 0;        ///< meshoptimizer's relative error of the result
};

/// Simplifies `mesh` to about `target` vertices with meshopt_simplify (edge collapse,
/// quadric error, no error bound). meshopt_simplify stops at an index count, so the index
/// target is corrected up to 8 times by the ratio of the counts and the result closest to the
/// target is kept (stopping within 0.5 % of it, or when meshoptimizer cannot go further).
/// A target at or above the referenced vertex count returns the mesh without its
/// unreferenced vertices. \pre require_valid(mesh).
Simplified simplify_to(const TriMesh& mesh, int64_t target);

struct SimplificationOptions {
  /// Target vertex counts, one level each. Default 30000, 20000, 10000, 5000 (the paper's
  /// Dyno levels); each in [4, 1e9].
  std::vector<int64_t> targets = {30000, 20000, 10000, 5000};
  /// When not empty, the targets are these fractions of each mesh's referenced vertex count
  /// instead (each in (0, 1]; at least 4 vertices).
  std::vector<double> fractions = {};
  /// The estimators; `estimators.lavoue2009` is the roughness of lavoue2009 (defaults of
  /// RoughnessOptions), the other fields those of the rivals.
  EstimatorOptions estimators = {};
};

/// Statistics of one estimator on one level.
struct EstimatorLevel {
  int64_t vertices = 0;
  double max = 0, p99 = 0, zero_fraction = 0;
  double max_variation_pct = 0, p99_variation_pct = 0;  ///< (x / x_first - 1) * 100
};

struct EstimatorOverLevels {
  RoughnessMethod method = RoughnessMethod::Lavoue2009;
  std::vector<Series> values;  ///< per level: label "N v" and the per-vertex values
  std::vector<EstimatorLevel> levels;
  double max_variation_pct = 0, p99_variation_pct = 0;  ///< first -> last level
  double largest_abs_p99_variation_pct = 0;
};

struct SimplificationLevel {
  int64_t requested = 0, vertices = 0, faces = 0;
  double mean_edge = 0;         ///< mean face edge length, fraction of the level's L
  double curvature_radius = 0;  ///< of lavoue2009, fraction of L
  bool windows_below_ring = false;
  double simplify_error = 0;  ///< meshoptimizer's relative error
};

struct SimplificationMesh {
  std::string path, name;
  int64_t vertices = 0;  ///< referenced vertices of the input
  std::vector<SimplificationLevel> levels;
  std::vector<EstimatorOverLevels> estimators;  ///< one per method, lavoue2009 first
};

struct SimplificationResult {
  SimplificationOptions options;
  std::vector<SimplificationMesh> meshes;
  double seconds = 0;
};

/// Every method of RoughnessMethod, lavoue2009 first.
const std::vector<RoughnessMethod>& all_methods();

SimplificationResult run_simplification_experiment(const std::vector<ExperimentInput>& inputs,
                                                   const SimplificationOptions& options = {},
                                                   const ExperimentHooks& hooks = {});

/// report.md, results.json and NAME_METHOD.svg (histograms over the levels) per mesh.
Report simplification_report(const SimplificationResult& result);

}  // namespace asperity::experiments
