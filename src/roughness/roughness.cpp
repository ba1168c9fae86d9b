#include "asperity/roughness/roughness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"
#include "core/spatial_order.h"
#include "roughness/curvature_order.h"
#include "roughness/proxy.h"
#include "roughness/shared_window.h"

namespace asperity {
namespace {

using Clock = std::chrono::steady_clock;

// kav(v): mean of k_max over W_r(v) built on positions P (eq. 3 with eq. 2 edge values).
Eigen::VectorXd window_average(const Positions& P, const Adjacency& adj,
                               const Eigen::VectorXd& kmax, double r, detail::Threads threads,
                               bool shared, detail::GroupMask mask) {
  const std::span<const double> values = span_of(kmax);
  return detail::window_means(P, adj, values, r, threads, shared, mask);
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

const char* roughness_path_name(RoughnessPath path) {
  return name_of(path).data();  // the names are literals: NUL-terminated
}

std::span<const std::pair<std::string_view, RoughnessRadiusRule>> roughness_radius_rule_names() {
  static constexpr std::pair<std::string_view, RoughnessRadiusRule> names[] = {
      {"scale", RoughnessRadiusRule::HalfScale},
      {"auto", RoughnessRadiusRule::AtLeastMeanEdge},
      {"fixed", RoughnessRadiusRule::Fixed}};
  return names;
}

std::string_view roughness_radius_rule_name(RoughnessRadiusRule rule) {
  return name_of(rule);
}

RoughnessRadiusRule resolve_radius_rule(std::optional<RoughnessRadiusRule> rule,
                                        bool radius_given) {
  if (!rule) return radius_given ? RoughnessRadiusRule::Fixed : RoughnessRadiusRule::HalfScale;
  if (*rule == RoughnessRadiusRule::HalfScale && radius_given)
    throw InvalidInput(
        "a curvature radius does not apply to the radius rule 'scale' (rho = eps/2); use the "
        "rule 'fixed' or 'auto'");
  return *rule;
}

std::span<const std::pair<std::string_view, RoughnessPath>> roughness_path_names() {
  static constexpr std::pair<std::string_view, RoughnessPath> names[] = {
      {"exact", RoughnessPath::Exact}, {"proxy", RoughnessPath::Proxy}};
  return names;
}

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

ScaleSuggestion suggest_scale(const PreparedMesh& p) {
  // The edges summed in the order suggest_scale(mesh) sums them: input numbering.
  const BoundingBox& box = p.report.bbox;
  ScaleSuggestion s = suggest_scale(unit_box_positions(p.mesh.V, box), input_order_adjacency(p));
  s.mean_edge_absolute = s.mean_edge * box.max_side();
  return s;
}

namespace {

// What every scale of a mesh shares: the mesh scaled to L = 1 (centred) with its vertices in
// spatial order for cache-friendly windows, its adjacency (a PreparedMesh's, or built here
// for a plain mesh), the scale suggestion, and the k_max fields of the original mesh computed
// so far (one per curvature radius rho).
struct Prepared {
  std::vector<int32_t> own_order;  // a plain mesh's order and adjacency (else the caller's)
  Adjacency own_adjacency;
  std::span<const int32_t> order;  // order[i] = the input vertex at position i
  const Adjacency* adjacency = nullptr;
  TriMesh unit;
  ScaleSuggestion suggestion;
  double bbox_side = 0;                                   // L of the input, its units
  std::optional<double> unit_side;                        // L of `unit` (HalfScale's rho)
  std::vector<std::pair<double, Eigen::VectorXd>> k_max;  // (rho, k_max), in spatial order
};

void prepare_common(Prepared& p, const TriMesh& mesh, const BoundingBox& box) {
  p.bbox_side = box.max_side();
  p.unit = detail::unit_mesh_in_order(mesh, box, p.order);
}

// The spatial order and adjacency derived here, from a plain mesh, as prepare_mesh() derives
// them (the same bits).
void prepare(Prepared& p, const TriMesh& mesh) {
  const BoundingBox box = bounding_box(mesh);
  p.own_order = detail::spatial_order(mesh.V, box);
  p.order = p.own_order;
  p.adjacency = &p.own_adjacency;
  prepare_common(p, mesh, box);
  p.own_adjacency = build_adjacency(p.unit);
  // The curvature's vertex normals can come from the edges' faces instead, with the same bits
  // unless an edge has more than two faces: 28 bytes per vertex less at the memory peak.
  if (!p.own_adjacency.has_non_manifold_edges()) p.own_adjacency.drop_vertex_faces();
  p.suggestion = suggest_scale(p.unit.V, p.own_adjacency);
}

void prepare(Prepared& p, const PreparedMesh& mesh) {
  p.order = mesh.order;
  p.adjacency = &mesh.adjacency;
  prepare_common(p, mesh.mesh, mesh.report.bbox);
  p.suggestion = suggest_scale(p.unit.V, mesh.adjacency);
}

// The map at one eps. `last`: no other scale follows, so the unsmoothed positions may be
// dropped as soon as they are no longer needed (a peak-memory saving of 24 B/vertex).
// `displacement`: when given, receives |p_s - p| of every vertex (spatial order here).
// `group_depth`: a tile's stages (detail::GroupMask), by group of the spatial order; the
// stages are numbered from the outputs: 0 the kav windows, 1 the curvatures, 2 to n + 1 the
// n smoothing passes, the last first.
Roughness roughness_at(Prepared& p, double eps, const RoughnessOptions& o, bool last,
                       std::vector<double>* displacement = nullptr,
                       std::span<const uint8_t> group_depth = {}) {
  const detail::GroupMask windows_mask{group_depth, 0}, curvature_mask{group_depth, 1};
  const detail::Threads threads{o.threads};
  const auto t_start = Clock::now();
  auto report = [&](const char* stage, double f) {
    if (o.progress) o.progress(stage, f);
  };
  TriMesh& unit = p.unit;
  const Adjacency& adjacency = *p.adjacency;

  Roughness r;
  r.mean_edge = p.suggestion.mean_edge;
  r.suggested_scale = p.suggestion.scale;
  r.scale_auto = o.auto_scale;
  r.scale = eps;
  r.bbox_side = p.bbox_side;
  // What the map was computed with, so that it describes itself (its JSON, a run record).
  r.options = o;
  r.options.scale = eps;
  r.options.progress = nullptr;
  // rho in the units of `unit` (L = 1): the rule resolved once, used on both meshes.
  CurvatureOptions copt{
      .radius = o.curvature_radius, .directions = false, .k_min = false, .threads = o.threads};
  switch (o.radius_rule) {
    case RoughnessRadiusRule::HalfScale:  // rho tied to eps (docs/experiments.md §2)
      // Given in the unit mesh's units (the product curvature_radius() forms for a Fixed
      // fraction, so the same bits): eps / 2 may be below kMinCurvatureRadius.
      if (!p.unit_side) p.unit_side = bounding_box(unit).max_side();  // once for every scale
      copt.radius_absolute = eps / 2 * *p.unit_side;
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

  // k_max of the original mesh depends on rho only: an earlier scale's is reused.
  auto t0 = Clock::now();
  report("curvature", 0.0);
  const auto known = std::find_if(p.k_max.begin(), p.k_max.end(),
                                  [&](const auto& c) { return c.first == copt.radius_absolute; });
  if (known != p.k_max.end()) {
    r.k_max = known->second;
  } else {
    r.k_max =
        detail::compute_curvature_in_order(unit, adjacency, copt, {}, 0, curvature_mask).k_max;
    if (!last) p.k_max.emplace_back(copt.radius_absolute, r.k_max);
  }
  r.timings.curvature += seconds_since(t0);

  // The proxy path (opt-in) fills the kav fields itself, or declines (mesh not fine enough).
  if (o.path != RoughnessPath::Proxy ||
      !detail::proxy_roughness(unit, adjacency, copt, eps, o, r)) {
    t0 = Clock::now();
    report("smoothing", 0.15);
    SmoothingOptions sopt = o.smoothing;
    sopt.scale = eps;
    sopt.scale_absolute = 0;
    sopt.threads = o.threads;
    sopt.shared_windows = o.shared_windows;
    if (o.progress) sopt.progress = [&](double f) { report("smoothing", 0.15 + 0.45 * f); };
    SmoothingResult smoothed = detail::smooth_groups(unit, adjacency, sopt, group_depth);
    r.timings.smoothing = seconds_since(t0);
    r.flipped_faces_fraction = smoothed.flipped_faces_fraction;
    r.max_displacement = smoothed.max_displacement;
    if (displacement) {
      displacement->resize(static_cast<size_t>(unit.V.rows()));
      for (Eigen::Index i = 0; i < unit.V.rows(); ++i)
        (*displacement)[p.order[i]] = (smoothed.V.row(i) - unit.V.row(i)).norm();
    }

    t0 = Clock::now();
    report("windows", 0.6);
    r.kav = window_average(unit.V, adjacency, r.k_max, 2 * eps, threads, o.shared_windows,
                           windows_mask);
    r.timings.windows += seconds_since(t0);

    unit.V.swap(smoothed.V);                 // from here on `unit` is the smoothed mesh
    if (last) Positions().swap(smoothed.V);  // memory: the unsmoothed positions are not needed
    t0 = Clock::now();
    report("curvature (smoothed)", 0.75);
    r.k_max_smoothed =
        detail::compute_curvature_in_order(unit, adjacency, copt, {}, 0, curvature_mask).k_max;
    r.timings.curvature += seconds_since(t0);

    t0 = Clock::now();
    report("windows (smoothed)", 0.85);
    r.kav_smoothed = window_average(unit.V, adjacency, r.k_max_smoothed, 2 * eps, threads,
                                    o.shared_windows, windows_mask);
    r.timings.windows += seconds_since(t0);
    if (!last) unit.V.swap(smoothed.V);  // the original positions back for the next scale
  }

  r.roughness = (r.kav - r.kav_smoothed).cwiseMax(0.0);
  for (Eigen::VectorXd* field :
       {&r.roughness, &r.k_max, &r.kav, &r.k_max_smoothed, &r.kav_smoothed}) {
    Eigen::VectorXd original(field->size());
    for (Eigen::Index i = 0; i < field->size(); ++i) original[p.order[i]] = (*field)[i];
    field->swap(original);
  }
  report("done", 1.0);
  r.timings.total = seconds_since(t_start);
  return r;
}

}  // namespace

void validate_scale(double scale) {
  if (!(scale >= kMinScale && scale <= kMaxScale))
    throw InvalidInput("roughness: scale must be in [" + detail::format_number(kMinScale) + ", " +
                       detail::format_number(kMaxScale) + "] (a fraction of L), got " +
                       detail::format_number(scale));
}

void validate(const RoughnessOptions& o) {
  // The ranges and names of the field table (roughness/option_fields.h), each where it
  // applies: the scale unless auto, the influence of feature smoothing, the proxy's of the
  // proxy path; the curvature radius for every rule (as the CLI checks it).
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
    if ((f.name == "scale" && o.auto_scale) ||
        (f.name == "influence" && o.smoothing.variant != SmoothingVariant::FeaturePreserving) ||
        (f.name.starts_with("proxy_") && o.path != RoughnessPath::Proxy))
      continue;
    f.check(o, "roughness");
  }
  validate_passes(o.smoothing, "roughness: smoothing");  // |mu| > lambda and the threads
  validate_threads(o.threads, "roughness");
}

namespace {

template <class Mesh>
Roughness one_scale(const Mesh& mesh, const RoughnessOptions& o, std::vector<double>* displacement,
                    std::span<const uint8_t> depth = {}) {
  validate(o);
  const auto t_start = Clock::now();
  Prepared p;
  prepare(p, mesh);
  // A tile's depths by vertex, as the smallest of each group of the spatial order.
  std::vector<uint8_t> group_depth;
  if (!depth.empty()) {
    constexpr size_t kLanes = detail::SharedWindowBuilder::kMaxLanes;
    if (depth.size() != p.order.size())
      throw InvalidInput("roughness: one depth per vertex is needed");
    group_depth.assign((p.order.size() + kLanes - 1) / kLanes, UINT8_MAX);
    for (size_t i = 0; i < p.order.size(); ++i) {
      uint8_t& d = group_depth[i / kLanes];
      d = std::min(d, depth[static_cast<size_t>(p.order[i])]);
    }
  }
  Roughness r = roughness_at(p, o.auto_scale ? p.suggestion.scale : o.scale, o, true, displacement,
                             group_depth);
  r.timings.total = seconds_since(t_start);
  return r;
}

template <class Mesh>
std::vector<Roughness> several_scales(const Mesh& mesh, const RoughnessOptions& o,
                                      std::span<const double> scales) {
  if (o.auto_scale) throw InvalidInput("roughness: auto_scale with a list of scales");
  if (scales.empty()) throw InvalidInput("roughness: no scale");
  for (const double e : scales) validate_scale(e);
  validate(o);
  auto t0 = Clock::now();
  Prepared p;
  prepare(p, mesh);
  std::vector<Roughness> maps;
  for (size_t k = 0; k < scales.size(); ++k) {
    maps.push_back(roughness_at(p, scales[k], o, k + 1 == scales.size()));
    // The shared preparation is part of the first map's time, as in a single-scale run.
    maps.back().timings.total = seconds_since(t0);
    t0 = Clock::now();
  }
  return maps;
}

}  // namespace

Roughness compute_roughness(const TriMesh& mesh, const RoughnessOptions& o) {
  return one_scale(mesh, o, nullptr);
}

Roughness compute_roughness(const PreparedMesh& mesh, const RoughnessOptions& o) {
  return one_scale(mesh, o, nullptr);
}

Roughness compute_roughness_with_displacement(const TriMesh& mesh, const RoughnessOptions& o,
                                              std::vector<double>* displacement,
                                              std::span<const uint8_t> depth) {
  return one_scale(mesh, o, displacement, depth);
}

std::vector<Roughness> compute_roughness(const TriMesh& mesh, const RoughnessOptions& o,
                                         std::span<const double> scales) {
  return several_scales(mesh, o, scales);
}

std::vector<Roughness> compute_roughness(const PreparedMesh& mesh, const RoughnessOptions& o,
                                         std::span<const double> scales) {
  return several_scales(mesh, o, scales);
}

}  // namespace asperity
