#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "metrics/mepp_curvature.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

Eigen::Vector3d radial(const Eigen::Vector3d& p) {
  return p.normalized();
}
bool everywhere(const Eigen::Vector3d&) {
  return true;
}

// A sphere of radius 0.5 with triangulation-independent bumps (edge ~0.017 L), fine enough
// for the 0.01-0.02 L windows to reach past the 1-ring at the coarser scales.
TriMesh bumpy_sphere(int n = 32) {
  TriMesh m = shapes::geodesic_sphere(n, 0.5);
  shapes::displace(m, 0.01, shapes::bump_field(0.15, 4), radial, everywhere);
  return m;
}

TriMesh noisy(const TriMesh& m, double amplitude, uint32_t seed = 3) {
  TriMesh out = m;
  shapes::jitter(out, amplitude, seed);
  return out;
}

TEST(Msdm2, ZeroOnIdenticalMeshes) {
  const TriMesh m = bumpy_sphere();
  const Msdm2Result r = compute_msdm2(m, m);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.local.cwiseAbs().maxCoeff(), 0.0);
}

// The same surface with the face rows permuted is not bitwise identical, so it takes the full
// computation: the arithmetic itself must give exact zeros.
TEST(Msdm2, ZeroOnIdenticalSurfaceWithoutShortcut) {
  const TriMesh m = bumpy_sphere(24);
  TriMesh p = m;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) p.F.row(f) = m.F.row(m.F.rows() - 1 - f);
  const Msdm2Result r = compute_msdm2(m, p);
  EXPECT_EQ(r.test_to_reference, 0.0);
  EXPECT_EQ(r.reference_to_test, 0.0);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.local.cwiseAbs().maxCoeff(), 0.0);
}

// The test mesh is the reference plus unreferenced vertices: the same surface with more rows.
// The identical-mesh shortcut used to compare V matrices of different sizes (a heap over-read
// under ASan, Eigen's size assertion in a Debug build); unreferenced vertices take no part,
// so the full computation gives exact zeros.
TEST(Msdm2, ZeroWithExtraUnreferencedVertices) {
  const TriMesh m = bumpy_sphere(16);
  TriMesh extra = m;
  const Eigen::Index n = m.V.rows();
  extra.V.conservativeResize(n + 2, 3);
  extra.V.row(n) << 2.0, 0.0, 0.0;
  extra.V.row(n + 1) = m.V.row(0) * 1.5;
  using Pair = std::pair<const TriMesh*, const TriMesh*>;
  for (const auto& [ref, test] : {Pair{&m, &extra}, Pair{&extra, &m}}) {
    const Msdm2Result r = compute_msdm2(*ref, *test);
    EXPECT_EQ(r.test_to_reference, 0.0);
    EXPECT_EQ(r.reference_to_test, 0.0);
    EXPECT_EQ(r.value, 0.0);
    ASSERT_EQ(r.local.size(), test->V.rows());
    EXPECT_EQ(r.local.cwiseAbs().maxCoeff(), 0.0);
  }
}

// Identities between the directions hold at any size: the 5,762-vertex sphere suffices.
TEST(Msdm2, SymmetricIsMeanOfDirectionsAndSymmetric) {
  const TriMesh a = bumpy_sphere(24), b = noisy(a, 0.002);
  const Msdm2Result ab = compute_msdm2(a, b);
  EXPECT_GT(ab.test_to_reference, 0.0);
  EXPECT_GT(ab.reference_to_test, 0.0);
  EXPECT_EQ(ab.value, (ab.test_to_reference + ab.reference_to_test) / 2);
  const Msdm2Result ba = compute_msdm2(b, a);
  EXPECT_NEAR(ab.value, ba.value, 1e-15);
  EXPECT_EQ(ab.test_to_reference, ba.reference_to_test);
  EXPECT_EQ(ab.reference_to_test, ba.test_to_reference);
  const Msdm2Result t2r = compute_msdm2(a, b, {.direction = Msdm2Direction::TestToReference});
  const Msdm2Result r2t = compute_msdm2(a, b, {.direction = Msdm2Direction::ReferenceToTest});
  EXPECT_EQ(t2r.value, ab.test_to_reference);
  EXPECT_EQ(r2t.value, ab.reference_to_test);
  EXPECT_EQ(ab.local.size(), b.V.rows());
  EXPECT_LT(ab.value, 1.0);
}

