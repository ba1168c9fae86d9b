#include "asperity/roughness/roughness.h"

#include <chrono>
#include <cmath>
#include <span>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"
#include "core/spatial_order.h"

namespace asperity {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// kav(v): mean of k_max over W_r(v) built on positions P (eq. 3 with eq. 2 edge values).
Eigen::VectorXd window_average(const Positions& P, const Adjacency& adj,
                               const Eigen::VectorXd& kmax, double r, detail::Threads threads) {
  Eigen::VectorXd out(P.rows());
  const std::span<const double> values(kmax.data(), static_cast<size_t>(kmax.size()));
  detail::parallel_for(
      threads, P.rows(), [&] { return WindowBuilder(adj); },
      [&](int64_t v, WindowBuilder& builder) {
        out[v] = window_mean(builder.build(P, static_cast<int32_t>(v), r), values);
      },
      64);
  return out;
}

}  // namespace

Roughness compute_roughness(const TriMesh& mesh, const RoughnessOptions& o) {
  if (!(o.scale > 0 && o.scale <= 0.25))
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
  const Adjacency adjacency = build_adjacency(unit);

  Roughness r;
  r.mean_edge = mean_edge_length(unit.V, adjacency);
  // rho in the units of `unit` (L = 1): the rule resolved once, used on both meshes.
  CurvatureOptions copt{.radius = o.curvature_radius, .directions = false, .threads = o.threads};
  switch (o.radius_rule) {
    case RoughnessRadiusRule::HalfScale:  // rho tied to eps (docs/experiments.md §2)
      copt.radius = o.scale / 2;
      copt.rule = RadiusRule::Fixed;
      r.windows_below_ring = r.mean_edge > 2 * o.scale;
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
  sopt.scale = o.scale;
  sopt.scale_absolute = 0;
  sopt.threads = o.threads;
  if (o.progress) sopt.progress = [&](double f) { report("smoothing", 0.15 + 0.45 * f); };
  SmoothingResult smoothed = smooth_adaptive(unit, adjacency, sopt);
  r.timings.smoothing = seconds_since(t0);
  r.flipped_faces_fraction = smoothed.flipped_faces_fraction;
  r.max_displacement = smoothed.max_displacement;

  t0 = Clock::now();
  report("windows", 0.6);
  r.kav = window_average(unit.V, adjacency, r.k_max, 2 * o.scale, threads);
  r.timings.windows += seconds_since(t0);

  unit.V.swap(smoothed.V);  // from here on `unit` is the smoothed mesh
  t0 = Clock::now();
  report("curvature (smoothed)", 0.75);
  r.k_max_smoothed = compute_curvature(unit, adjacency, copt).k_max;
  r.timings.curvature += seconds_since(t0);

  t0 = Clock::now();
  report("windows (smoothed)", 0.85);
  r.kav_smoothed = window_average(unit.V, adjacency, r.k_max_smoothed, 2 * o.scale, threads);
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
