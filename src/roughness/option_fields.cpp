// The field tables of RoughnessOptions and CurvatureOptions (roughness/option_fields.h).

#include "asperity/roughness/option_fields.h"

#include <algorithm>

#include "asperity/core/errors.h"

namespace asperity {

std::span<const std::pair<std::string_view, RadiusRule>> enum_names(RadiusRule) {
  static constexpr std::pair<std::string_view, RadiusRule> names[] = {
      {"auto", RadiusRule::AtLeastMeanEdge}, {"fixed", RadiusRule::Fixed}};
  return names;
}

std::span<const Field<RoughnessOptions>> option_fields(std::type_identity<RoughnessOptions>) {
  using O = RoughnessOptions;
  using S = SmoothingOptions;
  using P = ProxyOptions;
  // In the order of the JSON "parameters" block and of the batch fingerprint (a new order
  // would change every resume record's fingerprint).
  static const Field<O> table[] = {
      field<O, &O::scale>(
          {"scale", "--scale", "E|auto", "L", kMinScale, kMaxScale,
           "scale eps, fraction of L: smoothing window eps, kav window 2 eps; auto: the smallest "
           "eps whose windows span the 1-ring of 95 % of the vertices (asperity info prints it)"}),
      field<O, &O::auto_scale>({"auto_scale", "", "", "", 0, 0,
                                "eps chosen by the mesh (set by scale 'auto', not on its own)"}),
      field<O, &O::radius_rule>(
          {"radius_rule", "--radius-rule", "RULE", "", 0, 0,
           "curvature ball radius rho: scale: eps/2; auto: max(R, mean edge length), the "
           "paper's rule; fixed: exactly R"}),
      field<O, &O::curvature_radius>(
          {"curvature_radius", "--curvature-radius", "R", "L", kMinCurvatureRadius, 1,
           "R for auto and fixed, fraction of L; alone it means --radius-rule fixed"}),
      keyed("smoothing.variant",
            field<O, &O::smoothing, &S::variant>(
                {"smoothing", "--smoothing", "VARIANT", "", 0, 0,
                 "robust: edge points weighted by curve length, full 3-D step; literal: eqs. 4-5 "
                 "of the paper as written; feature: robust estimation on each edge point's "
                 "tangent plane (Jones et al. 2003), keeps sharp edges but also much real "
                 "roughness (docs/algorithms.md §3.4b)"})),
      keyed("smoothing.iterations",
            field<O, &O::smoothing, &S::iterations>({"iterations", "--iterations", "N", "", 0, 1000,
                                                     "Taubin (lambda, mu) iterations"})),
      keyed("smoothing.lambda",
            field<O, &O::smoothing, &S::lambda>(
                {"lambda", "--lambda", "X", "", 0, 1, "Taubin shrinking factor", true, true})),
      keyed("smoothing.mu", field<O, &O::smoothing, &S::mu>(
                                {"mu", "--mu", "X", "", -1, 0,
                                 "Taubin inflating factor, |mu| > lambda", true, true})),
      keyed("smoothing.influence",
            field<O, &O::smoothing, &S::influence>(
                {"influence", "--influence", "X", "eps", 0, 10,
                 "feature smoothing only: influence width sigma, fraction of eps", true, false})),
      keyed("smoothing.fix_boundary", field<O, &O::smoothing, &S::fix_boundary>(
                                          {"fix_boundary", "--fix-boundary", "", "", 0, 0,
                                           "keep boundary vertices in place while smoothing"})),
      field<O, &O::shared_windows>({"shared_windows", "", "", "", 0, 0,
                                    "shared window traversals (same windows, other sum order)"}),
      field<O, &O::path>(
          {"path", "--path", "PATH", "", 0, 0,
           "exact: the definition at every vertex; proxy: for meshes much finer than eps, kav "
           "and the smoothing on a simplified proxy, interpolated to every vertex (faster, "
           "approximate: docs/algorithms.md §8); runs exact when the mesh is not "
           "--proxy-min-reduction "
           "times finer than the proxy (the JSON's \"path\")"}),
      keyed("proxy.edge",
            field<O, &O::proxy, &P::edge>({"proxy_edge", "--proxy-edge", "X", "eps", 0.1, 1,
                                           "proxy edge length, fraction of eps"})),
      keyed("proxy.min_reduction",
            field<O, &O::proxy, &P::min_reduction>(
                {"proxy_min_reduction", "--proxy-min-reduction", "X", "", 1, 1e6,
                 "proxy path: run exact when the mesh has fewer than X times the proxy's "
                 "vertices"})),
      keyed("proxy.detail",
            field<O, &O::proxy, &P::detail>({"proxy_detail", "", "", "", 0, 0,
                                             "proxy path: the smoothed side at full resolution"})),
      keyed("proxy.centroids", field<O, &O::proxy, &P::centroids>(
                                   {"proxy_centroids", "", "", "", 0, 0,
                                    "proxy path: proxy vertices at their cells' centroids"})),
  };
  return table;
}

namespace {

// Every member of RoughnessOptions, SmoothingOptions and ProxyOptions is a field of the table
// above or named here as one that cannot change a map: a member added to a struct stops this
// from compiling until it is placed (the JSON "parameters" and the batch fingerprint come from
// the table, so an option left out would be a resume that trusts a stale map).
[[maybe_unused]] void every_member_is_placed(RoughnessOptions& o) {
  [[maybe_unused]] auto& [scale, auto_scale, radius_rule, curvature_radius, smoothing, progress,
                          threads, shared_windows, path, proxy] = o;
  // eps, the threads and the traversal of the smoothing come from RoughnessOptions
  // (compute_roughness sets them); progress and threads cannot change a map.
  [[maybe_unused]] auto& [s_scale, s_scale_absolute, iterations, lambda, mu, variant, influence,
                          fix_boundary, s_progress, s_threads, s_shared_windows] = o.smoothing;
  [[maybe_unused]] auto& [edge, min_reduction, detail, centroids] = o.proxy;
}

}  // namespace

std::span<const Field<CurvatureOptions>> option_fields(std::type_identity<CurvatureOptions>) {
  using O = CurvatureOptions;
  static const Field<O> table[] = {
      field<O, &O::radius>(
          {"radius", "--radius", "R", "L", kMinCurvatureRadius, 1, "ball radius, fraction of L"}),
      field<O, &O::radius_absolute>(
          {"radius_absolute", "--radius-absolute", "R", "input units", 0, 1e300,
           "ball radius in input units, > 0 (overrides --radius and the rule); 0: --radius"}),
      field<O, &O::rule>({"rule", "--radius-rule", "RULE", "", 0, 0,
                          "auto: at least the mean edge length; fixed: exactly the radius"}),
  };
  return table;
}

RoughnessOptions read_roughness_options(
    const FieldValue& value, const std::function<std::string(const Field<RoughnessOptions>&)>& what,
    std::span<const std::string_view> accepted) {
  RoughnessOptions o;
  std::optional<RoughnessRadiusRule> rule;
  bool radius_given = false;
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
    if (!accepted.empty() && std::find(accepted.begin(), accepted.end(), f.name) == accepted.end())
      continue;
    if (f.name == "auto_scale") continue;  // "scale" "auto" sets it
    const std::optional<std::string> text = value(f);
    if (!text) continue;
    if (f.name == "scale" && *text == "auto") {
      o.auto_scale = true;
      continue;
    }
    f.set(o, *text, what(f));
    if (f.name == "radius_rule") rule = o.radius_rule;
    if (f.name == "curvature_radius") radius_given = true;
  }
  try {
    o.radius_rule = resolve_radius_rule(rule, radius_given);
  } catch (const InvalidInput&) {  // the library's rule, in the door's own words
    const auto& f = fields_of<RoughnessOptions>();
    const auto named = [&](std::string_view n) {
      return what(*std::find_if(f.begin(), f.end(), [&](const auto& x) { return x.name == n; }));
    };
    throw InvalidInput(named("curvature_radius") + " does not apply to " + named("radius_rule") +
                       " scale (rho = eps/2); use fixed or auto");
  }
  // A proxy parameter without the proxy path would be ignored: refused, at every door.
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>())
    if (f.name.starts_with("proxy_") && o.path != RoughnessPath::Proxy && value(f))
      throw InvalidInput(what(f) + " applies only to path proxy");
  return o;
}

}  // namespace asperity
