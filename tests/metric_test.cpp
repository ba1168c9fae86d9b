#include "asperity/metrics/msdm.h"

#include <gtest/gtest.h>

#include "asperity/core/errors.h"
#include "shapes.h"

namespace asperity {
namespace {

TriMesh msdm_sphere() {
  TriMesh m = shapes::geodesic_sphere(24, 0.5);
  shapes::displace(
      m, 0.003, shapes::bump_field(0.06, 4),
      [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d&) { return true; });
  return m;
}

TEST(Msdm, ZeroOnIdenticalMeshes) {
  const TriMesh m = msdm_sphere();
  const MsdmResult r = compute_msdm(m, m);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_EQ(r.local.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Msdm, GrowsWithNoiseAmplitude) {
  const TriMesh m = msdm_sphere();
  double previous = 0;
  for (const double a : {0.0005, 0.001, 0.002, 0.004}) {
    TriMesh noisy = m;
    shapes::jitter(noisy, a, 3);
    const double d = compute_msdm(m, noisy).value;
    EXPECT_GT(d, previous) << "amplitude " << a;
    EXPECT_LT(d, 1.0);
    previous = d;
  }
}

// The measure is built symmetrically (windows on both meshes, averaged covariance) and both
// meshes are expressed in the reference's L units: swapping them changes only which box sets
// L, identical here.
TEST(Msdm, SymmetricAndSimilarityInvariant) {
  const TriMesh m = msdm_sphere();
  TriMesh noisy = m;
  shapes::jitter(noisy, 0.001, 5);
  const double ab = compute_msdm(m, noisy).value;
  // Both meshes scaled by 4 and translated: same value up to rounding.
  const TriMesh ms = shapes::transformed(m, {0, 0, 1}, 0, {1, 2, 3}, 4.0);
  const TriMesh ns = shapes::transformed(noisy, {0, 0, 1}, 0, {1, 2, 3}, 4.0);
  EXPECT_NEAR(compute_msdm(ms, ns).value, ab, 1e-9);
  EXPECT_NEAR(compute_msdm(noisy, m).value, ab, 0.02 * ab);
}

TEST(Msdm, RefusesDifferentConnectivity) {
  const TriMesh a = shapes::geodesic_sphere(10), b = shapes::geodesic_sphere(11);
  EXPECT_THROW(compute_msdm(a, b), InvalidInput);
  TriMesh c = a;
  c.F.col(1).swap(c.F.col(2));
  EXPECT_THROW(compute_msdm(a, c), InvalidInput);
}

}  // namespace
}  // namespace asperity
