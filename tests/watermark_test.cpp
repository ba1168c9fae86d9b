#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <queue>
#include <set>
#include <string>
#include <vector>

#include "asperity/applications/attacks.h"
#include "asperity/applications/registration.h"
#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"
#include "cli_runner.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

// One bumpy sphere (2562 vertices, bumps on the upper part) shared by the suites: roughness,
// segmentation and the spectral basis are computed once, which keeps the ASan run short.
struct Fixture {
  TriMesh mesh;
  Roughness roughness;
  Segmentation seg;
  std::unique_ptr<SpectralBasis> basis;
  static constexpr int kCap = 300;
  static RoughnessOptions roughness_options() {
    RoughnessOptions ro;
    ro.scale = 0.05;
    return ro;
  }
  static SegmentationOptions segmentation_options() {
    SegmentationOptions so;
    so.max_region_vertices = kCap;
    return so;
  }
};

const Fixture& fixture() {
  static const Fixture* f = [] {
    auto* x = new Fixture;
    x->mesh = shapes::geodesic_sphere(16, 0.5);
    shapes::displace(
        x->mesh, 0.01, shapes::bump_field(0.08, 3),
        [](const Eigen::Vector3d& p) { return p.normalized(); },
        [](const Eigen::Vector3d& p) { return p.z() > 0.0; });
    WatermarkAnalysis a = analyse_for_watermark(x->mesh, Fixture::roughness_options(),
                                                Fixture::segmentation_options());
    x->roughness = std::move(a.roughness);
    x->seg = std::move(a.segmentation);
    x->basis = std::move(a.basis);
    return x;
  }();
  return *f;
}

// The analysis is the three steps it names, with the given options.
TEST(WatermarkAnalysis, IsRoughnessSegmentationAndBasis) {
  const Fixture& f = fixture();
  const Roughness r = compute_roughness(f.mesh, Fixture::roughness_options());
  EXPECT_EQ(r.roughness, f.roughness.roughness);
  const Segmentation s =
      segment_by_roughness(f.mesh, {r.roughness.data(), static_cast<size_t>(r.roughness.size())},
                           Fixture::segmentation_options());
  EXPECT_EQ(s.vertex_region, f.seg.vertex_region);
  ASSERT_NE(f.basis, nullptr);
  EXPECT_EQ(f.basis->regions(), s.regions());
}

Eigen::VectorXd uniform(double alpha) {
  return Eigen::VectorXd::Constant(fixture().seg.regions(), alpha);
}

double corr_after_noise(double alpha, double noise, uint64_t trial) {
  const Fixture& f = fixture();
  const Mark bits = mark_from_key(1000 + trial);
  const TriMesh marked{embed_watermark(f.mesh, *f.basis, bits, uniform(alpha), 7), f.mesh.F};
  const TriMesh attacked{attack_noise(marked, noise, 50 + trial), f.mesh.F};
  return mark_correlation(bits, extract_watermark(f.mesh, attacked, *f.basis, 7).bits);
}

TEST(Segmentation, RegionsConnectedCoveringAndCapped) {
  const Fixture& f = fixture();
  const auto nf = f.mesh.F.rows();
  ASSERT_GE(f.seg.regions(), 15);
  const Adjacency adj = build_adjacency(f.mesh);
  // Face adjacency through shared edges.
  std::vector<std::vector<int32_t>> nb(static_cast<size_t>(nf));
  for (const auto& ef : adj.edge_faces)
    if (ef[0] >= 0 && ef[1] >= 0) nb[ef[0]].push_back(ef[1]), nb[ef[1]].push_back(ef[0]);
  std::vector<int> seen(static_cast<size_t>(nf), 0);
  std::vector<int> components(static_cast<size_t>(f.seg.regions()), 0);
  for (Eigen::Index s = 0; s < nf; ++s) {
    const int32_t j = f.seg.face_region[s];
    ASSERT_GE(j, 0);
    ASSERT_LT(j, f.seg.regions());
    if (seen[s]) continue;
    ++components[j];
    std::queue<int32_t> q;
    q.push(static_cast<int32_t>(s));
    seen[s] = 1;
    while (!q.empty()) {
      const int32_t g = q.front();
      q.pop();
      for (const int32_t h : nb[g])
        if (!seen[h] && f.seg.face_region[h] == j) seen[h] = 1, q.push(h);
    }
  }
  for (int32_t j = 0; j < f.seg.regions(); ++j) {
    EXPECT_EQ(components[j], 1) << "region " << j;
    EXPECT_LE(f.seg.region_vertices[j], Fixture::kCap);
    EXPECT_EQ(static_cast<int>(f.basis->vertices(j).size()), f.seg.region_vertices[j]);
  }
  for (const int32_t j : f.seg.vertex_region) EXPECT_GE(j, 0);
}

