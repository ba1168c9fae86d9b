#pragma once
/// \file roughness.h
/// \brief Lavoué 2009 local roughness: R(v) = max(0, kav(v) - kav(v_s)), where kav is the
/// mean of k_max over the window W_2eps (eq. 3) and v_s is v on the mesh smoothed at scale
/// eps (§3.4). Computed on the mesh translated and scaled to L = 1, so R and the curvature
/// fields are in units of 1/L and invariant under translation and uniform scaling. L is the
/// largest side of the axis-aligned bounding box, which a rotation changes: a rotated mesh
/// gets the same R only up to that change of L (and of eps = scale L); rotations that
/// permute the axes keep L.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/fields.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/smoothing.h"

namespace asperity {

/// How compute_roughness() chooses the curvature ball radius rho (lengths: fractions of L).
enum class RoughnessRadiusRule {
  /// rho = scale / 2, tied to eps so that the map does not drift with the resolution
  /// (docs/experiments.md §2). The default; deviates from the paper (docs/algorithms.md).
  HalfScale,
  /// rho = max(curvature_radius, mean edge length): the paper's rule (spec §14 item 3).
  AtLeastMeanEdge,
  /// rho = curvature_radius exactly.
  Fixed,
};

/// "scale", "auto", "fixed": the names of the CLI's --radius-rule, Python's radius_rule= and
/// the JSON, in enum order.
std::span<const std::pair<std::string_view, RoughnessRadiusRule>> roughness_radius_rule_names();
/// The name of `rule`. \throws InvalidInput for a value outside the enum.
std::string_view roughness_radius_rule_name(RoughnessRadiusRule rule);
/// The names of core/fields.h's name_of / parse.
inline auto enum_names(RoughnessRadiusRule) {
  return roughness_radius_rule_names();
}

/// The rule of a request that may leave the rule, the radius or both unsaid (every door: the
/// CLI's --radius-rule / --curvature-radius, Python's radius_rule= / curvature_radius=, batch
/// and Dask): no rule means HalfScale, unless a radius is given, which alone means Fixed (a
/// radius is only used by AtLeastMeanEdge and Fixed). \throws InvalidInput for HalfScale
/// with a radius (HalfScale ignores it: rho = eps/2).
RoughnessRadiusRule resolve_radius_rule(std::optional<RoughnessRadiusRule> rule, bool radius_given);

/// Which computation compute_roughness() runs (docs/algorithms.md §8).
enum class RoughnessPath {
  /// The definition, at every vertex: cost Θ(N (eps/h)^2). The default.
  Exact,
  /// The scale path for meshes much finer than eps (opt-in, an approximation): k_max exact at
  /// every vertex; a proxy, the mesh simplified to edge length h_p = ProxyOptions::edge * eps;
  /// kav exact (W_2eps on the mesh) only at the proxy's vertices; the Taubin passes on the
  /// proxy, and the smoothed mesh rebuilt at full resolution from the proxy's moves
  /// (ProxyOptions::detail); k_max_s on it at every vertex and kav_s at the proxy's vertices;
  /// both kav fields interpolated to every vertex (barycentric, on the proxy). Cost: two
  /// curvature passes Θ(N (rho/h)^2) plus Θ(N log N) plus windows at the proxy's vertices
  /// only. Falls back to Exact when the mesh has fewer than ProxyOptions::min_reduction times
  /// the proxy's target vertex count (Roughness::path says which ran). Measured deviation
  /// and speed: docs/benchmarks.md, "The proxy scale path".
  Proxy,
};

/// "exact", "proxy": the names of the JSON and of the CLI's --path.
const char* roughness_path_name(RoughnessPath path);
/// The (name, path) pairs, for parsing those names.
std::span<const std::pair<std::string_view, RoughnessPath>> roughness_path_names();
inline auto enum_names(RoughnessPath) {
  return roughness_path_names();
}

/// Parameters of RoughnessPath::Proxy.
struct ProxyOptions {
  /// Target edge length h_p of the proxy as a fraction of eps: the simplifier's target vertex
  /// count is area / (sqrt(3)/2 h_p^2) (an equilateral triangulation of the surface). Default
  /// 0.4; range [0.1, 1]. Smaller is closer to the exact map and slower.
  double edge = 0.4;
  /// Run Exact instead when #V < min_reduction times the proxy's target vertex count, i.e.
  /// when the mesh is not much finer than the proxy would be. Default 4; range [1, 1e6]
  /// (1 keeps the proxy whenever it has fewer vertices than the mesh).
  double min_reduction = 4;
  /// The smoothed side at full resolution (default true): every vertex's smoothed position is
  /// the smoothed proxy interpolated at it plus its detail above the unsmoothed proxy times
  /// prod (1 - gamma) over the passes (what the Taubin passes leave of detail much finer than
  /// eps, 0.090 for the defaults); k_max_s is computed on that mesh and kav_s at the proxy's
  /// vertices. False: k_max_s and kav_s on the smoothed proxy itself (faster, but biased:
  /// docs/algorithms.md §8).
  bool detail = true;
  /// Move each proxy vertex to the centroid of its cell (the mesh vertices nearest to it
  /// along the edges) before smoothing it. Default true.
  bool centroids = true;
};

/// The range of eps, fractions of L (the CLI's --scale, the Python module's scale=, batch's
/// scales): below 1e-6 L the windows hold nothing but rounding and the maps turn to NaN.
inline constexpr double kMinScale = 1e-6, kMaxScale = 0.25;

struct RoughnessOptions {
  /// Scale eps as a fraction of L (largest bounding-box side): the smoothing window radius;
  /// the kav window radius is 2 eps. Default 0.01 (the paper's 1 %); range [kMinScale,
  /// kMaxScale].
  /// Ignored when `auto_scale`.
  double scale = 0.01;
  /// Choose eps from the mesh instead (suggest_scale(mesh).scale, the CLI's `--scale auto`):
  /// the smallest eps whose windows W_eps span the whole 1-ring of 95 % of the vertices.
  /// Default false. Roughness::scale reports the eps used.
  bool auto_scale = false;
  /// How the curvature ball radius rho follows eps and the mesh. Default HalfScale. The
  /// same absolute radius is used on the original and the smoothed mesh.
  RoughnessRadiusRule radius_rule = RoughnessRadiusRule::HalfScale;
  /// R of AtLeastMeanEdge and Fixed, fraction of L; ignored by HalfScale. Default 0.005
  /// (the paper's 0.5 %); range [kMinCurvatureRadius, 1] (checked for every rule).
  double curvature_radius = 0.005;
  /// Smoothing parameters; its scale fields are ignored (eps comes from `scale`).
  SmoothingOptions smoothing = {};
  /// Called with (stage name, fraction done in [0, 1]) between stages; may be empty.
  std::function<void(const char*, double)> progress = {};
  /// Threads of every per-vertex loop of the map (also those of `smoothing`); 0 (default) =
  /// the process setting (set_thread_count), which the preparation (spatial order, adjacency,
  /// analysis) and the readers and writers always use: every door sets it. Results do not
  /// depend on either.
  int threads = 0;
  /// Shared traversals for the smoothing and kav windows (also those of `smoothing`;
  /// SmoothingOptions::shared_windows). Default true; false runs the one-window-at-a-time
  /// builder, which gives the same windows and sums them in another order.
  bool shared_windows = true;
  /// Exact (default) or the proxy scale path for meshes much finer than eps.
  RoughnessPath path = RoughnessPath::Exact;
  /// Parameters of the proxy path; ignored by Exact.
  ProxyOptions proxy = {};
};

struct RoughnessTimings {
  double curvature = 0, smoothing = 0, windows = 0, total = 0;  ///< seconds
  /// Proxy path only: simplification, and the transfer to every vertex (seconds).
  double proxy_build = 0, proxy_transfer = 0;
};

struct Roughness {
  Eigen::VectorXd roughness;  ///< R(v) >= 0, in 1/L
  Eigen::VectorXd k_max;      ///< on the original mesh, 1/L
  Eigen::VectorXd kav;        ///< mean k_max over W_2eps on the original mesh, 1/L
  Eigen::VectorXd k_max_smoothed;
  Eigen::VectorXd kav_smoothed;  ///< same on the smoothed mesh
  double curvature_radius = 0;   ///< rho used, fraction of L
  double mean_edge = 0;          ///< mean edge length h of the mesh, fraction of L
  double scale = 0;              ///< eps used, fraction of L (options.scale unless auto)
  bool scale_auto = false;       ///< eps was chosen by suggest_scale (options.auto_scale)
  double suggested_scale = 0;    ///< suggest_scale(mesh).scale, what `--scale auto` would use
  /// True when the rule is HalfScale and h > 2 eps: the windows W_eps are smaller than one
  /// ring and rho = eps/2 < h/4 sees only the incident edges, so sharp edges may read as
  /// rough (docs/experiments.md §2). Use a larger scale or RoughnessRadiusRule::AtLeastMeanEdge.
  bool windows_below_ring = false;
  double flipped_faces_fraction = 0;  ///< smoothing fold-over (see smoothing.h)
  double max_displacement = 0;        ///< largest smoothing move, fraction of L
  /// The path that ran: Exact when asked for, or when the proxy path fell back to it.
  RoughnessPath path = RoughnessPath::Exact;
  /// Proxy path: the proxy's vertex and face counts (0 when Exact ran). On the proxy path
  /// k_max_smoothed, kav and kav_smoothed are interpolated from the proxy, and
  /// flipped_faces_fraction and max_displacement are those of the proxy's smoothing.
  int64_t proxy_vertices = 0, proxy_faces = 0;
  /// Proxy path: vertices of components that the proxy lost (too small for it); they get
  /// R = 0, kav_smoothed = kav, as a component inside the smoothing ball does on Exact.
  int64_t proxy_unreached = 0;
  RoughnessTimings timings;
  /// The options it was computed with (`progress` cleared), `scale` set to the eps used (also
  /// when `auto_scale` chose it): with `bbox_side` and the fields above, the map describes
  /// itself (roughness_json.h, the run record) and nobody passes its options back in.
  RoughnessOptions options;
  double bbox_side = 0;  ///< L, the largest side of the input's bounding box, input units
};

/// The automatic scale of a mesh and what it derives from (docs/algorithms.md §1).
struct ScaleSuggestion {
  double mean_edge = 0;           ///< h, mean length of the undirected edges, fraction of L
  double mean_edge_absolute = 0;  ///< h in the mesh's units (h times L)
  /// The 95th percentile, over the vertices with an edge, of each vertex's longest incident
  /// edge (fraction of L): W_eps holds the whole 1-ring of 95 % of the vertices from there.
  double ring_radius = 0;
  /// eps of `--scale auto`: ring_radius rounded up to 3 significant digits (so that the printed
  /// value, passed back as --scale, gives the same map), clamped to [1e-6, 0.25]; 0.01 (the
  /// default) for a mesh without edges.
  double scale = 0.01;
};

/// \pre require_valid(mesh). Linear time (one adjacency).
ScaleSuggestion suggest_scale(const TriMesh& mesh);
/// The same from positions already in the unit box (unit_box_positions) and their adjacency.
ScaleSuggestion suggest_scale(const Positions& unit_positions, const Adjacency& adjacency);
/// suggest_scale(p.mesh), bit for bit, from the prepared box and adjacency (in input order,
/// input_order_adjacency): no box or adjacency built again.
ScaleSuggestion suggest_scale(const PreparedMesh& p);

/// \throws InvalidInput "roughness: scale must be in [1e-06, 0.25] ..., got X" unless
/// kMinScale <= scale <= kMaxScale (NaN fails).
void validate_scale(double scale);

/// Every option of `options`, with the ranges the CLI and the Python module share: scale
/// (unless auto_scale) by validate_scale(), curvature_radius in [kMinCurvatureRadius, 1], the
/// smoothing passes (validate_passes(): iterations in [0, 1000], ...), threads in
/// [0, kMaxThreads], path and proxy. compute_roughness() calls it first.
/// \throws InvalidInput naming the option and the value.
void validate(const RoughnessOptions& options);

/// Computes the roughness of every vertex. Isolated vertices and components with no edge
/// point get R = 0 from the definition (no smoothing move, equal kav). Never returns NaN.
/// Internally the vertices are put in spatial order (and the adjacency built for that order)
/// so that windows stay in cache; every output is in the input's vertex order.
/// \pre require_valid(mesh). \throws InvalidInput for invalid options.
Roughness compute_roughness(const TriMesh& mesh, const RoughnessOptions& options = {});
/// The same map from a mesh prepared once (prepare_mesh()): its box, spatial order and
/// adjacency are used, not derived again. Bit-identical to the TriMesh overload.
Roughness compute_roughness(const PreparedMesh& mesh, const RoughnessOptions& options = {});

/// compute_roughness() that also gives the smoothing move |p_s - p| of every vertex (fraction
/// of L, input order) in `*displacement` when it is not null (the exact path; the tiles check
/// their halo's displacement allowance with it, tiles.h). The same map.
///
/// `depth`, for a tile (tiles.h), one per vertex when given: the first stage of the pipeline,
/// counted from the outputs (0: the kav windows, 1: the curvatures, 2 to 2 iterations + 1: the
/// smoothing passes, the last first), whose value at the vertex the tile's core reads; 0 for
/// the core, UINT8_MAX for none. A stage then computes only the traversal groups of 64 with a
/// member at most its number deep; elsewhere it leaves placeholders (a vertex unmoved, zero
/// curvatures and means). The fields are those of one run wherever depth is 0, and where the
/// depths follow the halo rule (docs/algorithms.md §10); elsewhere they are not meaningful.
Roughness compute_roughness_with_displacement(const TriMesh& mesh, const RoughnessOptions& options,
                                              std::vector<double>* displacement,
                                              std::span<const uint8_t> depth = {});

/// The maps at several scales eps (fractions of L, each by validate_scale(); `options.scale` is
/// ignored), element k bit-identical to compute_roughness() with scale = scales[k]. What does
/// not depend on eps is done once: the spatial order, the unit-box positions, the adjacency,
/// the scale suggestion, and k_max of the original mesh for every scale whose curvature
/// radius rho equals an earlier one's (RoughnessRadiusRule::Fixed and AtLeastMeanEdge give
/// one rho for all; HalfScale one per eps). Timings: the shared work counts in the first map.
/// \pre require_valid(mesh). \throws InvalidInput for an empty list, a scale out of range,
/// `auto_scale` or other invalid options.
std::vector<Roughness> compute_roughness(const TriMesh& mesh, const RoughnessOptions& options,
                                         std::span<const double> scales);
/// The same maps from a mesh prepared once (prepare_mesh()).
std::vector<Roughness> compute_roughness(const PreparedMesh& mesh, const RoughnessOptions& options,
                                         std::span<const double> scales);

}  // namespace asperity
