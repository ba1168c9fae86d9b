#include "asperity/roughness/roughness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"
#include "core/spatial_order.h"
#include "roughness/shared_window.h"

namespace asperity {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// kav(v): mean of k_max over W_r(v) built on positions P (eq. 3 with eq. 2 edge values).
Eigen::VectorXd window_average(const Positions& P, const Adjacency& adj,
                               const Eigen::VectorXd& kmax, double r, detail::Threads threads,
                               bool shared) {
  const std::span<const double> values(kmax.data(), static_cast<size_t>(kmax.size()));
  return detail::window_means(P, adj, values, r, threads, shared);
}

/// x > 0 rounded up to 3 significant digits: the smallest number of the form d.dd e n that
/// is >= x, read from its decimal text (so that printing it with %.3g gives it back).
double round_up_3_digits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", x);  // d.dde[+-]n, to nearest
  const double nearest = std::strtod(buf, nullptr);
  if (nearest >= x) return nearest;
  int digits = (buf[0] - '0') * 100 + (buf[2] - '0') * 10 + (buf[3] - '0') + 1;
  int exponent = std::atoi(buf + 5);
  if (digits == 1000) {
    digits = 100;
    ++exponent;
  }
  std::snprintf(buf, sizeof buf, "%d.%02de%d", digits / 100, digits % 100, exponent);
  return std::strtod(buf, nullptr);
}

}  // namespace

ScaleSuggestion suggest_scale(const Positions& P, const Adjacency& adjacency) {
  ScaleSuggestion s;
  s.mean_edge = mean_edge_length(P, adjacency);
  // Longest incident edge of each vertex that has one.
  std::vector<double> longest(static_cast<size_t>(P.rows()), -1.0);
  for (int32_t e = 0; e < adjacency.num_edges(); ++e) {
    const auto [a, b] = adjacency.edge_vertices[e];
    const double len = (P.row(a) - P.row(b)).norm();
    longest[static_cast<size_t>(a)] = std::max(longest[static_cast<size_t>(a)], len);
    longest[static_cast<size_t>(b)] = std::max(longest[static_cast<size_t>(b)], len);
  }
  std::erase_if(longest, [](double x) { return x < 0; });
  if (longest.empty()) return s;
  // The 95th percentile (nearest rank, a value of the data, so no interpolation rounding).
  const auto k = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(longest.size()))) - 1;
  std::nth_element(longest.begin(), longest.begin() + static_cast<std::ptrdiff_t>(k),
                   longest.end());
  s.ring_radius = longest[k];
  s.scale = std::clamp(s.ring_radius > 0 ? round_up_3_digits(s.ring_radius) : 0.01, 1e-6, 0.25);
  return s;
}

ScaleSuggestion suggest_scale(const TriMesh& mesh) {
  const BoundingBox box = bounding_box(mesh);
  TriMesh unit;
  unit.V = unit_box_positions(mesh.V, box);
  unit.F = mesh.F;
  ScaleSuggestion s = suggest_scale(unit.V, build_adjacency(unit));
  s.mean_edge_absolute = s.mean_edge * box.max_side();
  return s;
}