TEST(Segmentation, SeparatesRoughFromSmoothAndIsDeterministic) {
  const Fixture& f = fixture();
  const auto& r = f.roughness.roughness;
  const Segmentation again = segment_by_roughness(f.mesh, {r.data(), static_cast<size_t>(r.size())},
                                                  {.max_region_vertices = Fixture::kCap});
  EXPECT_EQ(again.face_region, f.seg.face_region);
  // The smooth lower half and the bumpy upper half differ: the region means spread.
  EXPECT_GT(f.seg.region_roughness.maxCoeff(), 3 * f.seg.region_roughness.minCoeff() + 1e-9);
  EXPECT_THROW(segment_by_roughness(f.mesh, {r.data(), 10}), InvalidInput);
  EXPECT_THROW(segment_by_roughness(f.mesh, {r.data(), static_cast<size_t>(r.size())},
                                    {.max_region_vertices = 5}),
               InvalidInput);
}

TEST(Watermark, NoAttackGivesFullCorrelation) {
  const Fixture& f = fixture();
  for (const Mark bits : {mark_from_key(1), Mark{0x0123456789abcdefULL}}) {
    const TriMesh marked{embed_watermark(f.mesh, *f.basis, bits, uniform(0.001), 42), f.mesh.F};
    EXPECT_GT((marked.V - f.mesh.V).norm(), 0);
    const Extraction e = extract_watermark(f.mesh, marked, *f.basis, 42);
    EXPECT_EQ(e.bits, bits);
    EXPECT_DOUBLE_EQ(mark_correlation(bits, e.bits), 100.0);
    EXPECT_EQ(bit_error_rate(bits, e.bits), 0.0);
  }
}

TEST(Watermark, WrongKeyAndUnmarkedMeshAreUncorrelated) {
  const Fixture& f = fixture();
  const Mark bits = mark_from_key(5);
  const TriMesh marked{embed_watermark(f.mesh, *f.basis, bits, uniform(0.001), 5), f.mesh.F};
  for (const uint64_t wrong : {6ULL, 77ULL, 123456789ULL}) {
    const Extraction e = extract_watermark(f.mesh, marked, *f.basis, wrong);
    EXPECT_LE(std::abs(mark_correlation(bits, e.bits)), 30.0) << "key " << wrong;
  }
  for (const uint64_t seed : {1ULL, 2ULL, 3ULL}) {
    const TriMesh unmarked{attack_noise(f.mesh, 0.001, seed), f.mesh.F};
    const Extraction e = extract_watermark(f.mesh, unmarked, *f.basis, 5);
    EXPECT_LE(std::abs(mark_correlation(bits, e.bits)), 30.0) << "seed " << seed;
  }
  // Exactly the original: every correlator output is 0, so no bit is set.
  EXPECT_EQ(extract_watermark(f.mesh, f.mesh, *f.basis, 5).bits, Mark{0});
}

TEST(Watermark, DeterministicForAKey) {
  const Fixture& f = fixture();
  const Positions a = embed_watermark(f.mesh, *f.basis, 99, uniform(0.001), 3);
  const Positions b = embed_watermark(f.mesh, *f.basis, 99, uniform(0.001), 3);
  const Positions c = embed_watermark(f.mesh, *f.basis, 99, uniform(0.001), 4);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(mark_from_key(3), mark_from_key(3));
  EXPECT_NE(mark_from_key(3), mark_from_key(4));
}

