#include "asperity/roughness/roughness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/io/colormap.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

Roughness roughness_of(const TriMesh& m, RoughnessOptions o) {
  return compute_roughness(m, o);
}

// Mean of R over the vertices whose original position satisfies `pick`.
template <class Pick>
double mean_where(const TriMesh& m, const Eigen::VectorXd& R, Pick pick) {
  double sum = 0;
  int64_t n = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (pick(Eigen::Vector3d(m.V.row(v).transpose()))) {
      sum += R[v];
      ++n;
    }
  EXPECT_GT(n, 0);
  return n ? sum / static_cast<double>(n) : 0.0;
}

// A sphere of radius 0.5 (L = 1) whose cap z > 0.2 carries bumps of wavelength 0.05 and
// amplitude `amplitude`: a fixed geometric field, so every resolution gets the same bumps.
// 0.05 is about six edge lengths of the 40K-vertex sphere: resolved at both resolutions
// used below (at 0.03, 3.5 edges, the coarse mesh under-samples the bumps and its cap mean
// is 22 % below the fine one's; docs/algorithms.md).
TriMesh rough_cap_sphere(int n, double amplitude, uint32_t seed = 1, double wavelength = 0.05) {
  TriMesh m = shapes::geodesic_sphere(n, 0.5);
  const auto field = shapes::bump_field(wavelength, seed);
  shapes::displace(
      m, amplitude, field, [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0.2; });
  return m;
}

// Curvature ball fixed at 1 % of L on both resolutions, so only the triangulation changes.
RoughnessOptions cap_options() {
  RoughnessOptions o;
  o.scale = 0.03;
  o.curvature_radius = 0.01;
  o.radius_rule = RoughnessRadiusRule::Fixed;
  return o;
}

auto on_cap = [](const Eigen::Vector3d& p) { return p.z() > 0.25; };
auto off_cap = [](const Eigen::Vector3d& p) { return p.z() < 0.1; };

TEST(Roughness, SmoothSphereIsNearlyZero) {
  const TriMesh sphere = shapes::geodesic_sphere(40, 0.5);
  const Roughness r = roughness_of(sphere, cap_options());
  const Roughness rough = roughness_of(rough_cap_sphere(40, 0.003), cap_options());
  EXPECT_GE(r.roughness.minCoeff(), 0.0);
  // kmax on this sphere is 2 (1/L); what remains after smoothing is a few % of it.
  EXPECT_LT(r.roughness.maxCoeff(), 0.1);
  EXPECT_LT(r.roughness.maxCoeff(), 0.05 * rough.roughness.maxCoeff());
}

// The acceptance case: a rough cap at two resolutions that both resolve the bumps. The cap
// is at least 10 times as rough as the smooth part, the two cap means agree within 20 %, and
// so do the 10th, 50th and 90th percentiles of the cap values (close distributions).
// Sized for a sanitizer build: the configuration of cap_options() and rough_cap_sphere()
// with every lateral length doubled (bump wavelength 0.1, amplitude 0.006, eps 0.06,
// rho 0.02, cap margins 0.1 above and 0.2 below the bumps' edge z = 0.2) on spheres of
// n = 32 and 64, so the bumps span the same 6 and 12 edge lengths and the windows hold the
// same number of vertices as with n = 64 and 128 at the original sizes, at a quarter of the
// vertices (formerly 40,962 and 163,842: 415 s under ASan on a loaded machine).
TEST(Roughness, RoughCapAtTwoResolutions) {
  RoughnessOptions o = cap_options();
  o.scale *= 2;
  o.curvature_radius *= 2;
  const auto cap = [](const Eigen::Vector3d& p) { return p.z() > 0.3; };
  const auto smooth = [](const Eigen::Vector3d& p) { return p.z() < 0.0; };
  double cap_mean[2];
  std::vector<double> cap_values[2];
  int i = 0;
  for (const int n : {32, 64}) {  // 10,242 and 40,962 vertices
    const TriMesh m = rough_cap_sphere(n, 0.006, 1, 0.1);
    const Roughness r = roughness_of(m, o);
    cap_mean[i] = mean_where(m, r.roughness, cap);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v)
      if (cap(Eigen::Vector3d(m.V.row(v).transpose()))) cap_values[i].push_back(r.roughness[v]);
    const double smooth_mean = mean_where(m, r.roughness, smooth);
    EXPECT_GT(cap_mean[i], 10 * smooth_mean)
        << n << ": cap " << cap_mean[i] << " smooth " << smooth_mean;
    ++i;
  }
  EXPECT_NEAR(cap_mean[1] / cap_mean[0], 1.0, 0.2) << cap_mean[0] << " vs " << cap_mean[1];
  for (const double p : {10.0, 50.0, 90.0}) {
    const double coarse = percentile(cap_values[0], p), fine = percentile(cap_values[1], p);
    EXPECT_NEAR(fine / coarse, 1.0, 0.2) << "percentile " << p << ": " << coarse << " vs " << fine;
  }
}

