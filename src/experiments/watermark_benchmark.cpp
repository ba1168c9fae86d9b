#include "asperity/experiments/watermark_benchmark.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>
#include <unordered_set>

#include "asperity/applications/attacks.h"
#include "asperity/applications/registration.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/toolkit.h"
#include "asperity/experiments/charts.h"
#include "asperity/experiments/simplification.h"
#include "asperity/experiments/watermark.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "experiments/common.h"
#include "metrics/closest_point.h"

namespace asperity::experiments {
namespace {

struct BenchMeanStd {
  double mean = 0, sd = 0;
};
BenchMeanStd bench_mean_std(const std::vector<double>& v) {
  BenchMeanStd m;
  if (v.empty()) return m;
  for (const double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (const double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(m.sd / static_cast<double>(v.size()));
  return m;
}

// One attack of the benchmark: what it does to the marked mesh, and how the mark is then read
// (by index, after registration, or after resampling onto the original's vertices).
struct AttackSpec {
  std::string family, label;
  double level = 0;
  bool geometric = false;
  enum class Read { Index, Register, Resample } read = Read::Index;
  std::function<TriMesh(const TriMesh& marked, uint64_t seed)> apply;
};

std::string bench_pct(double x) {
  return fmt(100 * x, 3) + " %";
}

std::vector<AttackSpec> benchmark_attacks(const WatermarkBenchmarkOptions& o, double noise_unit) {
  using Read = AttackSpec::Read;
  std::vector<AttackSpec> a;
  a.push_back(
      {"similarity", "similarity", 0, true, Read::Register, [](const TriMesh& m, uint64_t s) {
         return TriMesh{attack_similarity(m, s), m.F};
       }});
  for (const double A : o.noise)
    a.push_back({"noise", "noise " + bench_pct(A), A, true, Read::Index,
                 [A, noise_unit](const TriMesh& m, uint64_t s) {
                   return TriMesh{attack_noise(m, A * noise_unit, s), m.F};
                 }});
  const double lambda = o.smoothing_lambda;
  for (const int n : o.smoothing)
    a.push_back({"smoothing", "smoothing " + std::to_string(n), static_cast<double>(n), true,
                 Read::Index, [n, lambda](const TriMesh& m, uint64_t) {
                   return TriMesh{attack_smooth(m, n, lambda), m.F};
                 }});
  for (const int b : o.quantization)
    a.push_back({"quantization", "quantization " + std::to_string(b), static_cast<double>(b), true,
                 Read::Index, [b](const TriMesh& m, uint64_t) {
                   return TriMesh{attack_quantize(m, b), m.F};
                 }});
  if (o.subdivision)
    for (const auto& [name, scheme] :
         {std::pair{"midpoint", SubdivisionScheme::Midpoint},
          std::pair{"sqrt3", SubdivisionScheme::Sqrt3}, std::pair{"loop", SubdivisionScheme::Loop}})
      a.push_back({"subdivision", std::string("subdivision ") + name, 1, false, Read::Resample,
                   // A copy: clang refuses to capture a structured binding.
                   [s = scheme](const TriMesh& m, uint64_t) { return attack_subdivide(m, s); }});
  for (const double e : o.simplification)
    a.push_back({"simplification", "simplification " + bench_pct(e), e, false, Read::Resample,
                 [e](const TriMesh& m, uint64_t) {
                   const auto target = static_cast<int64_t>(
                       std::llround((1 - e) * static_cast<double>(m.V.rows())));
                   return simplify_to(m, std::max<int64_t>(4, target)).mesh;
                 }});
  for (const double c : o.cropping)
    a.push_back({"cropping", "cropping " + bench_pct(c), c, false, Read::Resample,
                 [c](const TriMesh& m, uint64_t) { return attack_crop(m, c); }});
  return a;
}

void check_bench_options(const WatermarkBenchmarkOptions& o) {
  const auto fail = [](const std::string& m) { throw InvalidInput("watermark-benchmark: " + m); };
  if (o.trials < 1) fail("trials must be >= 1");
  for (const double A : o.noise)
    if (!(A >= 0 && A <= 1)) fail("noise levels must be in [0, 1]");
  for (const int n : o.smoothing)
    if (n < 0) fail("smoothing iterations must be >= 0");
  if (!(o.smoothing_lambda > 0 && o.smoothing_lambda <= 1)) fail("lambda must be in (0, 1]");
  for (const int b : o.quantization)
    if (b < 1 || b > 30) fail("quantization bits must be in [1, 30]");
  for (const double e : o.simplification)
    if (!(e >= 0 && e < 1)) fail("simplification fractions must be in [0, 1)");
  for (const double c : o.cropping)
    if (!(c >= 0 && c < 1)) fail("cropping fractions must be in [0, 1)");
  if (!(o.mrms_bound > 0 && o.mrms_bound < 0.1)) fail("the MRMS bound must be in (0, 0.1)");
  if (!(o.msdm_bound > 0 && o.msdm_bound < 1)) fail("the MSDM bound must be in (0, 1)");
  if (o.calibration_steps < 1 || o.calibration_steps > 40) fail("calibration steps: 1-40");
  if (!(o.resample_distance > 0)) fail("the resampling distance must be > 0");
}

}  // namespace

const std::vector<PublishedRow>& published_venus_rows() {
  // https://projet.liris.cnrs.fr/meshben/results_venus.html, Table 2 (Cho et al. 2007 and Wang
  // et al.'s volume-moment scheme; columns: perceptual Cho, Wang, geometric Cho, Wang).
  static const std::vector<PublishedRow> rows = {
      {"similarity", 0, 0, 0, 0, 0},
      {"noise", 0.0005, 0.01, 0, 0, 0.02},
      {"noise", 0.001, 0.03, 0.01, 0.01, 0.15},
      {"noise", 0.003, 0.13, 0.08, 0.10, 0.29},
      {"noise", 0.005, 0.28, 0.16, 0.24, 0.40},
      {"smoothing", 5, 0.10, 0, 0.06, 0.06},
      {"smoothing", 10, 0.23, 0.01, 0.16, 0.18},
      {"smoothing", 30, 0.38, 0.07, 0.34, 0.39},
      {"smoothing", 50, 0.45, 0.14, 0.42, 0.51},
      {"quantization", 11, 0, 0, 0, 0.01},
      {"quantization", 10, 0.04, 0.01, 0.02, 0.17},
      {"quantization", 9, 0.14, 0.01, 0.06, 0.27},
      {"quantization", 8, 0.26, 0.05, 0.18, 0.39},
      {"quantization", 7, 0.46, 0.17, 0.41, 0.53},
      {"subdivision midpoint", 1, 0.04, 0, 0.02, 0},
      {"subdivision sqrt3", 1, 0.14, 0, 0.09, 0.01},
      {"subdivision loop", 1, 0.16, 0, 0.09, 0.01},
      {"mean", 0, 0.18, 0.05, 0.14, 0.24},
  };
  return rows;
}

Positions resample_onto(const TriMesh& original, const TriMesh& attacked, double max_distance) {
  const double L = bounding_box(original).max_side();
  const double limit = max_distance * L;
  Positions out = original.V;
  if (attacked.F.rows() == 0) return out;
  // A face with a point within `limit` of p has every corner within limit + its longest side:
  // voxels of that size holding the attacked corners rule out, in O(1), the queries with
  // nothing near (the cut-off part of a cropped mesh), which the ring search of the grid would
  // otherwise widen until it met the far surface.
  double side = 0;
  for (Eigen::Index f = 0; f < attacked.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      side = std::max(
          side,
          (attacked.V.row(attacked.F(f, k)) - attacked.V.row(attacked.F(f, (k + 1) % 3))).norm());
  const double voxel = limit + side;
  const Eigen::RowVector3d origin = attacked.V.colwise().minCoeff();
  const auto key = [&](const Eigen::RowVector3d& p, int dx, int dy, int dz) {
    const auto c = [&](int k, int d) {
      return static_cast<int64_t>(std::floor((p[k] - origin[k]) / voxel)) + d + (1 << 20);
    };
    return (c(0, dx) << 42) | (c(1, dy) << 21) | c(2, dz);
  };
  std::unordered_set<int64_t> occupied;
  for (Eigen::Index f = 0; f < attacked.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) occupied.insert(key(attacked.V.row(attacked.F(f, k)), 0, 0, 0));
  const detail::ClosestFaceGrid grid(attacked, 2 * mean_face_side_length(attacked));
  for (Eigen::Index v = 0; v < out.rows(); ++v) {
    bool near = false;
    for (int dx = -1; dx <= 1 && !near; ++dx)
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dz = -1; dz <= 1 && !near; ++dz)
          near = occupied.count(key(original.V.row(v), dx, dy, dz)) > 0;
    if (!near) continue;
    const detail::ClosestFacePoint p = grid.nearest(original.V.row(v).transpose());
    if (p.face >= 0 && p.distance2 <= limit * limit) out.row(v) = p.point.transpose();
  }
  return out;
}

WatermarkBenchmarkResult run_watermark_benchmark(const std::vector<ExperimentInput>& inputs,
                                                 const WatermarkBenchmarkOptions& o,
                                                 const ExperimentHooks& hooks) {
  check_bench_options(o);
  const auto t_start = std::chrono::steady_clock::now();
  WatermarkBenchmarkResult result;
  result.options = o;
  const double n_steps = static_cast<double>(inputs.size() * 5);
  double step = 0;
  for (const ExperimentInput& in : inputs) {
    require_manifold(in.report, in.path, "the spectral watermark needs a manifold surface");
    const TriMesh& mesh = in.mesh;
    BenchmarkMesh out = describe<BenchmarkMesh>(in);
    const BoundingBox box = in.report.bbox;
    out.bbox_diagonal = (box.max - box.min).norm();
    const Eigen::RowVector3d centroid = mesh.V.colwise().mean();
    out.centre_distance = (mesh.V.rowwise() - centroid).rowwise().norm().mean();
    const double L = out.bbox_side;
    progress(hooks, "watermark-benchmark: analysis of " + in.name, step++ / n_steps);
    const WatermarkAnalysis analysis = analyse_for_watermark(in, o.roughness, o.segmentation);
    if (hooks.roughness) hooks.roughness(in.path, analysis.roughness);
    const Segmentation& seg = analysis.segmentation;
    const SpectralBasis& basis = *analysis.basis;
    out.regions = seg.regions();
    const auto embed = [&](bool adaptive, double a, Mark bits, uint64_t key) {
      const Eigen::VectorXd s = region_strengths(seg, analysis.roughness.roughness,
                                                 {.strength = a, .adaptive = adaptive});
      return TriMesh{embed_watermark(mesh, basis, bits, s, key), mesh.F};
    };
    const auto mrms_of = [&](const TriMesh& marked) {
      const SurfaceDistance d =
          surface_distance(mesh, marked, {.samples_per_vertex = o.samples_per_vertex});
      return d.rms() * L / out.bbox_diagonal;
    };
    const auto msdm_of = [&](const TriMesh& marked) { return compute_msdm(in, marked).value; };
    // Noise amplitude A is relative to the mean centre distance; attack_noise takes L-units.
    const std::vector<AttackSpec> attacks = benchmark_attacks(o, out.centre_distance / L);

    const Mark mark0 = mark_from_key(trial_seed(o.seed, 0));
    const uint64_t key0 = trial_seed(o.seed, 1);
    for (const char* protocol : {"geometric", "perceptual"}) {
      const bool geometric_protocol = std::string(protocol) == "geometric";
      for (const bool adaptive : {false, true}) {
        BenchmarkScheme s;
        s.protocol = protocol;
        s.name = adaptive ? "adaptive" : "uniform";
        progress(hooks, "watermark-benchmark: " + in.name + " " + s.protocol + " " + s.name,
                 step++ / n_steps);
        // The strongest mark the bound allows, on trial 0's mark (both measures grow with alpha).
        const auto measure = [&](double a) {
          const TriMesh m = embed(adaptive, a, mark0, key0);
          return geometric_protocol ? mrms_of(m) : msdm_of(m);
        };
        const double bound = geometric_protocol ? o.mrms_bound : o.msdm_bound;
        // Both measures are close to linear in alpha for small marks: the first guess
        // scales a probe, the bracket [0, 2 guess] is then halved (and widened if short).
        const double probe = 1e-3, guess = probe * bound / std::max(measure(probe), 1e-12);
        s.strength =
            bisect_increasing(measure, bound, std::min(1.0, 2 * guess), o.calibration_steps, 12, 1)
                .lo;
        std::vector<double> mrms, msdm, no_attack, trial_means(static_cast<size_t>(o.trials), 0);
        std::vector<std::vector<double>> ber(attacks.size()), corr(attacks.size());
        for (int t = 0; t < o.trials; ++t) {
          const auto ut = static_cast<uint64_t>(t);
          const Mark bits = mark_from_key(trial_seed(o.seed, 3 * ut));
          const uint64_t key = trial_seed(o.seed, 3 * ut + 1);
          const uint64_t attack_seed = trial_seed(o.seed, 3 * ut + 2);
          const TriMesh marked = embed(adaptive, s.strength, bits, key);
          mrms.push_back(mrms_of(marked));
          msdm.push_back(msdm_of(marked));
          if (t == 0) s.msdm2 = compute_msdm2(in, marked).value;
          const auto read = [&](const Positions& suspect) {
            return extract_watermark(mesh, TriMesh{suspect, mesh.F}, basis, key).bits;
          };
          no_attack.push_back(bit_error_rate(bits, read(marked.V)));
          int geometric_count = 0;
          for (size_t k = 0; k < attacks.size(); ++k) {
            const AttackSpec& a = attacks[k];
            const TriMesh attacked = a.apply(marked, attack_seed);
            Positions suspect;
            if (a.read == AttackSpec::Read::Index) suspect = attacked.V;
            if (a.read == AttackSpec::Read::Register) suspect = register_similarity(mesh, attacked);
            if (a.read == AttackSpec::Read::Resample)
              suspect = resample_onto(mesh, attacked, o.resample_distance);
            const Mark got = read(suspect);
            ber[k].push_back(bit_error_rate(bits, got));
            corr[k].push_back(mark_correlation(bits, got));
            if (a.geometric) {
              trial_means[static_cast<size_t>(t)] += ber[k].back();
              ++geometric_count;
            }
          }
          if (geometric_count) trial_means[static_cast<size_t>(t)] /= geometric_count;
        }
        const BenchMeanStd r = bench_mean_std(mrms), d = bench_mean_std(msdm);
        s.mrms = r.mean, s.mrms_std = r.sd, s.msdm = d.mean, s.msdm_std = d.sd;
        s.no_attack_ber = bench_mean_std(no_attack).mean;
        for (size_t k = 0; k < attacks.size(); ++k) {
          const BenchMeanStd b = bench_mean_std(ber[k]), c = bench_mean_std(corr[k]);
          s.attacks.push_back({attacks[k].family, attacks[k].label, attacks[k].level,
                               attacks[k].geometric, b.mean, b.sd, c.mean, c.sd});
        }
        s.geometric_mean_per_trial = trial_means;
        const BenchMeanStd g = bench_mean_std(trial_means);
        s.geometric_mean = g.mean, s.geometric_mean_std = g.sd;
        out.schemes.push_back(std::move(s));
      }
    }
    result.meshes.push_back(std::move(out));
  }
  result.seconds = seconds_since(t_start);
  return result;
}

namespace {

// BER against the level of one attack family, one line per protocol and scheme.
std::string ber_chart(const BenchmarkMesh& m, const std::string& family,
                      const std::string& x_label) {
  std::vector<PlotSeries> series;
  for (const BenchmarkScheme& s : m.schemes) {
    PlotSeries p{s.protocol + " " + s.name, {}, false, ""};
    for (const BenchmarkAttack& a : s.attacks)
      if (a.family == family)
        p.points.emplace_back(family == "noise" ? 100 * a.level : a.level, a.ber);
    series.push_back(std::move(p));
  }
  return line_chart_svg(m.name + ": BER after " + family, x_label, "BER", series);
}

const BenchmarkScheme* find_bench_scheme(const BenchmarkMesh& m, const std::string& protocol,
                                         const std::string& name) {
  for (const BenchmarkScheme& s : m.schemes)
    if (s.protocol == protocol && s.name == name) return &s;
  return nullptr;
}

}  // namespace

Report watermark_benchmark_report(const WatermarkBenchmarkResult& result) {
  const WatermarkBenchmarkOptions& o = result.options;
  std::stringstream md;
  md << "# Watermarking benchmark (Wang, Lavoue, Denis, Baskurt, SMI 2010)\n\n"
     << "Spectral watermark per roughness region, 64 bits, non-blind extraction (the original "
        "is needed). Geometric protocol: alpha set so that MRMS = "
     << bench_pct(o.mrms_bound)
     << " of the bounding-box diagonal; perceptual protocol: alpha set so that MSDM = "
     << fmt(o.msdm_bound) << " (bisection, " << o.calibration_steps
     << " steps, on trial 0's mark). " << o.trials << " trials, seed " << o.seed
     << ". Noise A is relative to the mean vertex distance to the centroid; smoothing "
        "lambda = "
     << fmt(o.smoothing_lambda)
     << "; subdivision, simplification and cropping are read after resampling the original's "
        "vertices onto the attacked surface (distance limit "
     << fmt(o.resample_distance)
     << " L). Attack cells: mean BER over the trials +- its standard deviation, and in "
        "parentheses the mean correlation (%) of the extracted and embedded marks.\n\n";
  Report files;
  Json meshes_json;
  for (const BenchmarkMesh& m : result.meshes) {
    md << "## " << m.name << " (" << m.vertices << " vertices, " << m.regions << " regions)\n\n";
    std::vector<std::string> head = {"attack"};
    for (const BenchmarkScheme& s : m.schemes) head.push_back(s.protocol + " " + s.name);
    md << markdown_header(head);
    const auto row_of = [&](const std::string& label, auto&& cell) {
      std::vector<std::string> row = {label};
      for (const BenchmarkScheme& s : m.schemes) row.push_back(cell(s));
      md << markdown_row(row);
    };
    row_of("alpha (L)", [](const BenchmarkScheme& s) { return fmt(s.strength, 3); });
    row_of("MRMS (% bbd)", [](const BenchmarkScheme& s) {
      return fmt(100 * s.mrms, 3) + " +- " + fmt(100 * s.mrms_std, 2);
    });
    row_of("MSDM", [](const BenchmarkScheme& s) {
      return fixed(s.msdm, 3) + " +- " + fixed(s.msdm_std, 3);
    });
    row_of("MSDM2 (trial 0)", [](const BenchmarkScheme& s) { return fixed(s.msdm2, 3); });
    row_of("no attack", [](const BenchmarkScheme& s) { return fixed(s.no_attack_ber, 3); });
    for (size_t k = 0; k < m.schemes.front().attacks.size(); ++k)
      row_of(m.schemes.front().attacks[k].label, [k](const BenchmarkScheme& s) {
        const BenchmarkAttack& x = s.attacks[k];
        return fixed(x.ber, 3) + " +- " + fixed(x.ber_std, 3) + " (" + fixed(x.correlation, 0) +
               ")";
      });
    row_of("mean, geometric attacks", [](const BenchmarkScheme& s) {
      return fixed(s.geometric_mean, 3) + " +- " + fixed(s.geometric_mean_std, 3);
    });
    // The paired margin (same marks, keys and attack seeds) at equal MSDM.
    const BenchmarkScheme *u = find_bench_scheme(m, "perceptual", "uniform"),
                          *a = find_bench_scheme(m, "perceptual", "adaptive");
    if (u && a) {
      std::vector<double> diff;
      for (size_t t = 0; t < u->geometric_mean_per_trial.size(); ++t)
        diff.push_back(u->geometric_mean_per_trial[t] - a->geometric_mean_per_trial[t]);
      const BenchMeanStd d = bench_mean_std(diff);
      md << "\nPerceptual protocol (equal MSDM): mean geometric BER uniform minus adaptive = "
         << fixed(d.mean, 4) << " +- " << fixed(d.sd, 4) << " over the trials (positive: the "
         << "adaptive strength wins).\n";
    }
    Json schemes_json;
    for (const BenchmarkScheme& s : m.schemes) {
      Json att;
      for (const BenchmarkAttack& x : s.attacks)
        att.add(x.label, Json()
                             .add("family", x.family)
                             .add("level", x.level)
                             .add("ber", x.ber)
                             .add("ber_std", x.ber_std)
                             .add("correlation", x.correlation)
                             .add("correlation_std", x.correlation_std));
      schemes_json.add(s.protocol + "_" + s.name,
                       Json()
                           .add("strength", s.strength)
                           .add("mrms_bbd", s.mrms)
                           .add("mrms_bbd_std", s.mrms_std)
                           .add("msdm", s.msdm)
                           .add("msdm_std", s.msdm_std)
                           .add("msdm2", s.msdm2)
                           .add("no_attack_ber", s.no_attack_ber)
                           .add("geometric_mean_ber", s.geometric_mean)
                           .add("geometric_mean_ber_std", s.geometric_mean_std)
                           .add("attacks", att));
    }
    meshes_json.add(m.name, Json()
                                .add("path", m.path)
                                .add("vertices", m.vertices)
                                .add("faces", m.faces)
                                .add("bbox_diagonal", m.bbox_diagonal)
                                .add("centre_distance", m.centre_distance)
                                .add("regions", m.regions)
                                .add("schemes", schemes_json));
    for (const auto& [family, x] :
         {std::pair{"noise", "noise A (% of the mean centre distance)"},
          std::pair{"smoothing", "iterations"}, std::pair{"quantization", "bits"}}) {
      const std::string file = m.name + "_" + family + ".svg";
      files.push_back({file, ber_chart(m, family, x)});
      md << "\n![" << family << "](" << file << ")\n";
    }
    md << "\n";
  }
  md << "## Published Venus rows (perceptual protocol: Cho, Wang; geometric: Cho, Wang)\n\n"
     << "From https://projet.liris.cnrs.fr/meshben/results_venus.html (mean of 5 trials, 64 "
        "bits; both schemes are blind).\n\n"
     << markdown_header({"attack", "level", "Cho (P)", "Wang (P)", "Cho (G)", "Wang (G)"});
  for (const PublishedRow& r : published_venus_rows())
    md << markdown_row({r.attack, fmt(r.level), fixed(r.cho, 2), fixed(r.wang, 2),
                        fixed(r.cho_geometric, 2), fixed(r.wang_geometric, 2)});
  Json j;
  j.add("experiment", std::string("watermark-benchmark"))
      .add("trials", static_cast<int64_t>(o.trials))
      .add("mrms_bound", o.mrms_bound)
      .add("msdm_bound", o.msdm_bound)
      .add("smoothing_lambda", o.smoothing_lambda)
      .add("resample_distance", o.resample_distance)
      .add("seed", static_cast<int64_t>(o.seed))
      .add("scale", o.roughness.scale)
      .add("meshes", meshes_json);
  return make_report(md.str(), j, result.seconds, std::move(files));
}

}  // namespace asperity::experiments
