// The benchmark attacks (subdivision, cropping), the resampling that reads a mark after a
// connectivity change, and `experiment watermark-benchmark` in process on a small sphere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "asperity/applications/attacks.h"
#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/experiments/watermark_benchmark.h"
#include "cli_runner.h"
#include "flat_json.h"
#include "shapes.h"

using namespace asperity;
using test_support::FlatJson;

namespace {

int64_t edge_count(const TriMesh& m) {
  std::set<std::pair<int32_t, int32_t>> edges;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  return static_cast<int64_t>(edges.size());
}

// A sphere with bumps on its upper cap: rough and smooth regions for the adaptive strength.
TriMesh bumpy_sphere(int n) {
  TriMesh m = shapes::geodesic_sphere(n, 0.5);
  shapes::displace(
      m, 0.01, shapes::bump_field(0.12, 3), [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0.1; });
  return m;
}

}  // namespace

TEST(BenchmarkAttacks, SubdivisionCountsEulerAndRules) {
  const TriMesh m = shapes::geodesic_sphere(4);
  const int64_t v = m.V.rows(), f = m.F.rows(), e = edge_count(m);
  for (const auto scheme :
       {SubdivisionScheme::Midpoint, SubdivisionScheme::Loop, SubdivisionScheme::Sqrt3}) {
    const TriMesh s = attack_subdivide(m, scheme);
    ASSERT_NO_THROW(require_valid(s));
    const bool sqrt3 = scheme == SubdivisionScheme::Sqrt3;
    EXPECT_EQ(s.V.rows(), sqrt3 ? v + f : v + e);
    EXPECT_EQ(s.F.rows(), sqrt3 ? 3 * f : 4 * f);
    // A closed genus-0 surface stays one: V - E + F = 2.
    EXPECT_EQ(s.V.rows() - edge_count(s) + s.F.rows(), 2);
    EXPECT_TRUE(analyze(s).clean());
  }
  // Midpoint keeps every original vertex where it was; its new vertices are edge midpoints,
  // inside the unit sphere by exactly 1 - cos(half the edge angle).
  const TriMesh mid = attack_subdivide(m, SubdivisionScheme::Midpoint);
  EXPECT_EQ(mid.V.topRows(v), m.V);
  for (Eigen::Index k = v; k < mid.V.rows(); ++k) EXPECT_LT(mid.V.row(k).norm(), 1.0);
  // Loop on a regular valence-6 patch of a plane reproduces the plane (affine invariance).
  TriMesh g = shapes::grid(6);
  const TriMesh lg = attack_subdivide(g, SubdivisionScheme::Loop);
  EXPECT_LT(lg.V.col(2).cwiseAbs().maxCoeff(), 1e-15);
  // A flat grid: every Loop interior vertex stays inside the grid's square.
  EXPECT_GE(lg.V.col(0).minCoeff(), -1e-15);
  EXPECT_LE(lg.V.col(0).maxCoeff(), 1 + 1e-15);
}

TEST(BenchmarkAttacks, CropCutsTheRequestedFractionAlongTheLongestSide) {
  TriMesh m = shapes::geodesic_sphere(6);
  m.V.col(1) *= 2;  // y is the longest side
  const TriMesh c = attack_crop(m, 0.3);
  ASSERT_NO_THROW(require_valid(c));
  EXPECT_NEAR(static_cast<double>(c.V.rows()), 0.7 * static_cast<double>(m.V.rows()),
              0.02 * static_cast<double>(m.V.rows()));
  // The kept part is the low-y side, and its vertices are original positions.
  std::vector<double> y;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) y.push_back(m.V(v, 1));
  std::sort(y.begin(), y.end());
  const double cut = y[static_cast<size_t>(std::ceil(0.7 * static_cast<double>(y.size()))) - 1];
  EXPECT_LE(c.V.col(1).maxCoeff(), cut);
  EXPECT_THROW(attack_crop(m, 1.0), InvalidInput);
  EXPECT_EQ(attack_crop(m, 0).V, m.V);
}

