#include "asperity/metrics/distance.h"

#include <gtest/gtest.h>

#include "asperity/core/threads.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

TEST(SurfaceDistance, ZeroOnIdenticalMeshes) {
  const TriMesh m = shapes::geodesic_sphere(10);
  const SurfaceDistance d = surface_distance(m, m);
  EXPECT_EQ(d.rms(), 0.0);
  EXPECT_EQ(d.hausdorff(), 0.0);
  EXPECT_EQ(d.vertex_distance_b.cwiseAbs().maxCoeff(), 0.0);
}

// The second mesh is the first plus two unreferenced vertices: the same surface, more rows.
// The identical-mesh shortcut used to compare the V matrices of different sizes (a heap
// over-read under ASan, Eigen's size assertion in a Debug build).
TEST(SurfaceDistance, SecondMeshWithExtraUnreferencedVertices) {
  const TriMesh a = shapes::geodesic_sphere(8);
  TriMesh b = a;
  const Eigen::Index n = a.V.rows();
  b.V.conservativeResize(n + 2, 3);
  b.V.row(n) << 3.0, 0.0, 0.0;        // 2 outside the unit sphere
  b.V.row(n + 1) = a.V.row(0) * 3.0;  // 2 outside, above vertex 0
  const SurfaceDistance d = surface_distance(a, b);
  // Unreferenced vertices are no samples (they are 2 away): both directions see the same
  // surface.
  EXPECT_NEAR(d.rms(), 0.0, 1e-12);
  EXPECT_NEAR(d.hausdorff(), 0.0, 1e-12);
  ASSERT_EQ(d.vertex_distance_b.size(), n + 2);
  EXPECT_NEAR(d.vertex_distance_b.head(n).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // The map still reports their distance to the surface of a: 2 above a vertex of the
  // polyhedron, 2 to 2 + the chord error (below h^2 / 2) in a direction between vertices.
  // Values are fractions of L (here 2).
  ASSERT_DOUBLE_EQ(d.L, 2.0);
  EXPECT_NEAR(d.L * d.vertex_distance_b[n + 1], 2.0, 1e-12);
  const double h = shapes::mean_edge(a);
  EXPECT_GE(d.L * d.vertex_distance_b[n], 2.0 - 1e-12);
  EXPECT_LE(d.L * d.vertex_distance_b[n], 2.0 + 0.5 * h * h);
  // And the other way round (the first mesh has the extra rows).
  const SurfaceDistance back = surface_distance(b, a);
  EXPECT_NEAR(back.rms(), 0.0, 1e-12);
  EXPECT_EQ(back.vertex_distance_b.size(), n);
}

// Two parallel sheets at distance 0.01 (the second with another triangulation): every sample
// is exactly 0.01 away, in both directions (L = 1).
TEST(SurfaceDistance, ParallelPlanes) {
  const TriMesh a = shapes::grid(20, 1.0);
  TriMesh b = shapes::grid(13, 1.0);
  b.V.col(2).array() += 0.01;
  const SurfaceDistance d = surface_distance(a, b);
  EXPECT_DOUBLE_EQ(d.L, 1.0);
  EXPECT_NEAR(d.rms_ab, 0.01, 1e-12);
  EXPECT_NEAR(d.rms_ba, 0.01, 1e-12);
  EXPECT_NEAR(d.hausdorff(), 0.01, 1e-12);
  EXPECT_NEAR(d.vertex_distance_b.maxCoeff(), 0.01, 1e-12);
  EXPECT_GT(d.samples_a, a.V.rows());
}

// Concentric spheres of radii 1 and 1.02 at different resolutions: distances are 0.02 up to the
// chord error of the coarser polyhedron (below 0.5 h^2 / r).
TEST(SurfaceDistance, ConcentricSpheres) {
  const TriMesh a = shapes::geodesic_sphere(30, 1.0), b = shapes::geodesic_sphere(17, 1.02);
  const SurfaceDistance d = surface_distance(a, b);
  const double h = shapes::mean_edge(b);
  EXPECT_NEAR(d.L * d.rms(), 0.02, 0.5 * h * h);
  EXPECT_NEAR(d.L * d.hausdorff(), 0.02, 0.5 * h * h + 1e-3);
  EXPECT_GE(d.hausdorff(), d.rms());
}

// The values are fractions of L, computed in the unit box: a pair of meshes scaled together
// by 1e+-100, 1e-200 or 1e+-300 gives the values at scale 1 (issue 21: at 1e-90 Hausdorff was
// 25x off, at 1e154 both were inf, and at 1e-200 the grid search ran for minutes). Checked on
// the parallel sheets (0.01 exactly at scale 1, L = 1) and on a jittered sphere against its
// value at scale 1.
TEST(SurfaceDistance, SameAtEveryScaleOfTheInput) {
  const TriMesh a = shapes::grid(20, 1.0);
  TriMesh b = shapes::grid(13, 1.0);
  b.V.col(2).array() += 0.01;
  const TriMesh s = shapes::geodesic_sphere(12);
  TriMesh noisy = s;
  shapes::jitter(noisy, 0.01, 4);
  const SurfaceDistance sphere1 = surface_distance(s, noisy);
  ASSERT_GT(sphere1.rms(), 0);
  for (const double k : {1e100, 1e-100, 1e-200, 1e300, 1e-300}) {
    const TriMesh ka{a.V * k, a.F}, kb{b.V * k, b.F};
    const SurfaceDistance d = surface_distance(ka, kb);
    EXPECT_NEAR(d.rms(), 0.01, 1e-12) << k;
    EXPECT_NEAR(d.hausdorff(), 0.01, 1e-12) << k;
    EXPECT_NEAR(d.vertex_distance_b.maxCoeff(), 0.01, 1e-12) << k;
    const SurfaceDistance ds =
        surface_distance(TriMesh{s.V * k, s.F}, TriMesh{noisy.V * k, noisy.F});
    EXPECT_NEAR(ds.rms(), sphere1.rms(), 1e-9 * sphere1.rms()) << k;
    EXPECT_NEAR(ds.hausdorff(), sphere1.hausdorff(), 1e-9 * sphere1.hausdorff()) << k;
    EXPECT_EQ(ds.samples_a, sphere1.samples_a) << k;
  }
}

TEST(SurfaceDistance, GrowsWithNoise) {
  const TriMesh m = shapes::geodesic_sphere(16);
  double previous = 0;
  for (const double a : {0.001, 0.002, 0.004}) {
    TriMesh noisy = m;
    shapes::jitter(noisy, a, 9);
    const SurfaceDistance d = surface_distance(m, noisy);
    EXPECT_GT(d.rms(), previous);
    EXPECT_LE(d.L * d.hausdorff(), std::sqrt(3.0) * a + 1e-12);  // no point moved further
    previous = d.rms();
  }
}

TEST(SurfaceDistance, BitIdenticalForOneAndTwoThreads) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh m = shapes::geodesic_sphere(16);
  TriMesh noisy = m;
  shapes::jitter(noisy, 0.003, 2);
  set_thread_count(1);
  const SurfaceDistance one = surface_distance(m, noisy);
  set_thread_count(2);
  const SurfaceDistance two = surface_distance(m, noisy);
  set_thread_count(0);
  EXPECT_EQ(one.rms_ab, two.rms_ab);
  EXPECT_EQ(one.hausdorff_ba, two.hausdorff_ba);
  EXPECT_EQ(one.vertex_distance_b, two.vertex_distance_b);
}

}  // namespace
}  // namespace asperity
