#pragma once
/// \file option_fields.h
/// \brief Every member of RoughnessOptions that can change a map, by name, in one place: the
/// JSON "parameters" block of a result and the batch/Dask resume fingerprint are generated
/// from it, so a new option is described once and changes both.
///
/// The structured bindings below name every member of the structs, so adding a member to
/// RoughnessOptions, SmoothingOptions or ProxyOptions stops this header from compiling until
/// the member is listed here (as a field, or as one that cannot change a map).

#include <string_view>

#include "asperity/roughness/roughness.h"

namespace asperity {

/// Calls `visit(name, member)` for every option of `o` that can change a map, in a fixed
/// order; nested members are named "smoothing.lambda", "proxy.edge", ... The members are
/// double, int, bool, RoughnessRadiusRule, SmoothingVariant or RoughnessPath, passed by
/// reference (const when `o` is), so a caller may also set them. Left out: callbacks, thread
/// counts (the results do not depend on them) and what compute_roughness() overrides.
template <class Options, class Visit>
void for_each_roughness_option(Options& o, Visit&& visit) {
  auto& [scale, auto_scale, radius_rule, curvature_radius, smoothing, progress, threads,
         shared_windows, path, proxy] = o;
  (void)progress, (void)threads;  // cannot change a map
  visit(std::string_view("scale"), scale);
  visit(std::string_view("auto_scale"), auto_scale);
  visit(std::string_view("radius_rule"), radius_rule);
  visit(std::string_view("curvature_radius"), curvature_radius);
  {
    auto& [s_scale, s_scale_absolute, iterations, lambda, mu, variant, influence, fix_boundary,
           s_progress, s_threads, s_shared_windows] = smoothing;
    // eps, the threads and the traversal come from RoughnessOptions (compute_roughness).
    (void)s_scale, (void)s_scale_absolute, (void)s_progress, (void)s_threads,
        (void)s_shared_windows;
    visit(std::string_view("smoothing.variant"), variant);
    visit(std::string_view("smoothing.iterations"), iterations);
    visit(std::string_view("smoothing.lambda"), lambda);
    visit(std::string_view("smoothing.mu"), mu);
    visit(std::string_view("smoothing.influence"), influence);
    visit(std::string_view("smoothing.fix_boundary"), fix_boundary);
  }
  visit(std::string_view("shared_windows"), shared_windows);
  visit(std::string_view("path"), path);
  {
    auto& [edge, min_reduction, detail, centroids] = proxy;
    visit(std::string_view("proxy.edge"), edge);
    visit(std::string_view("proxy.min_reduction"), min_reduction);
    visit(std::string_view("proxy.detail"), detail);
    visit(std::string_view("proxy.centroids"), centroids);
  }
}

}  // namespace asperity