// Not exact: moving the coordinates rounds them (~1e-16 L), which shifts sums at that level.
// L is the largest side of the axis-aligned box, so only rotations that permute the axes
// keep it; a quarter turn about z plus a translation is used.
TEST(Msdm2, InvariantToRigidMotion) {
  const TriMesh a = noisy(bumpy_sphere(), 0.0005, 7), b = noisy(a, 0.002);
  const Eigen::Vector3d axis(0, 0, 1), t(0.3, -0.2, 0.1);
  const double angle = std::acos(-1.0) / 2;
  const Msdm2Result r = compute_msdm2(a, b);
  const Msdm2Result m =
      compute_msdm2(shapes::transformed(a, axis, angle, t), shapes::transformed(b, axis, angle, t));
  EXPECT_NEAR(m.value, r.value, 1e-6 * r.value);
  EXPECT_NEAR(m.test_to_reference, r.test_to_reference, 1e-6 * r.value);
  EXPECT_NEAR(m.reference_to_test, r.reference_to_test, 1e-6 * r.value);
}

TEST(Msdm2, GrowsWithNoiseAmplitude) {
  const TriMesh m = bumpy_sphere();
  double previous = 0;
  for (const double a : {0.0005, 0.001, 0.002, 0.004}) {
    const double d = compute_msdm2(m, noisy(m, a)).value;
    EXPECT_GT(d, previous) << "amplitude " << a;
    EXPECT_LT(d, 1.0);
    previous = d;
  }
}

TEST(Msdm2, WorksAcrossConnectivities) {
  auto shape = [](int n) {
    TriMesh m = shapes::geodesic_sphere(n, 0.5);
    shapes::displace(m, 0.01, shapes::bump_field(0.3, 5), radial, everywhere);
    return m;
  };
  const TriMesh coarse = shape(20), fine = shape(27);
  const double same = compute_msdm2(coarse, fine).value;
  const double worse = compute_msdm2(coarse, noisy(fine, 0.004)).value;
  EXPECT_GT(same, 0.0);
  EXPECT_LT(same, 0.2);
  EXPECT_GT(worse, 1.5 * same);
}

TEST(Msdm2, RefusesNonManifoldInputAndBadScales) {
  const TriMesh m = shapes::geodesic_sphere(4);
  TriMesh fin = m;  // a third face on the edge of face 0
  fin.V.conservativeResize(m.V.rows() + 1, 3);
  fin.V.row(m.V.rows()) = Eigen::RowVector3d(2, 2, 2);
  fin.F.conservativeResize(m.F.rows() + 1, 3);
  fin.F.row(m.F.rows()) << m.F(0, 0), m.F(0, 1), static_cast<int32_t>(m.V.rows());
  EXPECT_THROW(compute_msdm2(m, fin), InvalidInput);
  EXPECT_THROW(compute_msdm2(fin, m), InvalidInput);
  EXPECT_THROW(compute_msdm2(m, m, {.scales = 0}), InvalidInput);
  EXPECT_THROW(compute_msdm2(m, m, {.scales = 11}), InvalidInput);
}

TEST(Msdm2, BitIdenticalForOneAndTwoThreads) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh a = bumpy_sphere(24), b = noisy(a, 0.002);  // 5,762 vertices: any size shows it
  set_thread_count(1);
  const Msdm2Result one = compute_msdm2(a, b);
  set_thread_count(2);
  const Msdm2Result two = compute_msdm2(a, b);
  set_thread_count(0);
  EXPECT_EQ(one.value, two.value);
  EXPECT_EQ(one.test_to_reference, two.test_to_reference);
  EXPECT_EQ(one.reference_to_test, two.reference_to_test);
  EXPECT_TRUE(one.local == two.local);
}

// The MEPP walk skips the edges that do not point away from the centre, so on a unit sphere
// (k = 1) it reads about 0.76-0.86 at rho = 2-8 edge lengths (spec §2.2 table); the exact
// variant would read 0.9-1.04 there.
TEST(Msdm2MeppCurvature, BiasedLowOnUnitSphere) {
  const TriMesh m = shapes::geodesic_sphere(16, 1.0);  // 2562 vertices
  const Adjacency adj = build_adjacency(m);
  const Positions normals = detail::mepp_face_normals(m);
  const double h = shapes::mean_edge(m);
  for (const double f : {2.0, 4.0, 8.0}) {
    const detail::MeppCurvature k = detail::mepp_curvature(m, adj, normals, f * h);
    EXPECT_GT(k.k_max.minCoeff(), 0.72) << f;
    EXPECT_LT(k.k_max.maxCoeff(), 0.89) << f;
    EXPECT_GT(k.k_min.minCoeff(), 0.6) << f;  // elliptic: same sign as kmax
    EXPECT_LE((k.k_min - k.k_max).maxCoeff(), 0.0) << f;
  }
}

}  // namespace
}  // namespace asperity
