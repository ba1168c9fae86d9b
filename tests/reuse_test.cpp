// Work a caller has already done is reused: MSDM2 and the spectral basis take the caller's
// MeshReport instead of analysing the mesh again, with the same results.

#include <gtest/gtest.h>

#include <vector>

#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/errors.h"
#include "asperity/metrics/msdm2.h"
#include "shapes.h"

namespace asperity {
namespace {

struct Pair {
  TriMesh reference, test;
};

Pair sphere_pair() {
  Pair p;
  p.reference = shapes::geodesic_sphere(5, 1.0);
  p.test = p.reference;
  shapes::jitter(p.test, 0.01, 3);
  return p;
}

TEST(Reuse, Msdm2WithReportsIsBitIdentical) {
  const Pair p = sphere_pair();
  const MeshReport rr = analyze(p.reference), tr = analyze(p.test);
  const Msdm2Result plain = compute_msdm2(p.reference, p.test);
  const Msdm2Result given = compute_msdm2(p.reference, p.test, {}, &rr, &tr);
  EXPECT_GT(plain.value, 0);
  EXPECT_EQ(plain.value, given.value);
  EXPECT_EQ(plain.test_to_reference, given.test_to_reference);
  EXPECT_EQ(plain.reference_to_test, given.reference_to_test);
  EXPECT_EQ(plain.local, given.local);
}

TEST(Reuse, Msdm2UsesTheGivenReport) {
  const Pair p = sphere_pair();
  MeshReport rr = analyze(p.reference);
  rr.non_manifold_edges = 1;  // the report, not a new analysis, decides
  EXPECT_THROW(compute_msdm2(p.reference, p.test, {}, &rr), InvalidInput);
  MeshReport tr = analyze(p.test);
  tr.non_manifold_vertices = 2;
  EXPECT_THROW(compute_msdm2(p.reference, p.test, {}, nullptr, &tr), InvalidInput);
}

TEST(Reuse, SpectralBasisUsesTheGivenReport) {
  TriMesh mesh = shapes::geodesic_sphere(4, 1.0);
  const std::vector<double> rough(static_cast<size_t>(mesh.V.rows()), 0.0);
  const Segmentation seg = segment_by_roughness(mesh, rough, {.regions = 3});
  const MeshReport report = analyze(mesh);
  const SpectralBasis plain(mesh, seg), given(mesh, seg, &report);
  ASSERT_EQ(plain.regions(), given.regions());
  for (int32_t j = 0; j < plain.regions(); ++j)
    EXPECT_EQ(plain.eigenvectors(j), given.eigenvectors(j));
  MeshReport bad = report;
  bad.non_manifold_vertices = 1;
  EXPECT_THROW(SpectralBasis(mesh, seg, &bad), InvalidInput);
}

}  // namespace
}  // namespace asperity