TEST(Watermark, RobustnessGrowsWithStrength) {
  std::vector<double> mean;
  for (const double alpha : {0.0002, 0.001, 0.005}) {
    double sum = 0;
    for (uint64_t t = 0; t < 4; ++t) sum += corr_after_noise(alpha, 0.004, t);
    mean.push_back(sum / 4);
  }
  EXPECT_LT(mean[0], mean[1]);
  EXPECT_LE(mean[1], mean[2]);
  EXPECT_GT(mean[2], 90.0);
  EXPECT_LT(mean[0], 80.0);
}

TEST(Watermark, AdaptiveStrengthsFollowEq13) {
  const Fixture& f = fixture();
  const Eigen::VectorXd& r = f.roughness.roughness;
  const Eigen::VectorXd a = region_strengths(f.seg, r, {.strength = 0.0008, .adaptive = true});
  const double r_min = r.minCoeff(), r_mean = r.mean();
  ASSERT_EQ(a.size(), f.seg.regions());
  for (int32_t j = 0; j < f.seg.regions(); ++j)
    EXPECT_NEAR(a[j], 0.0008 * (f.seg.region_roughness[j] - r_min) / (r_mean - r_min), 1e-15);
  const Eigen::VectorXd u = region_strengths(f.seg, r, {.strength = 0.001});
  EXPECT_TRUE((u.array() == 0.001).all());
  EXPECT_GT(a.maxCoeff(), 0.0008);  // rough regions get more than alpha
  EXPECT_LT(a.minCoeff(), 0.0008);
  // Adaptive embedding still extracts exactly.
  const TriMesh marked{embed_watermark(f.mesh, *f.basis, 0xfeedULL, a, 9), f.mesh.F};
  EXPECT_EQ(extract_watermark(f.mesh, marked, *f.basis, 9).bits, Mark{0xfeedULL});
}

TEST(Watermark, BitIdenticalForOneOrTwoThreads) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const Fixture& f = fixture();
  set_thread_count(1);
  const SpectralBasis b1(f.mesh, f.seg);
  const Positions p1 = embed_watermark(f.mesh, b1, 0xabcULL, uniform(0.001), 1);
  const TriMesh n1{attack_smooth(TriMesh{p1, f.mesh.F}, 2), f.mesh.F};
  const Extraction e1 = extract_watermark(f.mesh, n1, b1, 1);
  set_thread_count(2);
  const SpectralBasis b2(f.mesh, f.seg);
  const Positions p2 = embed_watermark(f.mesh, b2, 0xabcULL, uniform(0.001), 1);
  const TriMesh n2{attack_smooth(TriMesh{p2, f.mesh.F}, 2), f.mesh.F};
  const Extraction e2 = extract_watermark(f.mesh, n2, b2, 1);
  set_thread_count(0);
  for (int32_t j = 0; j < b1.regions(); ++j) EXPECT_EQ(b1.eigenvectors(j), b2.eigenvectors(j));
  EXPECT_EQ(p1, p2);
  EXPECT_EQ(n1.V, n2.V);
  EXPECT_EQ(e1.q, e2.q);
}