TEST(BenchmarkAttacks, ResampleIsExactWhereTheSurfaceKeepsTheVertex) {
  const TriMesh m = bumpy_sphere(6);
  // Same mesh, and the midpoint subdivision (it keeps every vertex): exact up to rounding.
  EXPECT_LT((experiments::resample_onto(m, m, 0.01) - m.V).cwiseAbs().maxCoeff(), 1e-14);
  const TriMesh mid = attack_subdivide(m, SubdivisionScheme::Midpoint);
  EXPECT_LT((experiments::resample_onto(m, mid, 0.01) - m.V).cwiseAbs().maxCoeff(), 1e-14);
  // A copy grown by 0.4 % about the centre (each vertex 0.002 out, the sphere's radius being
  // 0.5): every vertex lands on the grown surface, never further than its own shift, and with
  // a limit below the gap nothing moves.
  TriMesh grown = m;
  grown.V *= 1.004;
  const Positions r = experiments::resample_onto(m, grown, 0.01);
  const Eigen::VectorXd moved = (r - m.V).rowwise().norm();
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    EXPECT_LE(moved[v], 0.004 * m.V.row(v).norm() + 1e-12) << v;
  EXPECT_GT(moved.minCoeff(), 0);
  EXPECT_EQ(experiments::resample_onto(m, grown, 0.0001), m.V);
  // Cropped: a kept vertex is found exactly, a cut-off one moves at most the limit (those
  // within it of the cut) or not at all, and most of the cut-off part does not move.
  const TriMesh cropped = attack_crop(m, 0.3);
  const Eigen::VectorXd c = (experiments::resample_onto(m, cropped, 0.01) - m.V).rowwise().norm();
  EXPECT_LE(c.maxCoeff(), 0.01 + 1e-12);
  EXPECT_LT(static_cast<double>((c.array() > 0).count()), 0.1 * static_cast<double>(m.V.rows()));
}

TEST(WatermarkBenchmark, ProtocolsAndTrendsOnASmallSphere) {
  experiments::WatermarkBenchmarkOptions o;
  o.trials = 2;
  o.noise = {0.001, 0.01, 0.1};  // from below the mark's size to far above it
  o.smoothing = {5, 50};
  o.quantization = {12};
  o.simplification = {0.3};
  o.cropping = {0.3};
  o.calibration_steps = 6;
  o.samples_per_vertex = 1;
  o.roughness.scale = 0.05;
  o.segmentation.regions = 4;          // regions of about 250 vertices: 3 chips per bit
  const TriMesh m = bumpy_sphere(10);  // 1002 vertices
  const auto r = experiments::run_watermark_benchmark(
      {experiments::experiment_input(m, "sphere.off", "sphere")}, o);
  ASSERT_EQ(r.meshes.size(), 1u);
  const auto& schemes = r.meshes[0].schemes;
  ASSERT_EQ(schemes.size(), 4u);
  for (const auto& s : schemes) {
    SCOPED_TRACE(s.protocol + " " + s.name);
    EXPECT_EQ(s.no_attack_ber, 0);
    // The calibration meets its bound (trial 0's mark; the others are other marks of the
    // same strength, within a few per cent of it).
    if (s.protocol == "geometric") {
      EXPECT_NEAR(s.mrms, o.mrms_bound, 0.1 * o.mrms_bound);
    } else {
      EXPECT_NEAR(s.msdm, o.msdm_bound, 0.1 * o.msdm_bound);
    }
    const auto ber = [&](const std::string& label) {
      for (const auto& a : s.attacks)
        if (a.label == label) return a.ber;
      ADD_FAILURE() << "no attack " << label;
      return -1.0;
    };
    // A similarity undone by the registration leaves the mark intact.
    EXPECT_EQ(ber("similarity"), 0);
    // Noise: the BER grows with the amplitude, and noise 100 times the mark's size erases it
    // (chance level is 0.5).
    EXPECT_LE(ber("noise 0.1 %"), ber("noise 10 %"));
    EXPECT_GT(ber("noise 10 %"), 0.2);
    EXPECT_LE(ber("smoothing 5"), ber("smoothing 50"));
    // Midpoint subdivision keeps every marked vertex: resampling reads the mark back.
    EXPECT_LE(ber("subdivision midpoint"), 0.05);
    EXPECT_GE(s.geometric_mean, 0);
    EXPECT_EQ(s.geometric_mean_per_trial.size(), 2u);
  }
  const auto report = experiments::watermark_benchmark_report(r);
  std::set<std::string> names;
  for (const auto& f : report) names.insert(f.name);
  for (const char* f : {"report.md", "results.json", "sphere_noise.svg", "sphere_smoothing.svg",
                        "sphere_quantization.svg"})
    EXPECT_TRUE(names.count(f)) << f;
  const FlatJson j(report[1].name == "results.json" ? report[1].text : report[0].text);
  EXPECT_EQ(j.number("meshes/sphere/schemes/geometric_uniform/attacks/similarity/ber"), 0);
  EXPECT_THROW(experiments::run_watermark_benchmark({}, {.trials = 0}), InvalidInput);
}

// The subcommand: its help names its options, and bad usage is one line and exit 2.
TEST(WatermarkBenchmark, CommandHelpAndBadUsage) {
  const auto help = test_support::run_cli("experiment watermark-benchmark --help");
  EXPECT_EQ(help.code, 0);
  for (const char* opt : {"--trials", "--seed", "--scale", "-o"})
    EXPECT_NE(help.out.find(opt), std::string::npos) << opt;
  for (const char* args : {"experiment watermark-benchmark", "experiment watermark-benchmark x.off",
                           "experiment watermark-benchmark x.off -o /tmp/y --trials 0"}) {
    const auto r = test_support::run_cli(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
  }
}