Roughness compute_roughness(const TriMesh& mesh, const RoughnessOptions& o) {
  if (!o.auto_scale && !(o.scale > 0 && o.scale <= 0.25))
    throw InvalidInput("roughness: scale must be in (0, 0.25] (a fraction of L), got " +
                       std::to_string(o.scale));
  if (o.threads < 0) throw InvalidInput("roughness: threads must be >= 0 (0: the process setting)");
  const detail::Threads threads{o.threads};
  const auto t_start = Clock::now();
  auto report = [&](const char* stage, double f) {
    if (o.progress) o.progress(stage, f);
  };

  // Work on the mesh scaled to L = 1 (centred), so every length below is a fraction of L,
  // with its vertices in spatial order for cache-friendly windows (results are mapped back).
  const BoundingBox box = bounding_box(mesh);
  const std::vector<int32_t> order = detail::spatial_order(mesh.V, box);
  std::vector<int32_t> rank(order.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int32_t>(i);
  TriMesh unit;
  unit.V = unit_box_positions(mesh.V, box, order);
  unit.F.resize(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) unit.F(f, k) = rank[mesh.F(f, k)];
  std::vector<int32_t>().swap(rank);  // memory: nothing below needs it
  const Adjacency adjacency = build_adjacency(unit);

  Roughness r;
  const ScaleSuggestion suggestion = suggest_scale(unit.V, adjacency);
  r.mean_edge = suggestion.mean_edge;
  r.suggested_scale = suggestion.scale;
  r.scale_auto = o.auto_scale;
  r.scale = o.auto_scale ? suggestion.scale : o.scale;
  const double eps = r.scale;
  // rho in the units of `unit` (L = 1): the rule resolved once, used on both meshes.
  CurvatureOptions copt{
      .radius = o.curvature_radius, .directions = false, .k_min = false, .threads = o.threads};
  switch (o.radius_rule) {
    case RoughnessRadiusRule::HalfScale:  // rho tied to eps (docs/experiments.md §2)
      copt.radius = eps / 2;
      copt.rule = RadiusRule::Fixed;
      r.windows_below_ring = r.mean_edge > 2 * eps;
      break;
    case RoughnessRadiusRule::AtLeastMeanEdge:
      copt.rule = RadiusRule::AtLeastMeanEdge;
      break;
    case RoughnessRadiusRule::Fixed:
      copt.rule = RadiusRule::Fixed;
      break;
  }
  copt.radius_absolute = curvature_radius(unit, adjacency, copt);
  r.curvature_radius = copt.radius_absolute;

  auto t0 = Clock::now();
  report("curvature", 0.0);
  r.k_max = compute_curvature(unit, adjacency, copt).k_max;
  r.timings.curvature += seconds_since(t0);

  t0 = Clock::now();
  report("smoothing", 0.15);
  SmoothingOptions sopt = o.smoothing;
  sopt.scale = eps;
  sopt.scale_absolute = 0;
  sopt.threads = o.threads;
  sopt.shared_windows = o.shared_windows;
  if (o.progress) sopt.progress = [&](double f) { report("smoothing", 0.15 + 0.45 * f); };
  SmoothingResult smoothed = smooth_adaptive(unit, adjacency, sopt);
  r.timings.smoothing = seconds_since(t0);
  r.flipped_faces_fraction = smoothed.flipped_faces_fraction;
  r.max_displacement = smoothed.max_displacement;

  t0 = Clock::now();
  report("windows", 0.6);
  r.kav = window_average(unit.V, adjacency, r.k_max, 2 * eps, threads, o.shared_windows);
  r.timings.windows += seconds_since(t0);

  unit.V.swap(smoothed.V);       // from here on `unit` is the smoothed mesh
  Positions().swap(smoothed.V);  // memory: the unsmoothed positions are no longer needed
  t0 = Clock::now();
  report("curvature (smoothed)", 0.75);
  r.k_max_smoothed = compute_curvature(unit, adjacency, copt).k_max;
  r.timings.curvature += seconds_since(t0);

  t0 = Clock::now();
  report("windows (smoothed)", 0.85);
  r.kav_smoothed =
      window_average(unit.V, adjacency, r.k_max_smoothed, 2 * eps, threads, o.shared_windows);
  r.timings.windows += seconds_since(t0);

  r.roughness = (r.kav - r.kav_smoothed).cwiseMax(0.0);
  for (Eigen::VectorXd* field :
       {&r.roughness, &r.k_max, &r.kav, &r.k_max_smoothed, &r.kav_smoothed}) {
    Eigen::VectorXd original(field->size());
    for (Eigen::Index i = 0; i < field->size(); ++i) original[order[i]] = (*field)[i];
    field->swap(original);
  }
  report("done", 1.0);
  r.timings.total = seconds_since(t_start);
  return r;
}

}  // namespace asperity