TEST(Watermark, DifferentConnectivityAndNonManifoldAreInvalid) {
  const Fixture& f = fixture();
  TriMesh other = f.mesh;
  std::swap(other.F(0, 0), other.F(0, 1));
  EXPECT_THROW(extract_watermark(f.mesh, other, *f.basis, 1), InvalidInput);
  const TriMesh coarse = shapes::geodesic_sphere(8, 0.5);
  EXPECT_THROW(extract_watermark(f.mesh, coarse, *f.basis, 1), InvalidInput);
  EXPECT_THROW(embed_watermark(coarse, *f.basis, 1, uniform(0.001), 1), InvalidInput);
  // A third face on an existing edge makes the mesh non-manifold.
  TriMesh nm = shapes::geodesic_sphere(4, 0.5);
  nm.V.conservativeResize(nm.V.rows() + 1, 3);
  nm.V.row(nm.V.rows() - 1) << 0.0, 0.0, 2.0;
  nm.F.conservativeResize(nm.F.rows() + 1, 3);
  nm.F.row(nm.F.rows() - 1) << nm.F(0, 0), nm.F(0, 1), static_cast<int32_t>(nm.V.rows() - 1);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nm.V.rows());
  const Segmentation s =
      segment_by_roughness(nm, {zero.data(), static_cast<size_t>(zero.size())}, {.regions = 2});
  EXPECT_THROW(SpectralBasis(nm, s), InvalidInput);
}

TEST(Watermark, CorrelationMeasure) {
  EXPECT_DOUBLE_EQ(mark_correlation(0x0f0fULL, 0x0f0fULL), 100.0);
  EXPECT_DOUBLE_EQ(mark_correlation(0x00000000ffffffffULL, 0xffffffff00000000ULL), -100.0);
  EXPECT_EQ(mark_correlation(0, 0x1234ULL), 0.0);  // zero variance
  EXPECT_EQ(bit_error_rate(0, ~Mark{0}), 1.0);
}

TEST(Attack, SeededAndReproducible) {
  const TriMesh& m = fixture().mesh;
  EXPECT_EQ(attack_noise(m, 0.01, 3), attack_noise(m, 0.01, 3));
  EXPECT_NE(attack_noise(m, 0.01, 3), attack_noise(m, 0.01, 4));
  EXPECT_EQ(attack_scale_nonuniform(m, 0.1, 3), attack_scale_nonuniform(m, 0.1, 3));
  EXPECT_NE(attack_scale_nonuniform(m, 0.1, 3), attack_scale_nonuniform(m, 0.1, 4));
  EXPECT_EQ(attack_similarity(m, 3), attack_similarity(m, 3));
  EXPECT_NE(attack_similarity(m, 3), attack_similarity(m, 4));
  EXPECT_EQ(attack_smooth(m, 3), attack_smooth(m, 3));
}

TEST(Attack, NoiseIsBoundedPerCoordinate) {
  const TriMesh& m = fixture().mesh;
  const double L = bounding_box(m).max_side(), e = 0.01;
  const Positions n = attack_noise(m, e, 11);
  const Eigen::ArrayXXd d = (n - m.V).array().abs();
  EXPECT_LE(d.maxCoeff(), e * L);
  EXPECT_GT(d.maxCoeff(), 0.9 * e * L);  // the whole range is used
  EXPECT_NEAR((n - m.V).mean(), 0.0, 0.05 * e * L);
}

TEST(Attack, ScalingAndQuantizationBounds) {
  const TriMesh& m = fixture().mesh;
  const BoundingBox box = bounding_box(m);
  const Positions s = attack_scale_nonuniform(m, 0.2, 5);
  const BoundingBox sb = bounding_box(TriMesh{s, m.F});
  for (int c = 0; c < 3; ++c) {
    const double ratio = (sb.max[c] - sb.min[c]) / (box.max[c] - box.min[c]);
    EXPECT_GE(ratio, 0.8 - 1e-12);
    EXPECT_LE(ratio, 1.2 + 1e-12);
    EXPECT_NEAR(sb.center()[c], box.center()[c], 1e-12);
  }
  for (const int bits : {4, 8, 12}) {
    const Positions q = attack_quantize(m, bits);
    const double half = box.max_side() / std::ldexp(1.0, bits) / 2;
    EXPECT_LE((q - m.V).cwiseAbs().maxCoeff(), half * (1 + 1e-12)) << bits;
  }
  EXPECT_THROW(attack_quantize(m, 0), InvalidInput);
  EXPECT_THROW(attack_scale_nonuniform(m, 1.0, 1), InvalidInput);
}