// The paper's edge-versus-roughness claim: a cube with sharp edges and one bumpy face is rough
// on that face and nearly zero along its sharp edges. Default rule (rho = eps/2 = 0.025), mean
// edge 1/60 < eps; the paper's rule (rho = h) must separate them too.
TEST(Roughness, NoisyFaceVersusSharpEdges) {
  for (const RoughnessRadiusRule rule :
       {RoughnessRadiusRule::HalfScale, RoughnessRadiusRule::AtLeastMeanEdge}) {
    TriMesh cube = shapes::cube(60);  // L = 1, edge length 1/60
    const auto field = shapes::bump_field(0.08, 9);
    shapes::displace(
        cube, 0.006, field, [](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, 1); },
        [](const Eigen::Vector3d& p) {
          return p.z() > 0.499 && std::abs(p.x()) < 0.4 && std::abs(p.y()) < 0.4;
        });
    RoughnessOptions o;
    o.scale = 0.05;
    o.radius_rule = rule;
    const Roughness r = roughness_of(cube, o);
    EXPECT_FALSE(r.windows_below_ring);
    const double face = mean_where(cube, r.roughness, [](const Eigen::Vector3d& p) {
      return p.z() > 0.45 && std::abs(p.x()) < 0.35 && std::abs(p.y()) < 0.35;
    });
    // Vertices within 0.02 of one of the eight cube edges away from the bumpy face.
    const double edges = mean_where(cube, r.roughness, [](const Eigen::Vector3d& p) {
      if (p.z() > 0.3) return false;
      int near_faces = 0;
      for (int k = 0; k < 3; ++k) near_faces += std::abs(p[k]) > 0.48;
      return near_faces >= 2;
    });
    EXPECT_GT(face, 10 * edges) << "face " << face << " edges " << edges << " rule "
                                << static_cast<int>(rule);
  }
}

// The default radius rule ties rho to the scale (rho = eps/2, RoughnessRadiusRule::HalfScale); the
// paper's rule follows the mean edge length h. Roughness::windows_below_ring flags h > 2 eps.
TEST(Roughness, DefaultRadiusIsHalfTheScale) {
  const TriMesh m = shapes::geodesic_sphere(16, 0.5);  // L = 1 up to the polyhedral box
  const double L = bounding_box(m).max_side();
  const double h = shapes::mean_edge(m) / L;
  RoughnessOptions o;
  o.scale = 0.04;
  EXPECT_EQ(o.radius_rule, RoughnessRadiusRule::HalfScale);
  const Roughness r = roughness_of(m, o);
  EXPECT_DOUBLE_EQ(r.curvature_radius, 0.02);
  EXPECT_NEAR(r.mean_edge, h, 1e-9);
  EXPECT_LT(h, 2 * o.scale);
  EXPECT_FALSE(r.windows_below_ring);
  o.radius_rule = RoughnessRadiusRule::AtLeastMeanEdge;  // paper: max(0.005, h) = h here
  EXPECT_NEAR(roughness_of(m, o).curvature_radius, h, 1e-9);
  o.scale = 0.4 * h;  // h > 2 eps: flagged under the default rule only
  o.radius_rule = RoughnessRadiusRule::HalfScale;
  EXPECT_TRUE(roughness_of(m, o).windows_below_ring);
  o.radius_rule = RoughnessRadiusRule::AtLeastMeanEdge;
  EXPECT_FALSE(roughness_of(m, o).windows_below_ring);
}

