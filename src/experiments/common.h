#pragma once
// Private helpers of the experiment implementations.

#include <Eigen/Core>
#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/experiments/report.h"
#include "asperity/metrics/estimators.h"
#include "experiments/format.h"

namespace asperity::experiments {

inline void progress(const ExperimentHooks& hooks, const std::string& stage, double fraction) {
  if (hooks.progress) hooks.progress(stage, fraction);
}

// The fields every per-mesh result starts with: path, name, vertex and face counts, L.
template <class MeshResult>
MeshResult describe(const ExperimentInput& in) {
  MeshResult out;
  out.path = in.path;
  out.name = in.name;
  out.vertices = in.report.vertices;
  out.faces = in.report.faces;
  out.bbox_side = in.report.bbox.max_side();
  return out;
}

// Values of one estimator on `mesh` (prepared once for all the estimators): lavoue2009 through
// compute_roughness (its map goes to hooks.roughness as `what`, and its radius and
// windows_below_ring flag to `info` when given), the rivals through estimate_roughness.
inline Eigen::VectorXd estimate(const PreparedMesh& mesh, RoughnessMethod method,
                                const EstimatorOptions& options, const ExperimentHooks& hooks,
                                const std::string& what, Roughness* info = nullptr) {
  if (method != RoughnessMethod::Lavoue2009) return estimate_roughness(mesh, method, options);
  Roughness r = compute_roughness(mesh, options.lavoue2009);
  if (hooks.roughness) hooks.roughness(what, r);
  if (info) {
    info->curvature_radius = r.curvature_radius;
    info->windows_below_ring = r.windows_below_ring;
  }
  return std::move(r.roughness);
}

}  // namespace asperity::experiments
