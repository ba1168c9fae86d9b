#pragma once
// The proxy scale path of compute_roughness (RoughnessPath::Proxy, docs/algorithms.md §8).

#include <cstdint>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/roughness.h"

namespace asperity::detail {

/// Target vertex count of the proxy of `mesh` (L = 1 units) for eps and options: the area over
/// sqrt(3)/2 h_p^2, h_p = options.edge * eps; at least 4.
double proxy_target_vertices(const TriMesh& mesh, double eps, const ProxyOptions& options);

/// Fills r.kav, r.kav_smoothed, r.k_max_smoothed, r.roughness (all in the order of `unit`),
/// the smoothing statistics and the proxy fields, from r.k_max (already computed on `unit`).
/// `unit`: the mesh in the unit box and spatial order, `adjacency` its adjacency; `copt` the
/// curvature options with the absolute rho resolved; eps the scale. Returns false, touching
/// nothing, when the mesh is not at least options.proxy.min_reduction times finer than the
/// proxy would be (the caller then runs the exact path). `unit`'s positions are swapped out
/// and back (same values on return).
bool proxy_roughness(TriMesh& unit, const Adjacency& adjacency, const CurvatureOptions& copt,
                     double eps, const RoughnessOptions& options, Roughness& r);

}  // namespace asperity::detail