// docs/experiments.md §2 in miniature: the same bumpy cap at two resolutions (h = 0.0075 and
// 0.015 L, both below eps = 0.02). The paper's rule doubles rho with h and blurs the bumps on
// the coarse mesh; rho = eps/2 keeps the cap's mean and p99 closer to the fine mesh's, and the
// cap stays far rougher than the smooth part under both rules.
TEST(Roughness, DefaultRuleDriftsLessWithResolution) {
  const auto field = shapes::bump_field(0.08, 3);
  double mean[2][2], p99[2][2];  // [rule][resolution]
  const RoughnessRadiusRule rules[2] = {RoughnessRadiusRule::HalfScale,
                                        RoughnessRadiusRule::AtLeastMeanEdge};
  for (int k = 0; k < 2; ++k) {
    int i = 0;
    for (const int n : {80, 40}) {  // 64,002 and 16,002 vertices
      TriMesh m = shapes::geodesic_sphere(n, 0.5);
      shapes::displace(
          m, 0.004, field, [](const Eigen::Vector3d& p) { return p.normalized(); },
          [](const Eigen::Vector3d& p) { return p.z() > 0.2; });
      RoughnessOptions o;
      o.scale = 0.02;
      o.radius_rule = rules[k];
      const Roughness r = roughness_of(m, o);
      EXPECT_FALSE(r.windows_below_ring);
      std::vector<double> cap;
      for (Eigen::Index v = 0; v < m.V.rows(); ++v)
        if (on_cap(Eigen::Vector3d(m.V.row(v).transpose()))) cap.push_back(r.roughness[v]);
      mean[k][i] = mean_where(m, r.roughness, on_cap);
      p99[k][i] = percentile(cap, 99);
      const double smooth = mean_where(m, r.roughness, off_cap);
      EXPECT_GT(mean[k][i], 10 * smooth) << "rule " << k << " n " << n;
      ++i;
    }
  }
  const auto drift = [](const double x[2]) { return std::abs(x[1] / x[0] - 1); };
  // Measured: cap mean 0.734 / 0.632 (eps/2) vs 0.627 / 0.531 (paper), p99 1.58 / 1.37 vs
  // 1.47 / 1.15 (fine / coarse): drifts 14 % vs 15 % (mean), 13 % vs 21 % (p99).
  EXPECT_LT(drift(mean[0]), drift(mean[1]))
      << mean[0][0] << " / " << mean[0][1] << " vs " << mean[1][0] << " / " << mean[1][1];
  EXPECT_LT(drift(p99[0]), drift(p99[1]))
      << p99[0][0] << " / " << p99[0][1] << " vs " << p99[1][0] << " / " << p99[1][1];
}

TEST(Roughness, MonotoneInNoiseAmplitude) {
  double previous = -1;
  for (const double a : {0.0, 0.001, 0.002, 0.004}) {
    const TriMesh m = rough_cap_sphere(48, a);
    const double cap = mean_where(m, roughness_of(m, cap_options()).roughness, on_cap);
    EXPECT_GT(cap, previous) << "amplitude " << a;
    previous = cap;
  }
}

// R is computed on the mesh normalised to L = 1 (L = largest side of the axis-aligned
// bounding box). Scaling by a power of two is exact in floating point: bit-identical values.
// A translation with an exact rotation (a cyclic permutation of the axes) keeps L and changes
// only rounding. A general rotation also changes L (the box of a polyhedral sphere is not
// rotation invariant), hence the relative radii, slightly.
TEST(Roughness, InvariantToSimilarity) {
  const TriMesh m = rough_cap_sphere(40, 0.003);
  const Roughness base = roughness_of(m, cap_options());
  const Roughness scaled =
      roughness_of(shapes::transformed(m, {0, 0, 1}, 0, {0, 0, 0}, 8.0), cap_options());
  EXPECT_EQ(base.roughness, scaled.roughness);

  TriMesh moved = m;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    moved.V.row(v) << m.V(v, 1) + 3.25, m.V(v, 2) - 1.5, m.V(v, 0) + 7.0;
  const Roughness r = roughness_of(moved, cap_options());
  const double tol = 1e-6 * base.roughness.maxCoeff();
  Eigen::Index close = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    close += std::abs(r.roughness[v] - base.roughness[v]) <= tol;
  // Rounding can move a vertex lying on a window's sphere across it: nearly all agree.
  EXPECT_GT(static_cast<double>(close), 0.99 * static_cast<double>(m.V.rows()));

  const Roughness rotated =
      roughness_of(shapes::transformed(m, {1, -2, 0.5}, 0.9, {3, 1, -7}, 1.0), cap_options());
  EXPECT_NEAR(rotated.roughness.mean(), base.roughness.mean(), 0.02 * base.roughness.mean());
}

