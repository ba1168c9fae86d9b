#pragma once
/// \file estimators.h
/// \brief The estimators experiment of Lavoué 2009 (Fig. 10): lavoue2009 and the five rival
/// estimators (metrics/estimators.h) on one mesh, with their statistics, histograms, and the
/// Spearman rank correlation of each rival with lavoue2009 (do they find the same rough
/// regions?).

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "asperity/experiments/report.h"
#include "asperity/metrics/estimators.h"

namespace asperity::experiments {

/// Ranks of `values` from 0 (smallest); tied values share their mean rank.
Eigen::VectorXd ranks(std::span<const double> values);

/// Spearman's rank correlation: the Pearson correlation of ranks(a) and ranks(b), in
/// [-1, 1]; 0 when either is constant. \pre a.size() == b.size().
double spearman_correlation(std::span<const double> a, std::span<const double> b);

struct EstimatorsOptions {
  /// Options of the estimators; `estimators.lavoue2009` is the roughness of lavoue2009
  /// (defaults of RoughnessOptions).
  EstimatorOptions estimators = {};
};

struct EstimatorMap {
  RoughnessMethod method = RoughnessMethod::Lavoue2009;
  Eigen::VectorXd values;  ///< per vertex (units in docs/estimators.md)
  double min = 0, median = 0, p90 = 0, p99 = 0, max = 0, zero_fraction = 0;
  double seconds = 0;
  /// Spearman correlation with lavoue2009 (1 for lavoue2009 itself).
  double spearman_with_lavoue2009 = 1;
  /// The file name of its map in the report: "METHOD.ply".
  std::string map_file() const;
};

struct EstimatorsResult {
  EstimatorsOptions options;
  std::string path, name;
  int64_t vertices = 0;
  std::vector<EstimatorMap> estimators;  ///< every method, lavoue2009 first
  double seconds = 0;
};

EstimatorsResult run_estimators_experiment(const ExperimentInput& input,
                                           const EstimatorsOptions& options = {},
                                           const ExperimentHooks& hooks = {});

/// report.md, results.json and METHOD_hist.svg per estimator. The maps (METHOD.ply, see
/// EstimatorMap::map_file()) are the caller's to write, e.g. with write_ply and colorize().
Report estimators_report(const EstimatorsResult& result);

}  // namespace asperity::experiments
