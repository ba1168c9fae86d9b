#include "asperity/experiments/estimators.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

#include "asperity/core/stats.h"
#include "asperity/experiments/charts.h"
#include "asperity/experiments/simplification.h"
#include "experiments/common.h"

namespace asperity::experiments {

Eigen::VectorXd ranks(std::span<const double> v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  Eigen::VectorXd r(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < order.size();) {  // ties get their mean rank
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k)
      r[static_cast<Eigen::Index>(order[k])] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return r;
}

double spearman_correlation(std::span<const double> x, std::span<const double> y) {
  const Eigen::VectorXd rx = ranks(x), ry = ranks(y);
  const Eigen::ArrayXd a = rx.array() - rx.mean(), b = ry.array() - ry.mean();
  const double den = std::sqrt((a * a).sum() * (b * b).sum());
  return den > 0 ? (a * b).sum() / den : 0;
}

std::string EstimatorMap::map_file() const {
  return std::string(method_name(method)) + ".ply";
}

EstimatorsResult run_estimators_experiment(const ExperimentInput& in,
                                           const EstimatorsOptions& options,
                                           const ExperimentHooks& hooks) {
  const auto t_start = std::chrono::steady_clock::now();
  EstimatorsResult result;
  result.options = options;
  result.path = in.path;
  result.name = in.name;
  result.vertices = in.report.vertices;
  const auto& methods = all_methods();
  for (size_t k = 0; k < methods.size(); ++k) {
    EstimatorMap e;
    e.method = methods[k];
    progress(hooks, "estimators: " + std::string(method_name(e.method)),
             static_cast<double>(k) / static_cast<double>(methods.size()));
    const auto t0 = std::chrono::steady_clock::now();
    e.values = estimate(in, e.method, options.estimators, hooks, in.path);
    e.seconds = seconds_since(t0);
    const auto x = span_of(e.values);
    const Summary s = summarize(x);
    e.min = s.min;
    e.max = s.max;
    e.zero_fraction = s.zero_fraction;
    e.median = s.median;
    e.p90 = s.p90;
    e.p99 = s.p99;
    if (k > 0)
      e.spearman_with_lavoue2009 = spearman_correlation(span_of(result.estimators[0].values), x);
    result.estimators.push_back(std::move(e));
  }
  result.seconds = seconds_since(t_start);
  return result;
}

Report estimators_report(const EstimatorsResult& result) {
  const RoughnessOptions& ro = result.options.estimators.lavoue2009;
  Report files;
  std::stringstream md;
  md << "# Estimators (Lavoue 2009, Fig. 10) on " << result.name << " (" << result.vertices
     << " vertices)\n\nlavoue2009 at eps = " << fmt(ro.scale) << " L, curvature radius rule "
     << std::string(roughness_radius_rule_name(ro.radius_rule))
     << ". Maps: one PLY per estimator (property `roughness`, viridis clamped to the "
        "1st-99th percentiles).\n\n"
     << markdown_header({"estimator", "min", "median", "p90", "p99", "max", "zero fraction",
                         "time (s)", "map"});
  Json est_json;
  for (const EstimatorMap& e : result.estimators) {
    const std::string method(method_name(e.method));
    const auto x = span_of(e.values);
    files.push_back({method + "_hist.svg",
                     histogram_svg(result.name + ": " + method, {{method, {x.begin(), x.end()}}})});
    md << markdown_row({method, fmt(e.min), fmt(e.median), fmt(e.p90), fmt(e.p99), fmt(e.max),
                        fixed(e.zero_fraction, 3), fixed(e.seconds, 2), e.map_file()});
    est_json.add(method, Json()
                             .add("map", e.map_file())
                             .add("min", e.min)
                             .add("median", e.median)
                             .add("p90", e.p90)
                             .add("p99", e.p99)
                             .add("max", e.max)
                             .add("zero_fraction", e.zero_fraction)
                             .add("seconds", e.seconds));
  }
  md << "\nSpearman rank correlation with lavoue2009:\n\n"
     << markdown_header({"estimator", "rho_s"});
  Json corr_json;
  for (size_t k = 1; k < result.estimators.size(); ++k) {
    const EstimatorMap& e = result.estimators[k];
    const std::string method(method_name(e.method));
    md << markdown_row({method, fixed(e.spearman_with_lavoue2009, 3)});
    corr_json.add(method, e.spearman_with_lavoue2009);
  }
  md << "\n";
  for (const EstimatorMap& e : result.estimators)
    md << "![" << method_name(e.method) << "](" << method_name(e.method) << "_hist.svg)\n";
  Json j;
  j.add("experiment", std::string("estimators"))
      .add("mesh", result.path)
      .add("vertices", result.vertices)
      .add("scale", ro.scale)
      .add("estimators", est_json)
      .add("spearman_with_lavoue2009", corr_json);
  return make_report(md.str(), j, result.seconds, std::move(files));
}

}  // namespace asperity::experiments