TEST(Roughness, BitIdenticalForAnyThreadCount) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh m = rough_cap_sphere(40, 0.003, 4);
  set_thread_count(1);
  const Roughness one = roughness_of(m, cap_options());
  set_thread_count(2);
  const Roughness two = roughness_of(m, cap_options());
  set_thread_count(0);
  EXPECT_EQ(one.roughness, two.roughness);
  EXPECT_EQ(one.kav_smoothed, two.kav_smoothed);
}

// Degenerate input has a defined result: an isolated vertex and a zero-area face give
// finite values, and the isolated vertex (no window to smooth) gets R = 0.
TEST(Roughness, DegenerateInputIsDefined) {
  TriMesh m = rough_cap_sphere(12, 0.01);
  const auto nv = m.V.rows();
  m.V.conservativeResize(nv + 1, 3);
  m.V.row(nv) << 0.1, 0.1, 0.1;  // isolated, inside the sphere
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << 0, 0, 1;  // repeated index
  RoughnessOptions o;
  o.scale = 0.05;
  const Roughness r = roughness_of(m, o);
  EXPECT_TRUE(r.roughness.allFinite());
  EXPECT_TRUE(r.kav.allFinite() && r.kav_smoothed.allFinite());
  EXPECT_EQ(r.roughness[nv], 0.0);
}

// Several scales in one call: the shared order, adjacency and (where rho repeats) k_max of
// the original give each map bit for bit as its own call, under both kinds of radius rule.
TEST(Roughness, SeveralScalesEqualSingleRuns) {
  const TriMesh m = rough_cap_sphere(12, 0.01, 5);
  const std::vector<double> scales = {0.04, 0.02, 0.04 * 1.5};
  for (const RoughnessRadiusRule rule :
       {RoughnessRadiusRule::HalfScale, RoughnessRadiusRule::Fixed}) {
    RoughnessOptions o;
    o.radius_rule = rule;
    o.curvature_radius = 0.02;
    const std::vector<Roughness> maps = compute_roughness(m, o, scales);
    ASSERT_EQ(maps.size(), scales.size());
    for (size_t k = 0; k < scales.size(); ++k) {
      o.scale = scales[k];
      const Roughness one = compute_roughness(m, o);
      EXPECT_EQ(maps[k].scale, scales[k]);
      EXPECT_EQ(maps[k].curvature_radius, one.curvature_radius);
      EXPECT_EQ(maps[k].roughness, one.roughness) << "scale " << scales[k];
      EXPECT_EQ(maps[k].k_max, one.k_max);
      EXPECT_EQ(maps[k].kav, one.kav);
      EXPECT_EQ(maps[k].k_max_smoothed, one.k_max_smoothed);
      EXPECT_EQ(maps[k].kav_smoothed, one.kav_smoothed);
      EXPECT_EQ(maps[k].max_displacement, one.max_displacement);
    }
    // Different scales give different maps (the list is not one map repeated).
    EXPECT_NE(maps[0].roughness, maps[1].roughness);
  }
}

TEST(Roughness, SeveralScalesRefuseBadLists) {
  const TriMesh m = rough_cap_sphere(6, 0.01);
  RoughnessOptions o;
  EXPECT_THROW(compute_roughness(m, o, std::vector<double>{}), InvalidInput);
  EXPECT_THROW(compute_roughness(m, o, std::vector<double>{0.01, 0.3}), InvalidInput);
  EXPECT_THROW(compute_roughness(m, o, std::vector<double>{0.0}), InvalidInput);
  o.auto_scale = true;
  EXPECT_THROW(compute_roughness(m, o, std::vector<double>{0.01}), InvalidInput);
}

}  // namespace
}  // namespace asperity