TEST(Attack, SmoothingReducesTheMark) {
  const Fixture& f = fixture();
  const Positions marked = embed_watermark(f.mesh, *f.basis, 1, uniform(0.002), 1);
  const Positions smoothed = attack_smooth(TriMesh{marked, f.mesh.F}, 10);
  EXPECT_GT((smoothed - marked).norm(), 0);
  EXPECT_EQ(attack_smooth(f.mesh, 0), f.mesh.V);
}

TEST(Attack, SimilarityThenRegistrationRecoversTheMark) {
  const Fixture& f = fixture();
  const Mark bits = mark_from_key(21);
  const TriMesh marked{embed_watermark(f.mesh, *f.basis, bits, uniform(0.001), 21), f.mesh.F};
  for (const uint64_t seed : {1ULL, 2ULL, 3ULL}) {
    const TriMesh moved{attack_similarity(marked, seed), f.mesh.F};
    EXPECT_GT((moved.V - marked.V).norm(), 0.1);
    const TriMesh back{register_similarity(f.mesh, moved), f.mesh.F};
    EXPECT_LT((back.V - marked.V).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_EQ(extract_watermark(f.mesh, back, *f.basis, 21).bits, bits) << seed;
  }
  // An exact similarity of the original is undone to rounding.
  const TriMesh moved{attack_similarity(f.mesh, 9), f.mesh.F};
  EXPECT_LT((register_similarity(f.mesh, moved) - f.mesh.V).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(CliWatermark, SegmentEmbedAttackExtract) {
  using test_support::run_cli;
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/wm_in.off", seg = dir + "/wm_seg.ply", out = dir + "/wm_out.off",
                    att = dir + "/wm_att.off", js = dir + "/wm_embed.json";
  write_mesh(in, fixture().mesh);
  auto r = run_cli("segment " + in + " -o " + seg + " --max-region 300 --scale 0.05");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(test_support::slurp(seg).find("property float scalar_region"), std::string::npos);
  r = run_cli("watermark embed " + in + " -o " + out +
              " --key 12 --bits 0123456789abcdef --max-region 300 --scale 0.05 --json " + js);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string j = test_support::slurp(js);
  EXPECT_NE(j.find("\"msdm2\""), std::string::npos);
  EXPECT_NE(j.find("0123456789abcdef"), std::string::npos);
  r = run_cli("attack " + out + " -o " + att + " --similarity --seed 4");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run_cli("watermark extract " + in + " " + att +
              " --key 12 --bits 0123456789abcdef --register --max-region 300 --scale 0.05");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("0123456789abcdef"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("correlation 100.00 %"), std::string::npos) << r.out;
  // Usage and input errors: exit 2 with one line.
  EXPECT_EQ(run_cli("attack " + in + " -o " + att).code, 2);
  EXPECT_EQ(run_cli("watermark embed " + in + " -o " + out + " --key -3").code, 2);
  write_mesh(dir + "/wm_coarse.off", shapes::geodesic_sphere(4, 0.5));
  r = run_cli("watermark extract " + in + " " + dir + "/wm_coarse.off --key 1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("connectivity"), std::string::npos) << r.out;
  EXPECT_EQ(run_cli("watermark --help").code, 0);
}

// A single region (one task): the decomposition runs outside any parallel region, where
// Eigen's own products could use threads; the result must still not depend on the count.
TEST(Watermark, SingleRegionBitIdenticalForOneOrTwoThreads) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh m = shapes::geodesic_sphere(5, 0.5);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.V.rows());
  const Segmentation s =
      segment_by_roughness(m, {zero.data(), static_cast<size_t>(zero.size())}, {.regions = 1});
  ASSERT_EQ(s.regions(), 1);
  set_thread_count(1);
  const SpectralBasis b1(m, s);
  set_thread_count(2);
  const SpectralBasis b2(m, s);
  set_thread_count(0);
  EXPECT_EQ(b1.eigenvectors(0), b2.eigenvectors(0));
}

}  // namespace
}  // namespace asperity
