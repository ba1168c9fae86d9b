// End-to-end runs of `asperity experiment masking|simplification|estimators|watermark` through
// the CLI binary on small procedural meshes: the outputs exist, results.json parses and holds
// the figures, and those figures have the properties the experiments are about. Then the
// experiments layer in-process: result structs, Spearman, the bisection, the report writers.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/json.h"
#include "asperity/experiments/estimators.h"
#include "asperity/experiments/masking.h"
#include "asperity/experiments/simplification.h"
#include "asperity/experiments/watermark.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/estimators.h"
#include "asperity/roughness/roughness.h"
#include "cli_runner.h"
#include "flat_json.h"
#include "plain_stats.h"
#include "shapes.h"

namespace asperity {
namespace {
namespace fs = std::filesystem;

using Result = test_support::CliResult;
Result run(const std::string& args) {
  return test_support::run_cli(args);
}
using test_support::FlatJson;
using test_support::slurp;

// A sphere of diameter 1 (L = 1) whose cap z > 0.1 carries bumps: the rough class of the
// masking corpus is the cap, the smooth class the rest.
TriMesh bumpy_cap_sphere(int n) {
  TriMesh m = shapes::geodesic_sphere(n, 0.5);
  shapes::displace(
      m, 0.01, shapes::bump_field(0.12, 3), [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0.1; });
  return m;
}

class Experiment : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("asperity_exp_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(Experiment, HelpAndUsageErrors) {
  for (const char* args :
       {"experiment --help", "experiment masking --help", "experiment simplification --help",
        "experiment estimators --help", "experiment watermark --help"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 0) << args;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << args;
  }
  write_mesh(path("s.off"), shapes::geodesic_sphere(4, 0.5));
  const std::string in = path("s.off"), out = path("out");
  for (const std::string& args : std::vector<std::string>{
           "experiment", "experiment frobnicate", "experiment masking " + in,
           "experiment masking -o " + out,
           "experiment masking " + in + " -o " + out + " --levels 0.001,x",
           "experiment simplification " + in + " -o " + out + " --targets 10 --fractions 0.5",
           "experiment estimators " + in + " " + in + " -o " + out,
           "experiment watermark " + in + " -o " + out + " --noise 0.001,x",
           "experiment watermark " + in + " -o " + out + " --trials 0",
           "experiment estimators " + path("missing.off") + " -o " + out}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("error"), std::string::npos) << args;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(out)) << "a failed run left its output folder behind";
}

// Table I in miniature: at equal RMS vertex displacement, noise on the bumpy cap is judged
// less visible by MSDM than the same RMS on the smooth part.
TEST_F(Experiment, MaskingRoughNoiseIsLessVisible) {
  write_mesh(path("sphere.off"), bumpy_cap_sphere(16));
  const Result r = run("experiment masking " + path("sphere.off") + " -o " + path("out") +
                       " --scale 0.05 --levels 0.001,0.002 --seed 3 --samples 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const char* f : {"report.md", "results.json", "msdm.svg", "msdm2.svg"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  EXPECT_NE(slurp(path("out/msdm.svg")).find("<svg"), std::string::npos);
  EXPECT_NE(slurp(path("out/report.md")).find("| sphere |"), std::string::npos);
  const FlatJson j(slurp(path("out/results.json")));
  EXPECT_EQ(j.text("experiment"), "masking");
  const std::string m = "meshes/sphere/";
  EXPECT_EQ(j.number(m + "vertices"), 2562);
  const double rough = j.number(m + "classes/rough"), smooth = j.number(m + "classes/smooth");
  EXPECT_GT(rough, 0);
  EXPECT_GT(smooth, 0);
  EXPECT_EQ(rough + smooth, 2562);
  for (const char* level : {"0.001", "0.002"}) {
    const std::string p = m + "levels/" + level + "/";
    for (const char* key :
         {"noised_vertices", "amplitude", "achieved_rms", "rms_surface", "msdm", "msdm2"}) {
      EXPECT_TRUE(j.has(p + "rough/" + key)) << p << key;
      EXPECT_TRUE(j.has(p + "smooth/" + key)) << p << key;
    }
    const double rms_r = j.number(p + "rough/achieved_rms");
    const double rms_s = j.number(p + "smooth/achieved_rms");
    EXPECT_NEAR(rms_r, std::stod(level), 0.01 * std::stod(level));
    EXPECT_NEAR(rms_r, rms_s, 0.01 * rms_s);
    EXPECT_EQ(j.number(p + "rough/noised_vertices"), rough);
    EXPECT_EQ(j.number(p + "smooth/noised_vertices"), smooth);
    EXPECT_LT(j.number(p + "rough/msdm"), j.number(p + "smooth/msdm")) << level;
    EXPECT_EQ(j.number(p + "masking_msdm"), 1) << level;
    EXPECT_GT(j.number(p + "rough/rms_surface"), 0);
  }
}

// Fig. 11 in miniature: the achieved vertex counts follow the decreasing targets and every
// estimator gets its max, p99 and variations on every level.
TEST_F(Experiment, SimplificationFollowsTheTargets) {
  write_mesh(path("sphere.off"), bumpy_cap_sphere(20));
  const Result r = run("experiment simplification " + path("sphere.off") + " -o " + path("out") +
                       " --scale 0.05 --targets 3000,1500,600 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const FlatJson j(slurp(path("out/results.json")));
  EXPECT_EQ(j.text("experiment"), "simplification");
  const std::string m = "meshes/sphere/";
  double previous = j.number(m + "vertices");
  EXPECT_EQ(previous, 4002);
  const int targets[] = {3000, 1500, 600};
  for (int l = 0; l < 3; ++l) {
    const std::string p = m + "levels/" + std::to_string(l) + "/";
    const double v = j.number(p + "vertices");
    EXPECT_LT(v, previous) << l;
    EXPECT_EQ(j.number(p + "requested"), targets[l]);
    EXPECT_NEAR(v, targets[l], 0.05 * targets[l]) << l;
    EXPECT_GT(j.number(p + "curvature_radius"), 0);
    previous = v;
  }
  for (const char* method : {"lavoue2009", "gl", "m1", "m2", "curvature-variance", "fmpd"}) {
    const std::string p = m + "estimators/" + method + "/";
    EXPECT_EQ(j.number(p + "levels/0/max_variation_pct"), 0) << method;
    EXPECT_TRUE(j.has(p + "levels/2/p99")) << method;
    EXPECT_TRUE(j.has(p + "p99_variation_pct")) << method;
    EXPECT_GT(j.number(p + "levels/2/max"), 0) << method;
    EXPECT_TRUE(fs::exists(dir_ / "out" / ("sphere_" + std::string(method) + ".svg"))) << method;
  }
  EXPECT_NE(slurp(path("out/report.md")).find("max variation"), std::string::npos);
}

// Fig. 10: one PLY map per estimator, on the input's vertices, with the roughness property.
// Each map holds the values of that estimator computed here in-process on the same file (to
// float precision), and results.json summarises those values (min, p99, max, zero fraction
// recomputed here from them, 9 significant digits).
// The exact zeros on the smooth part need the paper's rule (rho >= h): this sphere's mean
// edge h is about eps = 0.05 L, so the default rho = eps/2 = h/2 sees only the incident edges
// and the triangulation leaves small non-zero R on the smooth part.
TEST_F(Experiment, EstimatorsWriteOneMapEach) {
  write_mesh(path("sphere.off"), bumpy_cap_sphere(12));
  const Result r = run("experiment estimators " + path("sphere.off") + " -o " + path("out") +
                       " --scale 0.05 --radius-rule auto --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const FlatJson j(slurp(path("out/results.json")));
  EXPECT_EQ(j.text("experiment"), "estimators");
  const TriMesh mesh = read_mesh(path("sphere.off"));
  EstimatorOptions options;
  options.lavoue2009.scale = 0.05;
  options.lavoue2009.radius_rule = RoughnessRadiusRule::AtLeastMeanEdge;
  for (const char* method : {"lavoue2009", "gl", "m1", "m2", "curvature-variance", "fmpd"}) {
    const std::string ply = path("out/" + std::string(method) + ".ply");
    ASSERT_TRUE(fs::exists(ply)) << method;
    const MeshWithFields map = read_mesh_with_fields(ply);
    EXPECT_EQ(map.mesh.V.rows(), 1442) << method;
    EXPECT_TRUE(fs::exists(path("out/" + std::string(method) + "_hist.svg"))) << method;
    const Eigen::VectorXd want = estimate_roughness(mesh, parse_method(method), options);
    const std::vector<double>& stored = test_support::field_values(map, "roughness");
    ASSERT_EQ(static_cast<Eigen::Index>(stored.size()), want.size()) << method;
    std::vector<double> values(want.data(), want.data() + want.size());
    for (size_t v = 0; v < values.size(); ++v)
      EXPECT_EQ(stored[v], static_cast<double>(static_cast<float>(values[v])))
          << method << " vertex " << v;
    const std::string p = "estimators/" + std::string(method) + "/";
    const double zeros = static_cast<double>(std::count(values.begin(), values.end(), 0.0));
    for (const auto& [key, value] :
         {std::pair{"min", *std::min_element(values.begin(), values.end())},
          std::pair{"p99", test_support::plain_percentile(values, 99)},
          std::pair{"max", *std::max_element(values.begin(), values.end())},
          std::pair{"zero_fraction", zeros / static_cast<double>(values.size())}})
      EXPECT_NEAR(j.number(p + key), value, 1e-8 * std::abs(value)) << method << " " << key;
  }
  // lavoue2009 is 0 on the smooth part of the sphere and positive on the bumps.
  EXPECT_GT(j.number("estimators/lavoue2009/zero_fraction"), 0.2);
  EXPECT_GT(j.number("estimators/lavoue2009/max"), 0);
}

// Fig. 19 in miniature: the mark survives no attack exactly with both schemes, correlations
// are correlations, and stronger noise does not help the uniform scheme.
TEST_F(Experiment, WatermarkCorrelationFallsWithNoise) {
  write_mesh(path("sphere.off"), bumpy_cap_sphere(12));
  const Result r = run("experiment watermark " + path("sphere.off") + " -o " + path("out") +
                       " --scale 0.05 --trials 3 --noise 0.002,0.05 --scaling 0.05 --seed 4 "
                       "--quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const char* f : {"report.md", "results.json", "sphere_noise.svg", "sphere_scaling.svg"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  EXPECT_NE(slurp(path("out/sphere_noise.svg")).find("<polyline"), std::string::npos);
  EXPECT_NE(slurp(path("out/report.md")).find("| sphere |"), std::string::npos);
  const FlatJson j(slurp(path("out/results.json")));
  EXPECT_EQ(j.text("experiment"), "watermark");
  EXPECT_EQ(j.number("trials"), 3);
  const std::string m = "meshes/sphere/";
  EXPECT_EQ(j.number(m + "vertices"), 1442);
  EXPECT_GT(j.number(m + "regions"), 1);
  for (const char* scheme : {"uniform", "adaptive"}) {
    const std::string p = m + "schemes/" + scheme + "/";
    EXPECT_EQ(j.number(p + "no_attack_correlation"), 100) << scheme;
    EXPECT_GT(j.number(p + "rms_displacement"), 0) << scheme;
    EXPECT_GT(j.number(p + "msdm2"), 0) << scheme;
    for (const std::string level : {"noise/0.002/", "noise/0.05/", "scaling/0.05/"}) {
      const double c = j.number(p + level + "mean_correlation");
      EXPECT_GE(c, -100) << scheme << " " << level;
      EXPECT_LE(c, 100) << scheme << " " << level;
      EXPECT_TRUE(j.has(p + level + "std_correlation")) << scheme << " " << level;
    }
  }
  const std::string u = m + "schemes/uniform/noise/";
  EXPECT_LE(j.number(u + "0.05/mean_correlation"), j.number(u + "0.002/mean_correlation"));
  EXPECT_FALSE(j.has(m + "schemes/adaptive_eq_msdm2/msdm2"));
}

// ---------------------------------------------------------------------------------------
// The experiments layer in-process (asperity/experiments/): the same experiments as library
// calls returning result structs, and the report writers they share.

experiments::ExperimentInput input_of(const std::string& name, TriMesh mesh) {
  return experiments::experiment_input(std::move(mesh), name + ".off", name);
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

const std::string& file_of(const experiments::Report& report, const std::string& name) {
  for (const auto& f : report)
    if (f.name == name) return f.text;
  throw std::runtime_error("no " + name + " in the report");
}

// Table I in miniature, in-process: both classes get the same RMS displacement, and MSDM2
// judges the noise on the bumpy cap less visible than the same RMS on the smooth part.
TEST(Experiments, MaskingEqualRmsAndRoughNoiseLessVisible) {
  experiments::MaskingOptions o;
  o.roughness.scale = 0.05;
  o.levels = {0.001, 0.002};
  o.seed = 3;
  o.samples_per_vertex = 2;
  int progress_calls = 0;
  experiments::ExperimentHooks hooks;
  hooks.progress = [&](const std::string&, double f) {
    EXPECT_GE(f, 0);
    EXPECT_LT(f, 1);
    ++progress_calls;
  };
  const auto r =
      experiments::run_masking_experiment({input_of("sphere", bumpy_cap_sphere(12))}, o, hooks);
  EXPECT_EQ(progress_calls, 1 + 2 * 2);
  ASSERT_EQ(r.meshes.size(), 1u);
  const auto& m = r.meshes[0];
  EXPECT_EQ(m.classes.rough_count + m.smooth_count, m.vertices);
  EXPECT_GT(m.classes.rough_count, 0);
  EXPECT_GT(m.smooth_count, 0);
  ASSERT_EQ(m.levels.size(), 2u);
  for (const auto& l : m.levels) {
    EXPECT_NEAR(l.rough.achieved_rms, l.level, 0.01 * l.level);
    EXPECT_NEAR(l.rough.achieved_rms, l.smooth.achieved_rms, 0.01 * l.smooth.achieved_rms);
    EXPECT_EQ(l.rough.noised_vertices, m.classes.rough_count);
    EXPECT_EQ(l.smooth.noised_vertices, m.smooth_count);
    EXPECT_LT(l.rough.msdm2, l.smooth.msdm2) << l.level;
    EXPECT_TRUE(l.masking_msdm2());
  }
  // The report: one table row per level and class, bars for both versions of every level.
  const auto report = experiments::masking_report(r);
  const FlatJson j(file_of(report, "results.json"));
  // "%.9g": nine significant digits.
  EXPECT_NEAR(j.number("meshes/sphere/levels/0.002/smooth/msdm2"), m.levels[1].smooth.msdm2,
              1e-8 * m.levels[1].smooth.msdm2);
  EXPECT_EQ(count(file_of(report, "report.md"), "| sphere |"), 2u);
  // Background, 2 levels x 2 bars, 2 legend swatches.
  EXPECT_EQ(count(file_of(report, "msdm2.svg"), "<rect"), 1u + 4 + 2);
  // Three triangles on one edge: refused, the metrics need a manifold surface.
  TriMesh fin;
  fin.V.resize(5, 3);
  fin.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  fin.F.resize(3, 3);
  fin.F << 0, 1, 2, 0, 1, 3, 0, 1, 4;
  EXPECT_THROW(experiments::run_masking_experiment({input_of("fin", fin)}, o), InvalidInput);
}

TEST(Experiments, SpearmanOfAMonotoneTransformIsOne) {
  const std::vector<double> x = {0.3, -2, 5, 1e-3, 7, 0.31, 4};
  std::vector<double> y, z;
  for (const double v : x) y.push_back(std::exp(3 * v) + 1), z.push_back(-v * v * v);
  EXPECT_EQ(experiments::spearman_correlation(x, y), 1.0);
  EXPECT_EQ(experiments::spearman_correlation(x, z), -1.0);
  // Ties share their mean rank; a constant has no correlation.
  const std::vector<double> tied = {1, 2, 2, 3};
  const Eigen::VectorXd r = experiments::ranks(tied);
  EXPECT_EQ(r[1], 1.5);
  EXPECT_EQ(r[2], 1.5);
  EXPECT_EQ(experiments::spearman_correlation(tied, std::vector<double>(4, 7.0)), 0.0);
}

TEST(Experiments, BisectionReachesTheTarget) {
  int calls = 0;
  const auto f = [&](double a) { return ++calls, a * a * a; };
  // The bracket first grows from [0, 0.01] to hold the root 0.5^(1/3) = 0.7937.
  const auto b = experiments::bisect_increasing(f, 0.5, 0.01, 20);
  EXPECT_LT(b.lo * b.lo * b.lo, 0.5);
  EXPECT_GE(b.hi * b.hi * b.hi, 0.5);
  EXPECT_NEAR(b.x, std::cbrt(0.5), b.hi - b.lo);
  EXPECT_LT(b.hi - b.lo, 1.0 / (1 << 20));
  EXPECT_LE(calls, 8 + 20);
}

// The equal-MSDM2 scheme of the watermark experiment: its MSDM2 is the uniform scheme's.
TEST(Experiments, WatermarkEqualMsdm2) {
  experiments::WatermarkExperimentOptions o;
  o.roughness.scale = 0.05;
  o.trials = 1;
  o.noise = {0.002};
  o.scaling = {0.05};
  o.equal_msdm2 = true;
  o.seed = 4;
  const auto r =
      experiments::run_watermark_experiment({input_of("sphere", bumpy_cap_sphere(6))}, o);
  ASSERT_EQ(r.meshes.size(), 1u);
  const auto& s = r.meshes[0].schemes;
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[2].name, "adaptive_eq_msdm2");
  EXPECT_NEAR(s[2].msdm2, s[0].msdm2, 0.02 * s[0].msdm2);
  for (const auto& scheme : s) EXPECT_EQ(scheme.no_attack, 100) << scheme.name;
  // One line per scheme in each chart.
  const auto report = experiments::watermark_report(r);
  EXPECT_EQ(count(file_of(report, "sphere_scaling.svg"), "stroke-width=\"3\""), 3u);
  const FlatJson j(file_of(report, "results.json"));
  EXPECT_NEAR(j.number("meshes/sphere/schemes/adaptive_eq_msdm2/strength"), s[2].strength,
              1e-8 * s[2].strength);
}

TEST(Experiments, SimplifyToKeepsASubsetOfTheVertices) {
  const TriMesh m = bumpy_cap_sphere(12);
  const auto s = experiments::simplify_to(m, 600);
  EXPECT_NEAR(static_cast<double>(s.mesh.V.rows()), 600, 30);
  EXPECT_NO_THROW(require_valid(s.mesh));
  // meshoptimizer moves no vertex, and the kept ones stay in their order.
  Eigen::Index at = 0;
  for (Eigen::Index v = 0; v < s.mesh.V.rows(); ++v, ++at) {
    while (at < m.V.rows() && m.V.row(at) != s.mesh.V.row(v)) ++at;
    ASSERT_LT(at, m.V.rows()) << v;
  }
}

TEST(Experiments, ReportWriters) {
  EXPECT_EQ(experiments::markdown_header({"a", "b"}), "| a | b |\n|---|---|\n");
  EXPECT_EQ(experiments::markdown_row({"1", "n/a"}), "| 1 | n/a |\n");
  EXPECT_EQ(experiments::mesh_names({"a/x.off", "b/x.ply", "c/y z.obj"}),
            (std::vector<std::string>{"x", "x_2", "y_z"}));
  const std::string svg =
      experiments::line_chart_svg("t", "x", "y",
                                  {{"a", {{0, 1}, {1, 2}}, false, ""},
                                   {"b", {{0, 3}, {1, std::nan("")}, {2, 1}}, false, ""},
                                   {"c <&>", {{0.5, 0.5}}, true, ""}});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(count(svg, "<polyline"), 2u);            // markers-only and one-point series have none
  EXPECT_EQ(count(svg, "<circle"), 2u + 2 + 1 + 3);  // points + legend markers
  EXPECT_NE(svg.find("c &lt;&amp;&gt;"), std::string::npos);
  const std::string hist = experiments::histogram_svg("h", {{"one", {1, 2, 3}}, {"two", {}}}, 10);
  EXPECT_EQ(count(hist, "<polyline"), 2u);
  Json inner;
  inner.add("q", std::string("a\"b\n")).add("n", std::nan(""));
  const std::string text =
      Json().add("x", 1.5).add("k", static_cast<int64_t>(3)).add("o", inner).str();
  EXPECT_NE(text.find(R"("a\"b\n")"), std::string::npos);
  const FlatJson j(text);
  EXPECT_EQ(j.number("x"), 1.5);
  EXPECT_EQ(j.text("o/n"), "null");
}

}  // namespace
}  // namespace asperity
