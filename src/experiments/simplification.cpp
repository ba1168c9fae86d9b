#include "asperity/experiments/simplification.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "asperity/core/stats.h"
#include "asperity/core/toolkit.h"
#include "experiments/common.h"

namespace asperity::experiments {
namespace {

// Number of vertices referenced by the index buffer.
int64_t referenced(const std::vector<unsigned>& indices, size_t vertex_count) {
  std::vector<uint8_t> used(vertex_count, 0);
  int64_t n = 0;
  for (const unsigned i : indices) n += used[i] ? 0 : (used[i] = 1);
  return n;
}

double variation_pct(double value, double first) {
  return first != 0 ? (value / first - 1.0) * 100.0 : 0.0;
}

// Statistics of each level and the variations relative to the first.
void summarise(EstimatorOverLevels& e, const std::vector<SimplificationLevel>& levels) {
  double max_first = 0, p99_first = 0;
  for (size_t l = 0; l < e.values.size(); ++l) {
    const auto& x = e.values[l].values;
    EstimatorLevel s;
    s.vertices = levels[l].vertices;
    const Summary summary = summarize(x);
    s.max = summary.max;
    s.p99 = summary.p99;
    s.zero_fraction = summary.zero_fraction;
    if (l == 0) max_first = s.max, p99_first = s.p99;
    s.max_variation_pct = variation_pct(s.max, max_first);
    s.p99_variation_pct = variation_pct(s.p99, p99_first);
    e.max_variation_pct = s.max_variation_pct;
    e.p99_variation_pct = s.p99_variation_pct;
    e.largest_abs_p99_variation_pct =
        std::max(e.largest_abs_p99_variation_pct, std::abs(s.p99_variation_pct));
    e.levels.push_back(s);
  }
}

}  // namespace

Simplified simplify_to(const TriMesh& mesh, int64_t target) {
  const size_t nv = static_cast<size_t>(mesh.V.rows());
  std::vector<float> pos(3 * nv);
  for (size_t v = 0; v < nv; ++v)
    for (int c = 0; c < 3; ++c) pos[3 * v + c] = static_cast<float>(mesh.V(v, c));
  std::vector<unsigned> in(static_cast<size_t>(mesh.F.size()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) in[3 * f + c] = static_cast<unsigned>(mesh.F(f, c));
  const int64_t used_in = referenced(in, nv);
  std::vector<unsigned> best = in, out(in.size());
  int64_t best_count = used_in;
  float best_error = 0;
  double target_indices =
      static_cast<double>(in.size()) * static_cast<double>(target) / static_cast<double>(used_in);
  int64_t previous = -1;
  for (int attempt = 0; attempt < 8 && target < used_in; ++attempt) {
    const size_t want = std::max<size_t>(3, static_cast<size_t>(target_indices / 3) * 3);
    float error = 0;
    // target_error 1 (the whole mesh extent): no error bound, the count alone decides.
    const size_t n = meshopt_simplify(out.data(), in.data(), in.size(), pos.data(), nv,
                                      3 * sizeof(float), want, 1.0f, 0, &error);
    std::vector<unsigned> result(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
    const int64_t count = referenced(result, nv);
    if (std::llabs(count - target) < std::llabs(best_count - target)) {
      best = result;
      best_count = count;
      best_error = error;
    }
    if (count == previous || std::llabs(count - target) <= std::max<int64_t>(1, target / 200))
      break;  // reached, or meshoptimizer cannot go further
    previous = count;
    if (count <= 0) break;
    target_indices *= static_cast<double>(target) / static_cast<double>(count);
  }
  // meshopt keeps the whole vertex buffer: drop the vertices no face uses any more.
  TriMesh simplified{mesh.V, Triangles(static_cast<Eigen::Index>(best.size() / 3), 3)};
  for (size_t k = 0; k < best.size(); ++k)
    simplified.F(static_cast<Eigen::Index>(k / 3), static_cast<Eigen::Index>(k % 3)) =
        static_cast<int32_t>(best[k]);
  Simplified s;
  s.requested = target;
  s.error = best_error;
  s.mesh = compact(simplified);
  return s;
}

const std::vector<RoughnessMethod>& all_methods() {
  static const std::vector<RoughnessMethod> methods = {
      RoughnessMethod::Lavoue2009, RoughnessMethod::GeometricLaplacian, RoughnessMethod::M1,
      RoughnessMethod::M2,         RoughnessMethod::CurvatureVariance,  RoughnessMethod::Fmpd};
  return methods;
}

SimplificationResult run_simplification_experiment(const std::vector<ExperimentInput>& inputs,
                                                   const SimplificationOptions& options,
                                                   const ExperimentHooks& hooks) {
  const auto t_start = std::chrono::steady_clock::now();
  SimplificationResult result;
  result.options = options;
  const bool by_fraction = !options.fractions.empty();
  const size_t n_levels = by_fraction ? options.fractions.size() : options.targets.size();
  const double n_steps = static_cast<double>(inputs.size() * n_levels);
  double step = 0;
  for (const ExperimentInput& in : inputs) {
    SimplificationMesh out;
    out.path = in.path;
    out.name = in.name;
    const int64_t nv = in.report.vertices - in.report.unreferenced_vertices;
    out.vertices = nv;
    for (const RoughnessMethod method : all_methods()) {
      out.estimators.emplace_back();
      out.estimators.back().method = method;
    }
    for (size_t l = 0; l < n_levels; ++l) {
      const int64_t target =
          by_fraction
              ? std::max<int64_t>(4, std::llround(options.fractions[l] * static_cast<double>(nv)))
              : options.targets[l];
      progress(hooks, "simplification: " + in.name + " to " + std::to_string(target) + " vertices",
               step++ / n_steps);
      const Simplified s = simplify_to(in.mesh, target);
      const PreparedMesh level_mesh = prepare_mesh(s.mesh);  // once for the six estimators
      const double L = level_mesh.L();
      const std::string label = std::to_string(s.mesh.V.rows()) + " v";
      SimplificationLevel level;
      for (EstimatorOverLevels& e : out.estimators) {
        Roughness info;
        const Eigen::VectorXd v = estimate(level_mesh, e.method, options.estimators, hooks,
                                           in.name + " at " + label, &info);
        if (e.method == RoughnessMethod::Lavoue2009) {
          level.curvature_radius = info.curvature_radius;
          level.windows_below_ring = info.windows_below_ring;
        }
        e.values.push_back({label, std::vector<double>(v.data(), v.data() + v.size())});
      }
      level.requested = target;
      level.vertices = s.mesh.V.rows();
      level.faces = s.mesh.F.rows();
      level.mean_edge = mean_face_side_length(s.mesh) / L;  // the resolution of the level
      level.simplify_error = static_cast<double>(s.error);
      out.levels.push_back(level);
    }
    for (EstimatorOverLevels& e : out.estimators) summarise(e, out.levels);
    result.meshes.push_back(std::move(out));
  }
  result.seconds = seconds_since(t_start);
  return result;
}

Report simplification_report(const SimplificationResult& result) {
  const RoughnessOptions& ro = result.options.estimators.lavoue2009;
  const std::string rule = std::string(roughness_radius_rule_name(ro.radius_rule));
  std::stringstream md;
  md << "# Simplification experiment (Lavoue 2009, Fig. 11)\n\n"
     << "Decimator: meshoptimizer " << MESHOPTIMIZER_VERSION / 1000 << "."
     << MESHOPTIMIZER_VERSION % 1000 / 10
     << " meshopt_simplify (edge collapse, quadric error, vertices kept in place), from the "
        "original mesh to each target. lavoue2009: eps = "
     << fmt(ro.scale) << " L, curvature radius rule " << rule
     << (rule == "scale"  ? " (rho = eps/2 = " + fmt(ro.scale / 2) + " L)"
         : rule == "auto" ? " (rho = max(" + fmt(ro.curvature_radius) + " L, mean edge length))"
                          : " (rho = " + fmt(ro.curvature_radius) + " L)")
     << ". Variations are relative to the first level: (x_level / x_first - 1) * 100.\n\n";
  Report files;
  Json meshes_json;
  for (const SimplificationMesh& m : result.meshes) {
    md << "## " << m.name << " (" << m.vertices << " vertices)\n\n"
       << markdown_header({"level", "requested", "vertices", "faces", "mean edge (L)",
                           "curvature radius (L)", "meshopt error"});
    Json levels_json;
    for (size_t l = 0; l < m.levels.size(); ++l) {
      const SimplificationLevel& s = m.levels[l];
      md << markdown_row({std::to_string(l), std::to_string(s.requested),
                          std::to_string(s.vertices), std::to_string(s.faces), fmt(s.mean_edge),
                          fmt(s.curvature_radius) + (s.windows_below_ring ? " (h > 2 eps)" : ""),
                          fmt(s.simplify_error, 3)});
      levels_json.add(std::to_string(l),
                      Json()
                          .add("requested", s.requested)
                          .add("vertices", s.vertices)
                          .add("faces", s.faces)
                          .add("mean_edge", s.mean_edge)
                          .add("curvature_radius", s.curvature_radius)
                          .add("windows_below_ring", static_cast<int64_t>(s.windows_below_ring))
                          .add("simplify_error", s.simplify_error));
    }
    md << "\n"
       << markdown_header({"estimator", "level", "vertices", "max", "max variation %", "p99",
                           "p99 variation %", "zero fraction"});
    std::string summary =
        "\n" + markdown_header({"estimator", "max variation first->last %",
                                "p99 variation first->last %", "largest abs. p99 variation %"});
    Json est_json;
    for (const EstimatorOverLevels& e : m.estimators) {
      const std::string method(method_name(e.method));
      Json per_level;
      for (size_t l = 0; l < e.levels.size(); ++l) {
        const EstimatorLevel& s = e.levels[l];
        md << markdown_row({method, std::to_string(l), std::to_string(s.vertices), fmt(s.max),
                            fixed(s.max_variation_pct, 1), fmt(s.p99),
                            fixed(s.p99_variation_pct, 1), fixed(s.zero_fraction, 3)});
        per_level.add(std::to_string(l), Json()
                                             .add("vertices", s.vertices)
                                             .add("max", s.max)
                                             .add("p99", s.p99)
                                             .add("max_variation_pct", s.max_variation_pct)
                                             .add("p99_variation_pct", s.p99_variation_pct)
                                             .add("zero_fraction", s.zero_fraction));
      }
      summary += markdown_row({method, fixed(e.max_variation_pct, 1), fixed(e.p99_variation_pct, 1),
                               fixed(e.largest_abs_p99_variation_pct, 1)});
      est_json.add(method,
                   Json()
                       .add("levels", per_level)
                       .add("max_variation_pct", e.max_variation_pct)
                       .add("p99_variation_pct", e.p99_variation_pct)
                       .add("largest_abs_p99_variation_pct", e.largest_abs_p99_variation_pct));
      files.push_back({m.name + "_" + method + ".svg",
                       histogram_svg(m.name + ": " + method + " over the levels", e.values)});
    }
    md << summary
       << "\nPaper (Fig. 11, Dyno 30K -> 5K): max of the proposed measure +17 %, M1 +200 %, "
          "M2 +50 %.\n\n";
    for (const EstimatorOverLevels& e : m.estimators) {
      const std::string method(method_name(e.method));
      md << "![" << method << "](" << m.name << "_" << method << ".svg)\n";
    }
    md << "\n";
    meshes_json.add(m.name, Json()
                                .add("path", m.path)
                                .add("vertices", m.vertices)
                                .add("levels", levels_json)
                                .add("estimators", est_json));
  }
  Json j;
  j.add("experiment", std::string("simplification"))
      .add("decimator", std::string("meshoptimizer meshopt_simplify"))
      .add("scale", ro.scale)
      .add("curvature_radius", rule == "scale" ? ro.scale / 2 : ro.curvature_radius)
      .add("radius_rule", rule)
      .add("meshes", meshes_json);
  return make_report(md.str(), j, result.seconds, std::move(files));
}

}  // namespace asperity::experiments
