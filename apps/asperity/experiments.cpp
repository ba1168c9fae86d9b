// `asperity experiment masking|simplification|estimators|watermark|compression`: the evaluation
// experiments of Lavoue 2009 (Table I, Fig. 11, Fig. 10, Fig. 19), each writing report.md,
// results.json and SVG plots (plus PLY maps for `estimators`) into one folder, committed
// together through cli::Outputs.

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "asperity/applications/attacks.h"
#include "asperity/applications/masking.h"
#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/io/colormap.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/estimators.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/roughness/roughness.h"
#include "cli.h"
#include "commands.h"
#include "svg.h"

namespace asperity::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* kExperimentHelp = R"(usage: asperity experiment NAME ... -o DIR [options]

The evaluation experiments of Lavoue 2009. Each writes report.md (Markdown tables),
results.json and SVG plots into DIR (created if missing); a failed run leaves nothing.

experiments:
  masking MESH...          Table I: noise on the rough vs the smooth class at equal RMS;
                           MSDM, MSDM2 and RMS surface distance of each version
  simplification MESH...   Fig. 11: estimators on meshoptimizer simplifications
  estimators MESH          Fig. 10: PLY maps and histograms of every estimator
  watermark MESH...        Fig. 19: robustness of the uniform vs roughness-adaptive
                           spectral watermark to noise and non-uniform scaling
  compression MESH...      §5.1: the roughness-adaptive codec against Draco and
                           meshoptimizer (sizes, times, errors, MSDM2, rate-distortion)

asperity experiment NAME --help gives the options of one experiment.
)";

const char* kMaskingHelp = R"(usage: asperity experiment masking MESH... -o DIR [options]

For every mesh and RMS level: 2-means on the Lavoue 2009 roughness map, uniform noise on the
rough class and, separately, on the smooth class, both scaled to the same RMS vertex
displacement (asperity mask-noise); then MSDM, MSDM2 (symmetric) and the symmetric RMS
surface distance of each version against the original. "masking" is yes when the metric is
lower for the rough-noised version. Meshes must be manifold.

options:
  -o, --output DIR          output folder (required; created if missing)
  --scale E                 roughness scale eps, fraction of L [default 0.01]
  --radius-rule RULE        curvature radius: scale (eps/2, default), auto (paper's
                            max(R, mean edge)) or fixed (R); see asperity roughness --help
  --curvature-radius R      R for auto and fixed, fraction of L [default 0.005]
  --levels R,R,...          RMS levels, fractions of L [default 0.0005,0.001,0.002]
  --seed S                  noise seed [default 1]
  --samples N               surface samples per vertex of the RMS distance [default 10]
  --threads N               threads [default: all cores]
  --quiet                   no progress on stderr
)";

const char* kSimplificationHelp =
    R"(usage: asperity experiment simplification MESH... -o DIR [options]

Simplifies every mesh with meshoptimizer's edge-collapse simplifier (meshopt_simplify, from
the original each time) to each target vertex count, then computes lavoue2009 and the rival
estimators on every level: max, 99th percentile and their variation in % relative to the
first level, plus one histogram per estimator over the levels.

options:
  -o, --output DIR          output folder (required; created if missing)
  --targets N,N,...         target vertex counts [default 30000,20000,10000,5000]
  --fractions F,F,...       targets as fractions of each mesh's vertex count (instead)
  --scale E                 lavoue2009 scale eps, fraction of L [default 0.01]
  --radius-rule RULE        curvature radius: scale (eps/2, default), auto (paper's
                            max(R, mean edge)) or fixed (R); see asperity roughness --help
  --curvature-radius R      R for auto and fixed, fraction of L [default 0.005]
  --threads N               threads [default: all cores]
  --quiet                   no progress on stderr
)";

const char* kEstimatorsHelp = R"(usage: asperity experiment estimators MESH -o DIR [options]

Computes lavoue2009 and the five rival estimators (gl, m1, m2, curvature-variance, fmpd) on
one mesh; writes one PLY map per estimator (float `roughness` and `quality`, viridis colours
clamped to the 1st-99th percentiles), histograms and a table of statistics.

options:
  -o, --output DIR          output folder (required; created if missing)
  --scale E                 lavoue2009 scale eps, fraction of L [default 0.01]
  --radius-rule RULE        curvature radius: scale (eps/2, default), auto (paper's
                            max(R, mean edge)) or fixed (R); see asperity roughness --help
  --curvature-radius R      R for auto and fixed, fraction of L [default 0.005]
  --threads N               threads [default: all cores]
  --quiet                   no progress on stderr
)";

const std::vector<RoughnessMethod> kAllMethods = {
    RoughnessMethod::Lavoue2009, RoughnessMethod::GeometricLaplacian, RoughnessMethod::M1,
    RoughnessMethod::M2,         RoughnessMethod::CurvatureVariance,  RoughnessMethod::Fmpd};

// ---------------------------------------------------------------------------------------
// Small helpers

// Comma-separated list of numbers, each checked against [lo, hi].
std::vector<double> number_list(const std::string& option, const std::string& text, double lo,
                                double hi) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(x) || x < lo || x > hi)
      throw UsageError(option + " expects comma-separated numbers in [" + fmt(lo) + ", " + fmt(hi) +
                       "], got '" + text + "'");
    out.push_back(x);
  }
  if (out.empty()) throw UsageError(option + " is empty");
  return out;
}

std::string output_dir(const Args& args) {
  auto o = args.value("-o");
  if (!o) o = args.value("--output");
  if (!o) throw UsageError("missing -o DIR");
  return *o;
}

// Values of one estimator on one mesh (lavoue2009 through compute_roughness, whose radius
// and windows_below_ring flag go to `info` when given).
Eigen::VectorXd estimate(const TriMesh& mesh, RoughnessMethod method, const RoughnessOptions& ro,
                         Roughness* info = nullptr) {
  if (method == RoughnessMethod::Lavoue2009) {
    Roughness r = compute_roughness(mesh, ro);
    if (info) {
      info->curvature_radius = r.curvature_radius;
      info->mean_edge = r.mean_edge;
      info->windows_below_ring = r.windows_below_ring;
    }
    return std::move(r.roughness);
  }
  return compute_estimator(mesh, method);
}

// ---------------------------------------------------------------------------------------
// Line histograms (several series on common bins) and grouped bar charts, on svg.h.

struct Series {
  std::string label;
  std::vector<double> values;
};

