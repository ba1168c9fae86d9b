#include "asperity/experiments/watermark.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "asperity/applications/attacks.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/toolkit.h"
#include "asperity/experiments/charts.h"
#include "asperity/metrics/msdm2.h"
#include "core/random.h"
#include "experiments/common.h"

namespace asperity::experiments {
namespace {

void add_mean_std(const std::vector<double>& v, std::vector<double>& mean,
                  std::vector<double>& sd) {
  double a = 0, b = 0;
  for (const double x : v) a += x;
  a /= static_cast<double>(v.size());
  for (const double x : v) b += (x - a) * (x - a);
  mean.push_back(a);
  sd.push_back(std::sqrt(b / static_cast<double>(v.size())));
}

Json levels_json(const std::vector<double>& levels, const std::vector<double>& mean,
                 const std::vector<double>& sd) {
  Json j;
  for (size_t l = 0; l < levels.size(); ++l)
    j.add(fmt(levels[l], 6), Json().add("mean_correlation", mean[l]).add("std_correlation", sd[l]));
  return j;
}

// Correlation (%) against the attack level, one line per scheme.
std::string correlation_chart(const std::string& title, const std::string& x_label,
                              const std::vector<double>& levels,
                              const std::vector<WatermarkScheme>& schemes,
                              std::vector<double> WatermarkScheme::*values) {
  std::vector<PlotSeries> series;
  for (const WatermarkScheme& s : schemes) {
    PlotSeries p{s.label, {}, false, ""};
    for (size_t l = 0; l < levels.size() && l < (s.*values).size(); ++l)
      p.points.emplace_back(levels[l], (s.*values)[l]);
    series.push_back(std::move(p));
  }
  return line_chart_svg(title, x_label, "correlation (%)", series);
}

}  // namespace

Bisection bisect_increasing(const std::function<double(double)>& f, double target,
                            double initial_upper, int steps, int expansions, double max_upper) {
  Bisection b{0, 0, initial_upper};
  for (int k = 0; k < expansions && b.hi < max_upper && f(b.hi) < target; ++k)
    b.lo = b.hi, b.hi = std::min(max_upper, 2 * b.hi);
  for (int k = 0; k < steps; ++k) {
    const double mid = 0.5 * (b.lo + b.hi);
    (f(mid) < target ? b.lo : b.hi) = mid;
  }
  b.x = 0.5 * (b.lo + b.hi);
  return b;
}

uint64_t trial_seed(uint64_t seed, uint64_t stream) {
  // SplitMix64 adds its increment before mixing: the state seed * G + (stream + 1) * M1.
  const uint64_t golden = 0x9e3779b97f4a7c15ULL, m1 = 0xbf58476d1ce4e5b9ULL;
  return detail::SplitMix64{(seed - 1) * golden + (stream + 1) * m1}.next();
}

WatermarkExperimentResult run_watermark_experiment(const std::vector<ExperimentInput>& inputs,
                                                   const WatermarkExperimentOptions& options,
                                                   const ExperimentHooks& hooks) {
  const auto t_start = std::chrono::steady_clock::now();
  WatermarkExperimentResult result;
  result.options = options;
  const uint64_t seed = options.seed;
  const double alpha = options.strength, alpha_a = options.adaptive_strength;
  const size_t n_schemes = options.equal_msdm2 ? 3 : 2;
  const double n_steps = static_cast<double>(inputs.size() * (1 + n_schemes));
  double step = 0;
  for (const ExperimentInput& in : inputs) {
    require_manifold(in.report, in.path, "the spectral watermark needs a manifold surface");
    const TriMesh& mesh = in.mesh;
    WatermarkMesh out = describe<WatermarkMesh>(in);
    const double L = out.bbox_side;
    const auto rms_of = [&](const TriMesh& marked) {
      return rms_displacement(mesh.V, marked.V) / L;
    };
    progress(hooks, "watermark: analysis of " + in.name, step++ / n_steps);
    const WatermarkAnalysis analysis =
        analyse_for_watermark(in, options.roughness, options.segmentation);
    const Roughness& r = analysis.roughness;
    if (hooks.roughness) hooks.roughness(in.path, r);
    const Segmentation& seg = analysis.segmentation;
    const SpectralBasis& basis = *analysis.basis;
    const Eigen::VectorXd ratio =
        region_strengths(seg, r.roughness, {.strength = 1, .adaptive = true});
    out.regions = static_cast<int64_t>(seg.regions());
    out.adaptive_ratio_min = ratio.size() ? ratio.minCoeff() : 0;
    out.adaptive_ratio_max = ratio.size() ? ratio.maxCoeff() : 0;

    std::vector<WatermarkScheme>& schemes = out.schemes;
    const auto add_scheme = [&](const std::string& name, const std::string& label, bool adaptive,
                                double strength) {
      WatermarkScheme& s = schemes.emplace_back();
      s.name = name;
      s.label = label;
      s.adaptive = adaptive;
      s.strength = strength;
    };
    add_scheme("uniform", "uniform " + fmt(alpha), false, alpha);
    add_scheme("adaptive", "adaptive " + fmt(alpha_a), true, alpha_a);
    const Mark mark0 = mark_from_key(trial_seed(seed, 0));
    const uint64_t key0 = trial_seed(seed, 1);
    const auto embed_with = [&](bool adaptive, double a, Mark bits, uint64_t key) {
      const Eigen::VectorXd s =
          region_strengths(seg, r.roughness, {.strength = a, .adaptive = adaptive});
      return TriMesh{embed_watermark(mesh, basis, bits, s, key), mesh.F};
    };
    const auto msdm2_of = [&](bool adaptive, double a) {
      return compute_msdm2(in, embed_with(adaptive, a, mark0, key0)).value;
    };
    if (options.equal_msdm2) {
      progress(hooks, "watermark: equal-MSDM2 bisection on " + in.name, step / n_steps);
      const double a_eq =
          bisect_increasing([&](double a) { return msdm2_of(true, a); }, msdm2_of(false, alpha),
                            std::max(2 * alpha, 1e-6), options.bisection_steps)
              .x;
      add_scheme("adaptive_eq_msdm2", "adaptive eq. MSDM2 " + fmt(a_eq, 3), true, a_eq);
    }
    for (auto& s : schemes) {
      progress(hooks, "watermark: " + in.name + " " + s.label, step++ / n_steps);
      const TriMesh first = embed_with(s.adaptive, s.strength, mark0, key0);
      s.rms = rms_of(first);
      s.msdm2 = compute_msdm2(in, first).value;
      std::vector<std::vector<double>> cn(options.noise.size()), cs(options.scaling.size());
      double no_attack = 0;
      for (int t = 0; t < options.trials; ++t) {
        const auto ut = static_cast<uint64_t>(t);
        const Mark bits = t == 0 ? mark0 : mark_from_key(trial_seed(seed, 3 * ut));
        const uint64_t key = t == 0 ? key0 : trial_seed(seed, 3 * ut + 1);
        const uint64_t attack_seed = trial_seed(seed, 3 * ut + 2);
        const TriMesh marked = t == 0 ? first : embed_with(s.adaptive, s.strength, bits, key);
        const auto corr = [&](const Positions& attacked) {
          return mark_correlation(
              bits, extract_watermark(mesh, TriMesh{attacked, mesh.F}, basis, key).bits);
        };
        no_attack += corr(marked.V);
        for (size_t l = 0; l < options.noise.size(); ++l)
          cn[l].push_back(corr(attack_noise(marked, options.noise[l], attack_seed)));
        for (size_t l = 0; l < options.scaling.size(); ++l)
          cs[l].push_back(corr(attack_scale_nonuniform(marked, options.scaling[l], attack_seed)));
      }
      s.no_attack = no_attack / options.trials;
      for (const auto& v : cn) add_mean_std(v, s.noise, s.noise_std);
      for (const auto& v : cs) add_mean_std(v, s.scaling, s.scaling_std);
    }
    result.meshes.push_back(std::move(out));
  }
  result.seconds = seconds_since(t_start);
  return result;
}

Report watermark_report(const WatermarkExperimentResult& result) {
  const WatermarkExperimentOptions& o = result.options;
  const std::vector<double>& noise = o.noise;
  const std::vector<double>& scaling = o.scaling;
  // The measured noise level nearest to the paper's.
  const double paper_level = kPaperFig19Noise;
  size_t paper_idx = 0;
  for (size_t l = 1; l < noise.size(); ++l)
    if (std::abs(noise[l] - paper_level) < std::abs(noise[paper_idx] - paper_level)) paper_idx = l;

  Report files;
  std::stringstream md;
  md << "# Watermark robustness experiment (Lavoue 2009, Fig. 19)\n\n"
     << "Ohbuchi's spectral watermark per roughness region; uniform alpha = " << fmt(o.strength)
     << " L, adaptive alpha = " << fmt(o.adaptive_strength) << " L (eq. 13)"
     << (o.equal_msdm2 ? ", and the adaptive alpha at equal MSDM2 (" +
                             std::to_string(o.bisection_steps) + " bisection steps)"
                       : "")
     << ". " << o.trials << " trials per scheme and level, seed " << o.seed
     << " (random 64-bit marks and keys per trial; one attack seed per trial shared by all "
        "schemes and levels). Roughness scale eps = "
     << fmt(o.roughness.scale) << " L, curvature radius rule "
     << std::string(roughness_radius_rule_name(o.roughness.radius_rule))
     << ". RMS is the RMS vertex displacement (L) and MSDM2 the symmetric "
     << "MSDM2 of the first trial's watermarked mesh; correlations (%) are means over the "
        "trials (non-blind extraction).\n\n";
  std::vector<std::string> summary_head = {"mesh", "noise E (L)", "uniform " + fmt(o.strength),
                                           "adaptive " + fmt(o.adaptive_strength)};
  if (o.equal_msdm2) summary_head.push_back("adaptive, eq. MSDM2");
  summary_head.push_back("paper uniform 0.001");
  summary_head.push_back("paper adaptive 0.0008");
  std::string summary = "## Side by side with the paper (Fig. 19: noise " + fmt(paper_level) +
                        ")\n\n" + markdown_header(summary_head);
  Json meshes_json;
  for (const WatermarkMesh& m : result.meshes) {
    std::vector<std::string> head = {"scheme", "alpha (L)", "RMS (L)", "MSDM2", "no attack"};
    for (const double e : noise) head.push_back("noise " + fmt(e));
    for (const double sc : scaling) head.push_back("scaling " + fmt(sc));
    md << "## " << m.name << " (" << m.vertices << " vertices, " << m.regions << " regions)\n\n"
       << "alpha_j / alpha of the adaptive scheme: " << fmt(m.adaptive_ratio_min, 3) << " - "
       << fmt(m.adaptive_ratio_max, 3) << ".\n\n"
       << markdown_header(head);
    Json schemes_json;
    for (const WatermarkScheme& s : m.schemes) {
      std::vector<std::string> row = {s.label, fmt(s.strength), fmt(s.rms, 3), fixed(s.msdm2, 3),
                                      fixed(s.no_attack, 1)};
      for (const double c : s.noise) row.push_back(fixed(c, 1));
      for (const double c : s.scaling) row.push_back(fixed(c, 1));
      md << markdown_row(row);
      schemes_json.add(s.name, Json()
                                   .add("adaptive", static_cast<int64_t>(s.adaptive))
                                   .add("strength", s.strength)
                                   .add("rms_displacement", s.rms)
                                   .add("msdm2", s.msdm2)
                                   .add("no_attack_correlation", s.no_attack)
                                   .add("noise", levels_json(noise, s.noise, s.noise_std))
                                   .add("scaling", levels_json(scaling, s.scaling, s.scaling_std)));
    }
    const std::string noise_svg = m.name + "_noise.svg", scaling_svg = m.name + "_scaling.svg";
    files.push_back(
        {noise_svg, correlation_chart(m.name + ": correlation after noise", "noise amplitude E (L)",
                                      noise, m.schemes, &WatermarkScheme::noise)});
    files.push_back(
        {scaling_svg,
         correlation_chart(m.name + ": correlation after non-uniform scaling",
                           "scaling amplitude S", scaling, m.schemes, &WatermarkScheme::scaling)});
    md << "\n![noise](" << noise_svg << ")\n\n![scaling](" << scaling_svg << ")\n\n";
    std::vector<std::string> row = {m.name, fmt(noise[paper_idx])};
    for (const WatermarkScheme& s : m.schemes) row.push_back(fixed(s.noise[paper_idx], 1));
    row.push_back("70");
    row.push_back("84");
    summary += markdown_row(row);
    meshes_json.add(m.name, Json()
                                .add("path", m.path)
                                .add("vertices", m.vertices)
                                .add("faces", m.faces)
                                .add("bbox_side", m.bbox_side)
                                .add("regions", m.regions)
                                .add("adaptive_ratio_min", m.adaptive_ratio_min)
                                .add("adaptive_ratio_max", m.adaptive_ratio_max)
                                .add("schemes", schemes_json));
  }
  md << summary << "\nThe paper's values are read from its Fig. 19 (its alpha units are "
     << "not stated; see docs/watermarking.md). The nearest measured noise level to "
     << fmt(paper_level) << " is used.\n";
  Json j;
  j.add("experiment", std::string("watermark"))
      .add("trials", static_cast<int64_t>(o.trials))
      .add("strength", o.strength)
      .add("adaptive_strength", o.adaptive_strength)
      .add("equal_msdm2", static_cast<int64_t>(o.equal_msdm2))
      .add("seed", static_cast<int64_t>(o.seed))
      .add("scale", o.roughness.scale)
      .add("paper_fig19",
           Json().add("noise", paper_level).add("uniform_0.001", 70.0).add("adaptive_0.0008", 84.0))
      .add("meshes", meshes_json);
  return make_report(md.str(), j, result.seconds, std::move(files));
}

}  // namespace asperity::experiments