// Histograms of each series on the same bins, as fractions of each series' vertices, drawn as
// step lines so that the levels of one estimator can be compared on one plot. The range ends
// at the largest 99.5th percentile so that a few outliers do not squash the profile; the last
// bin collects everything above.
std::string histogram_svg(const std::string& title, const std::vector<Series>& series,
                          int bins = 40) {
  const double W = 640, H = 360, left = 60, right = 160, top = 30, bottom = 40;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : series) {
    if (s.values.empty()) continue;
    lo = std::min(lo, *std::min_element(s.values.begin(), s.values.end()));
    hi = std::max(hi, percentile(s.values, 99.5));
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (hi <= lo) hi = lo + 1;
  std::vector<std::vector<double>> counts;
  double peak = 0;
  for (const auto& s : series) {
    std::vector<double> c(bins, 0.0);
    for (const double v : s.values) {
      const int b = std::clamp(static_cast<int>((v - lo) / (hi - lo) * bins), 0, bins - 1);
      c[b] += 1.0 / static_cast<double>(s.values.size());
    }
    peak = std::max(peak, *std::max_element(c.begin(), c.end()));
    counts.push_back(std::move(c));
  }
  if (peak <= 0) peak = 1;
  SvgWriter svg(static_cast<int>(W), static_cast<int>(H));
  const double pw = W - left - right, ph = H - top - bottom;
  svg.text(W / 2, 18, title, 14, "middle");
  svg.line(left, top + ph, left + pw, top + ph, "black");
  svg.line(left, top, left, top + ph, "black");
  for (int t = 0; t <= 4; ++t) {
    const double x = left + pw * t / 4.0;
    svg.line(x, top + ph, x, top + ph + 4, "black");
    svg.text(x, top + ph + 16, fmt(lo + (hi - lo) * t / 4.0, 3), 10, "middle");
    const double y = top + ph - ph * t / 4.0;
    svg.line(left - 4, y, left, y, "black");
    svg.text(left - 6, y + 4, fmt(peak * t / 4.0, 2), 10, "end");
  }
  svg.text(left + pw / 2, H - 6, "value (last bin: >= " + fmt(hi, 3) + ")", 11, "middle");
  for (size_t k = 0; k < counts.size(); ++k) {
    std::vector<std::pair<double, double>> pts;
    for (int b = 0; b < bins; ++b) {
      const double y = top + ph - ph * counts[k][b] / peak;
      pts.emplace_back(left + pw * b / bins, y);
      pts.emplace_back(left + pw * (b + 1) / bins, y);
    }
    const std::string colour = kSvgPalette[k % 8];
    svg.polyline(pts, colour);
    const double ly = top + 10 + 18 * static_cast<double>(k);
    svg.line(left + pw + 12, ly - 4, left + pw + 32, ly - 4, colour, 3);
    svg.text(left + pw + 38, ly, series[k].label, 11);
  }
  return svg.str();
}

// Grouped bars: one group per label, one bar per series name.
std::string bar_svg(const std::string& title, const std::vector<std::string>& groups,
                    const std::vector<std::string>& names,
                    const std::vector<std::vector<double>>& values) {
  const double left = 90, right = 150, top = 30, bottom = 110, ph = 260;
  const double group_w = std::max(60.0, 24.0 * static_cast<double>(names.size()) + 20);
  const double pw = group_w * static_cast<double>(groups.size());
  const double W = left + pw + right, H = top + ph + bottom;
  double peak = 0;
  for (const auto& g : values)
    for (const double v : g) peak = std::max(peak, v);
  if (peak <= 0) peak = 1;
  SvgWriter svg(static_cast<int>(W), static_cast<int>(H));
  svg.text(W / 2, 18, title, 14, "middle");
  svg.line(left, top + ph, left + pw, top + ph, "black");
  svg.line(left, top, left, top + ph, "black");
  for (int t = 0; t <= 4; ++t) {
    const double y = top + ph - ph * t / 4.0;
    svg.line(left - 4, y, left, y, "black");
    svg.text(left - 6, y + 4, fmt(peak * t / 4.0, 3), 10, "end");
  }
  const double bar_w = (group_w - 20) / static_cast<double>(std::max<size_t>(1, names.size()));
  for (size_t g = 0; g < groups.size(); ++g) {
    const double x0 = left + group_w * static_cast<double>(g) + 10;
    for (size_t k = 0; k < names.size() && k < values[g].size(); ++k) {
      const double h = ph * values[g][k] / peak;
      svg.rect(x0 + bar_w * static_cast<double>(k), top + ph - h, bar_w - 2, h,
               kSvgPalette[(2 * k) % 8]);
    }
    svg.text(x0 + (group_w - 20) / 2, top + ph + 12, groups[g], 10, "end", -35);
  }
  for (size_t k = 0; k < names.size(); ++k) {
    const double ly = top + 10 + 18 * static_cast<double>(k);
    svg.rect(left + pw + 12, ly - 10, 14, 10, kSvgPalette[(2 * k) % 8]);
    svg.text(left + pw + 32, ly, names[k], 11);
  }
  return svg.str();
}

// ---------------------------------------------------------------------------------------
// masking

struct PaperMasking {
  const char* key;  // matched against the lowercased mesh name
  double rough, smooth, rmse_rough, rmse_smooth;
};
// Table I of the paper (medium noise level; RMSE x 1e-3 in units of L).
const PaperMasking kPaperTableI[] = {{"bimba", 0.263, 0.436, 1.21, 1.22},
                                     {"lion", 0.354, 0.395, 1.04, 1.04},
                                     {"dyno", 0.176, 0.260, 0.73, 0.72},
                                     {"armadillo", 0.217, 0.239, 0.66, 0.66}};

const PaperMasking* paper_masking(const std::string& name) {
  std::string lower = name;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& p : kPaperTableI)
    if (lower.find(p.key) != std::string::npos) return &p;
  return nullptr;
}

struct NoisedVersion {
  MaskNoiseResult noise;
  double msdm = 0, msdm2 = 0, rms_surface = 0;
};

int run_masking(int argc, char** argv) {
  if (wants_help(argc, argv, 3)) return std::fputs(kMaskingHelp, stdout), 0;
  const Args args(argc, argv, 3,
                  {"-o", "--output", "--scale", "--radius-rule", "--curvature-radius", "--levels",
                   "--seed", "--samples", "--threads"},
                  {"--quiet"});
  const auto t_start = Clock::now();
  const std::vector<std::string> inputs = args.positional();
  if (inputs.empty()) throw UsageError("missing MESH");
  const std::string dir_path = output_dir(args);
  RoughnessOptions ro;
  ro.scale = args.number("--scale", 0.01, 1e-6, 0.25);
  const std::string rule = roughness_radius_options(args, ro);
  const std::vector<double> levels =
      number_list("--levels", args.value("--levels").value_or("0.0005,0.001,0.002"), 1e-12, 0.1);
  const auto seed = static_cast<uint64_t>(args.integer("--seed", 1, 0, 2147483647));
  const double samples = args.number("--samples", 10, 0, 1000);
  const bool quiet = args.flag("--quiet");
  apply_threads(args);
  OutputDir dir(dir_path);
  Outputs outputs(inputs);
  const std::string tmp_report = outputs.add(dir.file("report.md"));
  const std::string tmp_json = outputs.add(dir.file("results.json"));
  const std::string tmp_bars = outputs.add(dir.file("msdm.svg"));
  const std::string tmp_bars2 = outputs.add(dir.file("msdm2.svg"));
  Progress progress(quiet);
  const auto names = mesh_names(inputs);

  std::stringstream md;
  md << "# Masking experiment (Lavoue 2009, Table I)\n\n"
     << "Roughness scale eps = " << fmt(ro.scale) << " L, curvature radius rule " << rule
     << "; noise seed " << seed
     << "; noise U(-a, a) per coordinate on one 2-means class, a set so that the RMS vertex "
        "displacement over all vertices equals the level (fraction of L). MSDM2 is the "
        "symmetric value; RMS surf. is the symmetric RMS surface distance in L.\n\n";
  std::stringstream summary;
  summary << "## Summary side by side with the paper (Table I, medium level)\n\n"
          << "| mesh | level | MSDM rough | MSDM smooth | paper rough | paper smooth | MSDM2 "
             "rough | MSDM2 smooth | masking (MSDM / MSDM2) |\n"
          << "|---|---|---|---|---|---|---|---|---|\n";
  Json meshes_json;
  std::vector<std::string> bar_groups;
  std::vector<std::vector<double>> bar_msdm, bar_msdm2;
  const double n_steps = static_cast<double>(inputs.size() * (1 + 2 * levels.size()));
  double step = 0;
  for (size_t m = 0; m < inputs.size(); ++m) {
    const Loaded in = load(inputs[m], quiet);
    require_manifold(inputs[m], in.report, "the masking metrics need a manifold surface");
    const double L = in.report.bbox.max_side();
    progress(("masking: roughness of " + names[m]).c_str(), step++ / n_steps);
    const Roughness r = compute_roughness(in.mesh, ro);
    warn_below_ring(inputs[m], r, ro.scale, quiet);
    const TwoClasses classes = two_means(span_of(r.roughness));
    md << "## " << names[m] << " (" << in.report.vertices << " vertices)\n\n"
       << "Classes: " << classes.rough_count << " rough ("
       << fixed(100.0 * static_cast<double>(classes.rough_count) /
                    static_cast<double>(in.mesh.V.rows()),
                1)
       << " %), " << in.mesh.V.rows() - classes.rough_count << " smooth; centres "
       << fmt(classes.rough_centre) << " and " << fmt(classes.smooth_centre)
       << " (1/L). Curvature radius " << fmt(r.curvature_radius) << " L.\n\n"
       << "| level (L) | noise on | noised vertices | a (L) | RMS vertex (L) | RMS surf. (L) | "
          "MSDM | MSDM2 |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    Json levels_json;
    const PaperMasking* paper = paper_masking(names[m]);
    for (size_t l = 0; l < levels.size(); ++l) {
      NoisedVersion versions[2];
      for (int k = 0; k < 2; ++k) {
        const bool rough = k == 0;
        progress(("masking: " + names[m] + " level " + fmt(levels[l]) + " on " +
                  (rough ? "rough" : "smooth"))
                     .c_str(),
                 step++ / n_steps);
        NoisedVersion& v = versions[k];
        v.noise = mask_noise(in.mesh, span_of(r.roughness),
                             {.target = rough ? NoiseClass::Rough : NoiseClass::Smooth,
                              .rms = levels[l],
                              .seed = seed});
        const TriMesh noised{v.noise.V, in.mesh.F};
        v.msdm = compute_msdm(in.mesh, noised).value;
        v.msdm2 = compute_msdm2(in.mesh, noised).value;
        v.rms_surface =
            surface_distance(in.mesh, noised, {.samples_per_vertex = samples}).rms() / L;
      }
      Json level_json;
      for (int k = 0; k < 2; ++k) {
        const NoisedVersion& v = versions[k];
        md << "| " << fmt(levels[l]) << " | " << (k == 0 ? "rough" : "smooth") << " | "
           << v.noise.noised_vertices << " | " << fmt(v.noise.amplitude) << " | "
           << fmt(v.noise.achieved_rms) << " | " << fmt(v.rms_surface) << " | " << fixed(v.msdm, 3)
           << " | " << fixed(v.msdm2, 3) << " |\n";
        level_json.add(k == 0 ? "rough" : "smooth",
                       Json()
                           .add("noised_vertices", v.noise.noised_vertices)
                           .add("amplitude", v.noise.amplitude)
                           .add("achieved_rms", v.noise.achieved_rms)
                           .add("rms_surface", v.rms_surface)
                           .add("msdm", v.msdm)
                           .add("msdm2", v.msdm2));
      }
      const bool mask_msdm = versions[0].msdm < versions[1].msdm;
      const bool mask_msdm2 = versions[0].msdm2 < versions[1].msdm2;
      level_json.add("masking_msdm", static_cast<int64_t>(mask_msdm))
          .add("masking_msdm2", static_cast<int64_t>(mask_msdm2));
      levels_json.add(fmt(levels[l], 6), level_json);
      summary << "| " << names[m] << " | " << fmt(levels[l]) << " | " << fixed(versions[0].msdm, 3)
              << " | " << fixed(versions[1].msdm, 3) << " | "
              << (paper ? fixed(paper->rough, 3) : "-") << " | "
              << (paper ? fixed(paper->smooth, 3) : "-") << " | " << fixed(versions[0].msdm2, 3)
              << " | " << fixed(versions[1].msdm2, 3) << " | " << (mask_msdm ? "yes" : "no")
              << " / " << (mask_msdm2 ? "yes" : "no") << " |\n";
      bar_groups.push_back(names[m] + " " + fmt(levels[l]));
      bar_msdm.push_back({versions[0].msdm, versions[1].msdm});
      bar_msdm2.push_back({versions[0].msdm2, versions[1].msdm2});
    }
    md << "\n";
    Json mesh_json;
    mesh_json.add("path", inputs[m])
        .add("vertices", in.report.vertices)
        .add("faces", in.report.faces)
        .add("bbox_side", L)
        .add("curvature_radius", r.curvature_radius)
        .add("classes",
             Json()
                 .add("rough", classes.rough_count)
                 .add("smooth", static_cast<int64_t>(in.mesh.V.rows()) - classes.rough_count)
                 .add("rough_centre", classes.rough_centre)
                 .add("smooth_centre", classes.smooth_centre))
        .add("levels", levels_json);
    if (paper)
      mesh_json.add("paper_table_i", Json()
                                         .add("msdm_rough", paper->rough)
                                         .add("msdm_smooth", paper->smooth)
                                         .add("rmse_rough", paper->rmse_rough * 1e-3)
                                         .add("rmse_smooth", paper->rmse_smooth * 1e-3));
    meshes_json.add(names[m], mesh_json);
  }
  md << summary.str()
     << "\nThe paper's values are for its medium level only (its RMSE was 0.66e-3 to 1.22e-3 L, "
        "closest to the level 0.001).\n\n![MSDM](msdm.svg)\n\n![MSDM2](msdm2.svg)\n";
  Json j;
  j.add("experiment", std::string("masking"))
      .add("scale", ro.scale)
      .add("seed", static_cast<int64_t>(seed))
      .add("samples_per_vertex", samples)
      .add("meshes", meshes_json)
      .add("total_s", seconds_since(t_start))
      .add("version", std::string(ASPERITY_VERSION));
  write_text_file(tmp_json, j.str() + "\n");
  write_text_file(tmp_report, md.str());
  write_text_file(tmp_bars, bar_svg("MSDM: noise on rough vs smooth", bar_groups,
                                    {"rough-noised", "smooth-noised"}, bar_msdm));
  write_text_file(tmp_bars2, bar_svg("MSDM2: noise on rough vs smooth", bar_groups,
                                     {"rough-noised", "smooth-noised"}, bar_msdm2));
  outputs.commit();
  dir.keep();
  if (!quiet) std::fprintf(stderr, "asperity: masking experiment -> %s\n", dir_path.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------
// simplification

struct Simplified {
  TriMesh mesh;
  int64_t requested = 0;
  float error = 0;  // meshoptimizer's relative error of the result
};

// Number of vertices referenced by the index buffer.
int64_t referenced(const std::vector<unsigned>& indices, size_t vertex_count) {
  std::vector<uint8_t> used(vertex_count, 0);
  int64_t n = 0;
  for (const unsigned i : indices) n += used[i] ? 0 : (used[i] = 1);
  return n;
}

// Simplifies to about `target` vertices. meshopt_simplify stops at an index count, not a
// vertex count, so the index target is corrected a few times by the ratio of the counts; the
// result closest to the target is kept (it stops early when meshoptimizer cannot go further).
// meshopt keeps the vertex buffer, so unreferenced vertices are removed afterwards; it never
// moves vertices, so the result is a subset of the original positions.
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
  // Compact the vertex buffer, keeping the original order of the kept vertices.
  std::vector<int32_t> remap(nv, -1);
  for (const unsigned i : best) remap[i] = 0;
  int32_t next = 0;
  for (size_t v = 0; v < nv; ++v)
    if (remap[v] == 0) remap[v] = next++;
  Simplified s;
  s.requested = target;
  s.error = best_error;
  s.mesh.V.resize(next, 3);
  for (size_t v = 0; v < nv; ++v)
    if (remap[v] >= 0) s.mesh.V.row(remap[v]) = mesh.V.row(static_cast<Eigen::Index>(v));
  s.mesh.F.resize(static_cast<Eigen::Index>(best.size() / 3), 3);
  for (size_t k = 0; k < best.size(); ++k)
    s.mesh.F(static_cast<Eigen::Index>(k / 3), static_cast<Eigen::Index>(k % 3)) = remap[best[k]];
  return s;
}

// Mean length over the face edges (an interior edge counts twice, which does not change the
// mean of a closed mesh): the resolution each level has.
double face_edge_mean(const TriMesh& mesh) {
  double sum = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      sum += (mesh.V.row(mesh.F(f, c)) - mesh.V.row(mesh.F(f, (c + 1) % 3))).norm();
  return mesh.F.rows() ? sum / (3.0 * static_cast<double>(mesh.F.rows())) : 0.0;
}

double variation_pct(double value, double first) {
  return first != 0 ? (value / first - 1.0) * 100.0 : 0.0;
}

int run_simplification(int argc, char** argv) {
  if (wants_help(argc, argv, 3)) return std::fputs(kSimplificationHelp, stdout), 0;
  const Args args(argc, argv, 3,
                  {"-o", "--output", "--targets", "--fractions", "--scale", "--curvature-radius",
                   "--radius-rule", "--threads"},
                  {"--quiet"});
  const auto t_start = Clock::now();
  const std::vector<std::string> inputs = args.positional();
  if (inputs.empty()) throw UsageError("missing MESH");
  const std::string dir_path = output_dir(args);
  if (args.value("--targets") && args.value("--fractions"))
    throw UsageError("give --targets or --fractions, not both");
  const bool by_fraction = args.value("--fractions").has_value();
  const std::vector<double> targets =
      by_fraction ? number_list("--fractions", *args.value("--fractions"), 1e-6, 1.0)
                  : number_list("--targets",
                                args.value("--targets").value_or("30000,20000,10000,5000"), 4, 1e9);
  RoughnessOptions ro;
  ro.scale = args.number("--scale", 0.01, 1e-6, 0.25);
  const std::string rule = roughness_radius_options(args, ro);  // also for the report
  const bool quiet = args.flag("--quiet");
  apply_threads(args);
  OutputDir dir(dir_path);
  Outputs outputs(inputs);
  const std::string tmp_report = outputs.add(dir.file("report.md"));
  const std::string tmp_json = outputs.add(dir.file("results.json"));
  const auto names = mesh_names(inputs);
  std::vector<std::pair<std::string, std::string>> plots;  // (temporary path, svg)
  Progress progress(quiet);

  std::stringstream md;
  md << "# Simplification experiment (Lavoue 2009, Fig. 11)\n\n"
     << "Decimator: meshoptimizer " << MESHOPTIMIZER_VERSION / 1000 << "."
     << MESHOPTIMIZER_VERSION % 1000 / 10
     << " meshopt_simplify (edge collapse, quadric error, vertices kept in place), from the "
        "original mesh to each target. lavoue2009: eps = "
     << fmt(ro.scale) << " L, curvature radius rule " << rule
     << (rule == "scale"  ? " (rho = eps/2 = " + fmt(ro.scale / 2) + " L)"
         : rule == "auto" ? " (rho = max(" + fmt(ro.curvature.radius) + " L, mean edge length))"
                          : " (rho = " + fmt(ro.curvature.radius) + " L)")
     << ". Variations are relative to the first level: (x_level / x_first - 1) * 100.\n\n";
  Json meshes_json;
  const double n_steps = static_cast<double>(inputs.size() * targets.size());
  double step = 0;
  for (size_t m = 0; m < inputs.size(); ++m) {
    const Loaded in = load(inputs[m], quiet);
    const int64_t nv = in.report.vertices - in.report.unreferenced_vertices;
    md << "## " << names[m] << " (" << nv << " vertices)\n\n"
       << "| level | requested | vertices | faces | mean edge (L) | curvature radius (L) | "
          "meshopt error |\n|---|---|---|---|---|---|---|\n";
    // values[method][level]
    std::vector<std::vector<Series>> values(kAllMethods.size());
    Json levels_json;
    std::vector<int64_t> achieved;
    for (size_t l = 0; l < targets.size(); ++l) {
      const int64_t target =
          by_fraction ? std::max<int64_t>(4, std::llround(targets[l] * static_cast<double>(nv)))
                      : static_cast<int64_t>(std::llround(targets[l]));
      progress(
          ("simplification: " + names[m] + " to " + std::to_string(target) + " vertices").c_str(),
          step++ / n_steps);
      const Simplified s = simplify_to(in.mesh, target);
      const double L = bounding_box(s.mesh).max_side();
      const std::string label = std::to_string(s.mesh.V.rows()) + " v";
      Roughness info;
      for (size_t k = 0; k < kAllMethods.size(); ++k) {
        const Eigen::VectorXd v = estimate(s.mesh, kAllMethods[k], ro, k == 0 ? &info : nullptr);
        values[k].push_back({label, std::vector<double>(v.data(), v.data() + v.size())});
      }
      const double rho = info.curvature_radius;
      warn_below_ring(names[m] + " at " + label, info, ro.scale, quiet);
      const double edge = face_edge_mean(s.mesh) / L;
      achieved.push_back(s.mesh.V.rows());
      md << "| " << l << " | " << target << " | " << s.mesh.V.rows() << " | " << s.mesh.F.rows()
         << " | " << fmt(edge) << " | " << fmt(rho)
         << (info.windows_below_ring ? " (h > 2 eps)" : "") << " | " << fmt(s.error, 3) << " |\n";
      levels_json.add(std::to_string(l),
                      Json()
                          .add("requested", target)
                          .add("vertices", static_cast<int64_t>(s.mesh.V.rows()))
                          .add("faces", static_cast<int64_t>(s.mesh.F.rows()))
                          .add("mean_edge", edge)
                          .add("curvature_radius", rho)
                          .add("windows_below_ring", static_cast<int64_t>(info.windows_below_ring))
                          .add("simplify_error", static_cast<double>(s.error)));
    }
    md << "\n| estimator | level | vertices | max | max variation % | p99 | p99 variation % | "
          "zero fraction |\n|---|---|---|---|---|---|---|---|\n";
    std::stringstream summary;
    summary << "\n| estimator | max variation first->last % | p99 variation first->last % | "
               "largest abs. p99 variation % |\n|---|---|---|---|\n";
    Json est_json;
    for (size_t k = 0; k < kAllMethods.size(); ++k) {
      const std::string method(method_name(kAllMethods[k]));
      Json per_level;
      double max_first = 0, p99_first = 0, worst_p99 = 0, last_max = 0, last_p99 = 0;
      for (size_t l = 0; l < values[k].size(); ++l) {
        const auto& x = values[k][l].values;
        const double mx = x.empty() ? 0 : *std::max_element(x.begin(), x.end());
        const double p99 = x.empty() ? 0 : percentile(x, 99);
        const double zeros = x.empty() ? 0
                                       : static_cast<double>(std::count(x.begin(), x.end(), 0.0)) /
                                             static_cast<double>(x.size());
        if (l == 0) max_first = mx, p99_first = p99;
        last_max = variation_pct(mx, max_first);
        last_p99 = variation_pct(p99, p99_first);
        worst_p99 = std::max(worst_p99, std::abs(last_p99));
        md << "| " << method << " | " << l << " | " << achieved[l] << " | " << fmt(mx) << " | "
           << fixed(last_max, 1) << " | " << fmt(p99) << " | " << fixed(last_p99, 1) << " | "
           << fixed(zeros, 3) << " |\n";
        per_level.add(std::to_string(l), Json()
                                             .add("vertices", achieved[l])
                                             .add("max", mx)
                                             .add("p99", p99)
                                             .add("max_variation_pct", last_max)
                                             .add("p99_variation_pct", last_p99)
                                             .add("zero_fraction", zeros));
      }
      summary << "| " << method << " | " << fixed(last_max, 1) << " | " << fixed(last_p99, 1)
              << " | " << fixed(worst_p99, 1) << " |\n";
      est_json.add(method, Json()
                               .add("levels", per_level)
                               .add("max_variation_pct", last_max)
                               .add("p99_variation_pct", last_p99)
                               .add("largest_abs_p99_variation_pct", worst_p99));
      const std::string file = names[m] + "_" + method + ".svg";
      plots.emplace_back(outputs.add(dir.file(file)),
                         histogram_svg(names[m] + ": " + method + " over the levels", values[k]));
    }
    md << summary.str()
       << "\nPaper (Fig. 11, Dyno 30K -> 5K): max of the proposed measure +17 %, M1 +200 %, "
          "M2 +50 %.\n\n";
    for (size_t k = 0; k < kAllMethods.size(); ++k) {
      const std::string method(method_name(kAllMethods[k]));
      md << "![" << method << "](" << names[m] << "_" << method << ".svg)\n";
    }
    md << "\n";
    meshes_json.add(names[m], Json()
                                  .add("path", inputs[m])
                                  .add("vertices", nv)
                                  .add("levels", levels_json)
                                  .add("estimators", est_json));
  }
  Json j;
  j.add("experiment", std::string("simplification"))
      .add("decimator", std::string("meshoptimizer meshopt_simplify"))
      .add("scale", ro.scale)
      .add("curvature_radius", rule == "scale" ? ro.scale / 2 : ro.curvature.radius)
      .add("radius_rule", rule)
      .add("meshes", meshes_json)
      .add("total_s", seconds_since(t_start))
      .add("version", std::string(ASPERITY_VERSION));
  write_text_file(tmp_json, j.str() + "\n");
  write_text_file(tmp_report, md.str());
  for (const auto& [tmp, svg] : plots) write_text_file(tmp, svg);
  outputs.commit();
  dir.keep();
  if (!quiet) std::fprintf(stderr, "asperity: simplification experiment -> %s\n", dir_path.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------
// estimators

int run_estimators(int argc, char** argv) {
  if (wants_help(argc, argv, 3)) return std::fputs(kEstimatorsHelp, stdout), 0;
  const Args args(argc, argv, 3,
                  {"-o", "--output", "--scale", "--radius-rule", "--curvature-radius", "--threads"},
                  {"--quiet"});
  const auto t_start = Clock::now();
  if (args.positional().size() != 1)
    throw UsageError(args.positional().empty() ? "missing MESH" : "expected one MESH");
  const std::string input = args.positional()[0];
  const std::string dir_path = output_dir(args);
  RoughnessOptions ro;
  ro.scale = args.number("--scale", 0.01, 1e-6, 0.25);
  const std::string rule = roughness_radius_options(args, ro);
  const bool quiet = args.flag("--quiet");
  apply_threads(args);
  OutputDir dir(dir_path);
  Outputs outputs({input});
  const std::string tmp_report = outputs.add(dir.file("report.md"));
  const std::string tmp_json = outputs.add(dir.file("results.json"));
  Progress progress(quiet);
  const Loaded in = load(input, quiet);
  const std::string name = mesh_names({input})[0];

  std::stringstream md;
  md << "# Estimators (Lavoue 2009, Fig. 10) on " << name << " (" << in.report.vertices
     << " vertices)\n\nlavoue2009 at eps = " << fmt(ro.scale) << " L, curvature radius rule "
     << rule
     << ". Maps: one PLY per estimator (property `roughness`, viridis clamped to the "
        "1st-99th percentiles).\n\n"
     << "| estimator | min | median | p90 | p99 | max | zero fraction | time (s) | map |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  Json est_json;
  std::vector<Eigen::VectorXd> all;
  for (size_t k = 0; k < kAllMethods.size(); ++k) {
    const std::string method(method_name(kAllMethods[k]));
    progress(("estimators: " + method).c_str(),
             static_cast<double>(k) / static_cast<double>(kAllMethods.size()));
    const auto t0 = Clock::now();
    const Eigen::VectorXd v = estimate(in.mesh, kAllMethods[k], ro);
    const double seconds = seconds_since(t0);
    const auto x = span_of(v);
    const double lo = v.size() ? v.minCoeff() : 0, hi = v.size() ? v.maxCoeff() : 0;
    const double zeros =
        v.size() ? static_cast<double>((v.array() == 0).count()) / static_cast<double>(v.size())
                 : 0;
    const std::vector<ScalarField> fields = {{"roughness", x}, {"quality", x}};
    write_ply(outputs.add(dir.file(method + ".ply")), in.mesh, fields, colorize(x));
    write_text_file(outputs.add(dir.file(method + "_hist.svg")),
                    histogram_svg(name + ": " + method, {{method, {x.begin(), x.end()}}}));
    md << "| " << method << " | " << fmt(lo) << " | " << fmt(percentile(x, 50)) << " | "
       << fmt(percentile(x, 90)) << " | " << fmt(percentile(x, 99)) << " | " << fmt(hi) << " | "
       << fixed(zeros, 3) << " | " << fixed(seconds, 2) << " | " << method << ".ply |\n";
    est_json.add(method, Json()
                             .add("map", method + ".ply")
                             .add("min", lo)
                             .add("median", percentile(x, 50))
                             .add("p90", percentile(x, 90))
                             .add("p99", percentile(x, 99))
                             .add("max", hi)
                             .add("zero_fraction", zeros)
                             .add("seconds", seconds));
    all.push_back(v);
  }
  // Rank agreement with lavoue2009: do the estimators find the same rough regions?
  md << "\nSpearman rank correlation with lavoue2009:\n\n| estimator | rho_s |\n|---|---|\n";
  const auto ranks = [](const Eigen::VectorXd& v) {
    std::vector<Eigen::Index> order(static_cast<size_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) order[static_cast<size_t>(i)] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return v[a] < v[b]; });
    Eigen::VectorXd r(v.size());
    for (size_t i = 0; i < order.size();) {  // ties get their mean rank
      size_t j = i;
      while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
      for (size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * static_cast<double>(i + j);
      i = j + 1;
    }
    return r;
  };
  const Eigen::VectorXd r0 = ranks(all[0]);
  Json corr_json;
  for (size_t k = 1; k < all.size(); ++k) {
    const Eigen::VectorXd rk = ranks(all[k]);
    const Eigen::ArrayXd a = r0.array() - r0.mean(), b = rk.array() - rk.mean();
    const double den = std::sqrt((a * a).sum() * (b * b).sum());
    const double c = den > 0 ? (a * b).sum() / den : 0;
    const std::string method(method_name(kAllMethods[k]));
    md << "| " << method << " | " << fixed(c, 3) << " |\n";
    corr_json.add(method, c);
  }
  md << "\n";
  for (const RoughnessMethod method : kAllMethods)
    md << "![" << method_name(method) << "](" << method_name(method) << "_hist.svg)\n";
  Json j;
  j.add("experiment", std::string("estimators"))
      .add("mesh", input)
      .add("vertices", in.report.vertices)
      .add("scale", ro.scale)
      .add("estimators", est_json)
      .add("spearman_with_lavoue2009", corr_json)
      .add("total_s", seconds_since(t_start))
      .add("version", std::string(ASPERITY_VERSION));
  write_text_file(tmp_json, j.str() + "\n");
  write_text_file(tmp_report, md.str());
  outputs.commit();
  dir.keep();
  if (!quiet) std::fprintf(stderr, "asperity: estimators experiment -> %s\n", dir_path.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------
// watermark

// Correlation (%) against attack level: one line per series over equally spaced levels.
std::string line_svg(const std::string& title, const std::string& x_label,
                     const std::vector<double>& levels, const std::vector<Series>& series) {
  const double W = 640, H = 360, left = 60, right = 190, top = 30, bottom = 44;
  double lo = 0, hi = 100;
  for (const auto& s : series)
    for (const double v : s.values) lo = std::min(lo, v), hi = std::max(hi, v);
  if (hi <= lo) hi = lo + 1;
  SvgWriter svg(static_cast<int>(W), static_cast<int>(H));
  const double pw = W - left - right, ph = H - top - bottom;
  const auto x_of = [&](size_t i) {
    return levels.size() < 2
               ? left + pw / 2
               : left + pw * static_cast<double>(i) / static_cast<double>(levels.size() - 1);
  };
  const auto y_of = [&](double v) { return top + ph - ph * (v - lo) / (hi - lo); };
  svg.text(W / 2, 18, title, 14, "middle");
  svg.line(left, top + ph, left + pw, top + ph, "black");
  svg.line(left, top, left, top + ph, "black");
  for (int t = 0; t <= 4; ++t) {
    const double v = lo + (hi - lo) * t / 4.0, y = y_of(v);
    svg.line(left - 4, y, left, y, "black");
    svg.text(left - 6, y + 4, fmt(v, 3), 10, "end");
  }
  for (size_t i = 0; i < levels.size(); ++i) {
    svg.line(x_of(i), top + ph, x_of(i), top + ph + 4, "black");
    svg.text(x_of(i), top + ph + 16, fmt(levels[i], 3), 10, "middle");
  }
  svg.text(left + pw / 2, H - 8, x_label, 11, "middle");
  svg.text(16, top + ph / 2, "correlation (%)", 11, "middle", -90);
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i < series[k].values.size() && i < levels.size(); ++i)
      pts.emplace_back(x_of(i), y_of(series[k].values[i]));
    const std::string colour = kSvgPalette[(2 * k) % 8];
    svg.polyline(pts, colour);
    const double ly = top + 10 + 18 * static_cast<double>(k);
    svg.line(left + pw + 12, ly - 4, left + pw + 32, ly - 4, colour, 3);
    svg.text(left + pw + 38, ly, series[k].label, 11);
  }
  return svg.str();
}

const char* kWatermarkExperimentHelp =
    R"(usage: asperity experiment watermark MESH... -o DIR [options]

Fig. 19 of Lavoue 2009: robustness of the spectral watermark (asperity watermark embed) with
the uniform strength alpha and the roughness-adaptive strength alpha_a (eq. 13). For every
mesh the roughness, the segmentation and the spectral basis are computed once; for every
scheme the RMS vertex displacement and the symmetric MSDM2 of the watermarked mesh (first
trial) are reported, and for every attack level (uniform noise U(-E, E), non-uniform scaling
[1 - S, 1 + S] per axis) the mean correlation (%) between embedded and extracted marks over
the trials (random 64-bit marks, keys and attack seeds drawn from --seed; each trial uses
the same attack seed for every scheme and level). Meshes must be manifold.

options:
  -o, --output DIR          output folder (required; created if missing)
  --trials N                trials per scheme and level [default 50]
  --noise E,E,...           noise amplitudes, fractions of L [default 0.001,0.002,0.005,0.01]
  --scaling S,S,...         non-uniform scaling amplitudes [default 0.01,0.05,0.1]
  --strength A              uniform alpha, L-units [default 0.001]
  --adaptive-strength A     adaptive alpha, L-units [default 0.0008]
  --equal-msdm2             add the adaptive scheme with alpha bisected (10 steps, first
                            trial's mark) so that its MSDM2 equals the uniform scheme's
  --seed S                  seed of marks, keys and attacks [default 1]
  --scale E                 roughness scale eps, fraction of L [default 0.01]
  --radius-rule RULE        curvature radius: scale (eps/2, default), auto (paper's
                            max(R, mean edge)) or fixed (R); see asperity roughness --help
  --curvature-radius R      R for auto and fixed, fraction of L [default 0.005]
  --regions K               VSA regions [default 15]
  --max-region N            largest region, vertices [default 300]
  --threads N               threads [default: all cores]
  --quiet                   no progress on stderr
)";

uint64_t mix_seed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed * 0x9e3779b97f4a7c15ULL + (stream + 1) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

struct WatermarkScheme {
  WatermarkScheme(std::string n, std::string l, bool a, double s)
      : name(std::move(n)), label(std::move(l)), adaptive(a), strength(s) {}
  std::string name, label;
  bool adaptive = false;
  double strength = 0;
  double rms = 0, msdm2 = 0, no_attack = 0;
  std::vector<double> noise, noise_std, scaling, scaling_std;  // mean / std correlation (%)
};

int run_watermark_experiment(int argc, char** argv) {
  if (wants_help(argc, argv, 3)) return std::fputs(kWatermarkExperimentHelp, stdout), 0;
  const Args args(argc, argv, 3,
                  {"-o", "--output", "--trials", "--noise", "--scaling", "--strength",
                   "--adaptive-strength", "--seed", "--scale", "--radius-rule",
                   "--curvature-radius", "--regions", "--max-region", "--threads"},
                  {"--equal-msdm2", "--quiet"});
  const auto t_start = Clock::now();
  const std::vector<std::string> inputs = args.positional();
  if (inputs.empty()) throw UsageError("missing MESH");
  const std::string dir_path = output_dir(args);
  const int trials = args.integer("--trials", 50, 1, 100000);
  const std::vector<double> noise =
      number_list("--noise", args.value("--noise").value_or("0.001,0.002,0.005,0.01"), 0, 1);
  const std::vector<double> scaling =
      number_list("--scaling", args.value("--scaling").value_or("0.01,0.05,0.1"), 0, 0.99);
  const double alpha = args.number("--strength", 0.001, 0, 1);
  const double alpha_a = args.number("--adaptive-strength", 0.0008, 0, 1);
  const bool equal_msdm2 = args.flag("--equal-msdm2");
  const auto seed = static_cast<uint64_t>(args.integer("--seed", 1, 0, 2147483647));
  RoughnessOptions ro;
  ro.scale = args.number("--scale", 0.01, 1e-6, 0.25);
  const std::string rule = roughness_radius_options(args, ro);
  SegmentationOptions so;
  so.regions = args.integer("--regions", 15, 1, 1000000);
  so.max_region_vertices = args.integer("--max-region", 300, 100, 100000);
  const bool quiet = args.flag("--quiet");
  apply_threads(args);
  OutputDir dir(dir_path);
  Outputs outputs(inputs);
  const std::string tmp_report = outputs.add(dir.file("report.md"));
  const std::string tmp_json = outputs.add(dir.file("results.json"));
  Progress progress(quiet);
  const auto names = mesh_names(inputs);

  // The paper's claim (Fig. 19): after noise 0.01, 84 % (adaptive 0.0008) vs 70 % (uniform).
  const double paper_level = 0.01;
  size_t paper_idx = 0;
  for (size_t l = 1; l < noise.size(); ++l)
    if (std::abs(noise[l] - paper_level) < std::abs(noise[paper_idx] - paper_level)) paper_idx = l;

  std::stringstream md;
  md << "# Watermark robustness experiment (Lavoue 2009, Fig. 19)\n\n"
     << "Ohbuchi's spectral watermark per roughness region; uniform alpha = " << fmt(alpha)
     << " L, adaptive alpha = " << fmt(alpha_a) << " L (eq. 13)"
     << (equal_msdm2 ? ", and the adaptive alpha at equal MSDM2 (10 bisection steps)" : "") << ". "
     << trials << " trials per scheme and level, seed " << seed
     << " (random 64-bit marks and keys per trial; one attack seed per trial shared by all "
        "schemes and levels). Roughness scale eps = "
     << fmt(ro.scale) << " L, curvature radius rule " << rule
     << ". RMS is the RMS vertex displacement (L) and MSDM2 the symmetric "
     << "MSDM2 of the first trial's watermarked mesh; correlations (%) are means over the "
        "trials (non-blind extraction).\n\n";
  std::stringstream summary;
  summary << "## Side by side with the paper (Fig. 19: noise " << fmt(paper_level) << ")\n\n"
          << "| mesh | noise E (L) | uniform " << fmt(alpha) << " | adaptive " << fmt(alpha_a)
          << (equal_msdm2 ? " | adaptive, eq. MSDM2" : "")
          << " | paper uniform 0.001 | paper adaptive 0.0008 |\n|---|---|---|---|"
          << (equal_msdm2 ? "---|" : "") << "---|---|\n";
  Json meshes_json;
  const size_t n_schemes = equal_msdm2 ? 3 : 2;
  const double n_steps = static_cast<double>(inputs.size() * (1 + n_schemes));
  double step = 0;
  for (size_t m = 0; m < inputs.size(); ++m) {
    const Loaded in = load(inputs[m], quiet);
    require_manifold(inputs[m], in.report, "the spectral watermark needs a manifold surface");
    const TriMesh& mesh = in.mesh;
    const double L = in.report.bbox.max_side();
    const auto rms_of = [&](const TriMesh& marked) {
      return std::sqrt((marked.V - mesh.V).squaredNorm() / static_cast<double>(mesh.V.rows())) / L;
    };
    progress(("watermark: analysis of " + names[m]).c_str(), step++ / n_steps);
    const Roughness r = compute_roughness(mesh, ro);
    warn_below_ring(inputs[m], r, ro.scale, quiet);
    const Segmentation seg = segment_by_roughness(mesh, span_of(r.roughness), so);
    const SpectralBasis basis(mesh, seg);
    const Eigen::VectorXd ratio =
        region_strengths(seg, r.roughness, {.strength = 1, .adaptive = true});

    std::vector<WatermarkScheme> schemes = {
        {"uniform", "uniform " + fmt(alpha), false, alpha},
        {"adaptive", "adaptive " + fmt(alpha_a), true, alpha_a}};
    const Mark mark0 = mark_from_key(mix_seed(seed, 0));
    const uint64_t key0 = mix_seed(seed, 1);
    const auto embed_with = [&](bool adaptive, double a, Mark bits, uint64_t key) {
      const Eigen::VectorXd s =
          region_strengths(seg, r.roughness, {.strength = a, .adaptive = adaptive});
      return TriMesh{embed_watermark(mesh, basis, bits, s, key), mesh.F};
    };
    const auto msdm2_of = [&](bool adaptive, double a) {
      return compute_msdm2(mesh, embed_with(adaptive, a, mark0, key0)).value;
    };
    if (equal_msdm2) {
      progress(("watermark: equal-MSDM2 bisection on " + names[m]).c_str(), step / n_steps);
      const double target = msdm2_of(false, alpha);
      double lo = 0, hi = std::max(2 * alpha, 1e-6);
      for (int k = 0; k < 8 && hi < 1 && msdm2_of(true, hi) < target; ++k)
        lo = hi, hi = std::min(1.0, 2 * hi);
      for (int k = 0; k < 10; ++k) {
        const double mid = 0.5 * (lo + hi);
        (msdm2_of(true, mid) < target ? lo : hi) = mid;
      }
      const double a_eq = 0.5 * (lo + hi);
      schemes.emplace_back("adaptive_eq_msdm2", "adaptive eq. MSDM2 " + fmt(a_eq, 3), true, a_eq);
    }
    for (auto& s : schemes) {
      progress(("watermark: " + names[m] + " " + s.label).c_str(), step++ / n_steps);
      const TriMesh first = embed_with(s.adaptive, s.strength, mark0, key0);
      s.rms = rms_of(first);
      s.msdm2 = compute_msdm2(mesh, first).value;
      std::vector<std::vector<double>> cn(noise.size()), cs(scaling.size());
      double no_attack = 0;
      for (int t = 0; t < trials; ++t) {
        const auto ut = static_cast<uint64_t>(t);
        const Mark bits = t == 0 ? mark0 : mark_from_key(mix_seed(seed, 3 * ut));
        const uint64_t key = t == 0 ? key0 : mix_seed(seed, 3 * ut + 1);
        const uint64_t attack_seed = mix_seed(seed, 3 * ut + 2);
        const TriMesh marked = t == 0 ? first : embed_with(s.adaptive, s.strength, bits, key);
        const auto corr = [&](const Positions& attacked) {
          return mark_correlation(
              bits, extract_watermark(mesh, TriMesh{attacked, mesh.F}, basis, key).bits);
        };
        no_attack += corr(marked.V);
        for (size_t l = 0; l < noise.size(); ++l)
          cn[l].push_back(corr(attack_noise(marked, noise[l], attack_seed)));
        for (size_t l = 0; l < scaling.size(); ++l)
          cs[l].push_back(corr(attack_scale_nonuniform(marked, scaling[l], attack_seed)));
      }
      s.no_attack = no_attack / trials;
      const auto mean_std = [](const std::vector<double>& v, std::vector<double>& mean,
                               std::vector<double>& sd) {
        double a = 0, b = 0;
        for (const double x : v) a += x;
        a /= static_cast<double>(v.size());
        for (const double x : v) b += (x - a) * (x - a);
        mean.push_back(a);
        sd.push_back(std::sqrt(b / static_cast<double>(v.size())));
      };
      for (const auto& v : cn) mean_std(v, s.noise, s.noise_std);
      for (const auto& v : cs) mean_std(v, s.scaling, s.scaling_std);
    }

    md << "## " << names[m] << " (" << in.report.vertices << " vertices, " << seg.regions()
       << " regions)\n\n"
       << "alpha_j / alpha of the adaptive scheme: " << fmt(ratio.size() ? ratio.minCoeff() : 0, 3)
       << " - " << fmt(ratio.size() ? ratio.maxCoeff() : 0, 3) << ".\n\n"
       << "| scheme | alpha (L) | RMS (L) | MSDM2 | no attack |";
    for (const double e : noise) md << " noise " << fmt(e) << " |";
    for (const double sc : scaling) md << " scaling " << fmt(sc) << " |";
    md << "\n|---|---|---|---|---|";
    for (size_t l = 0; l < noise.size() + scaling.size(); ++l) md << "---|";
    md << "\n";
    Json schemes_json;
    std::vector<Series> noise_series, scaling_series;
    for (const auto& s : schemes) {
      md << "| " << s.label << " | " << fmt(s.strength) << " | " << fmt(s.rms, 3) << " | "
         << fixed(s.msdm2, 3) << " | " << fixed(s.no_attack, 1) << " |";
      for (const double c : s.noise) md << " " << fixed(c, 1) << " |";
      for (const double c : s.scaling) md << " " << fixed(c, 1) << " |";
      md << "\n";
      Json nj, sj;
      for (size_t l = 0; l < noise.size(); ++l)
        nj.add(fmt(noise[l], 6),
               Json().add("mean_correlation", s.noise[l]).add("std_correlation", s.noise_std[l]));
      for (size_t l = 0; l < scaling.size(); ++l)
        sj.add(
            fmt(scaling[l], 6),
            Json().add("mean_correlation", s.scaling[l]).add("std_correlation", s.scaling_std[l]));
      schemes_json.add(s.name, Json()
                                   .add("adaptive", static_cast<int64_t>(s.adaptive))
                                   .add("strength", s.strength)
                                   .add("rms_displacement", s.rms)
                                   .add("msdm2", s.msdm2)
                                   .add("no_attack_correlation", s.no_attack)
                                   .add("noise", nj)
                                   .add("scaling", sj));
      noise_series.push_back({s.label, s.noise});
      scaling_series.push_back({s.label, s.scaling});
    }
    const std::string noise_svg = names[m] + "_noise.svg", scaling_svg = names[m] + "_scaling.svg";
    write_text_file(outputs.add(dir.file(noise_svg)),
                    line_svg(names[m] + ": correlation after noise", "noise amplitude E (L)", noise,
                             noise_series));
    write_text_file(outputs.add(dir.file(scaling_svg)),
                    line_svg(names[m] + ": correlation after non-uniform scaling",
                             "scaling amplitude S", scaling, scaling_series));
    md << "\n![noise](" << noise_svg << ")\n\n![scaling](" << scaling_svg << ")\n\n";
    summary << "| " << names[m] << " | " << fmt(noise[paper_idx]) << " | "
            << fixed(schemes[0].noise[paper_idx], 1) << " | "
            << fixed(schemes[1].noise[paper_idx], 1) << " | "
            << (equal_msdm2 ? fixed(schemes[2].noise[paper_idx], 1) + " | " : "") << "70 | 84 |\n";
    meshes_json.add(names[m], Json()
                                  .add("path", inputs[m])
                                  .add("vertices", in.report.vertices)
                                  .add("faces", in.report.faces)
                                  .add("bbox_side", L)
                                  .add("regions", static_cast<int64_t>(seg.regions()))
                                  .add("adaptive_ratio_min", ratio.size() ? ratio.minCoeff() : 0)
                                  .add("adaptive_ratio_max", ratio.size() ? ratio.maxCoeff() : 0)
                                  .add("schemes", schemes_json));
  }
  md << summary.str() << "\nThe paper's values are read from its Fig. 19 (its alpha units are "
     << "not stated; see docs/watermarking.md). The nearest measured noise level to "
     << fmt(paper_level) << " is used.\n";
  Json j;
  j.add("experiment", std::string("watermark"))
      .add("trials", static_cast<int64_t>(trials))
      .add("strength", alpha)
      .add("adaptive_strength", alpha_a)
      .add("equal_msdm2", static_cast<int64_t>(equal_msdm2))
      .add("seed", static_cast<int64_t>(seed))
      .add("scale", ro.scale)
      .add("paper_fig19",
           Json().add("noise", paper_level).add("uniform_0.001", 70.0).add("adaptive_0.0008", 84.0))
      .add("meshes", meshes_json)
      .add("total_s", seconds_since(t_start))
      .add("version", std::string(ASPERITY_VERSION));
  write_text_file(tmp_json, j.str() + "\n");
  write_text_file(tmp_report, md.str());
  outputs.commit();
  dir.keep();
  if (!quiet) std::fprintf(stderr, "asperity: watermark experiment -> %s\n", dir_path.c_str());
  return 0;
}

}  // namespace

int run_experiment(int argc, char** argv) {
  if (argc < 3 || std::string(argv[2]) == "--help" || std::string(argv[2]) == "-h") {
    if (argc < 3)
      throw UsageError(
          "missing experiment name (masking, simplification, estimators, watermark, compression)");
    return std::fputs(kExperimentHelp, stdout), 0;
  }
  const std::string name = argv[2];
  if (name == "masking") return run_masking(argc, argv);
  if (name == "simplification") return run_simplification(argc, argv);
  if (name == "estimators") return run_estimators(argc, argv);
  if (name == "watermark") return run_watermark_experiment(argc, argv);
  if (name == "compression") return run_compression_experiment(argc, argv);
  throw UsageError("unknown experiment '" + name +
                   "' (masking, simplification, estimators, watermark or compression)");
}

}  // namespace asperity::cli
