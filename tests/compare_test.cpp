// compare_meshes (metrics/compare.h), the one entry point of `asperity compare` and the
// Python module's compare: each metric gives what its own function gives, identical meshes
// give 0, and its JSON (metrics/compare_json.h) holds the fields of `compare --json`.

#include <gtest/gtest.h>

#include <string>

#include "asperity/core/errors.h"
#include "asperity/metrics/compare.h"
#include "asperity/metrics/compare_json.h"
#include "asperity/roughness/roughness.h"
#include "shapes.h"

namespace asperity {
namespace {

struct Pair {
  TriMesh reference, test;
};

const Pair& pair() {
  static const Pair p = [] {
    Pair x;
    x.reference = shapes::geodesic_sphere(4, 2.0);
    x.test = x.reference;
    shapes::jitter(x.test, 0.01, 3);
    return x;
  }();
  return p;
}

TEST(Compare, EachMetricIsItsOwnFunction) {
  const Pair& p = pair();
  const double L = bounding_box(p.reference).max_side();
  CompareOptions o;
  o.metric = MeshMetric::Msdm;
  const Comparison msdm = compare_meshes(p.reference, p.test, o);
  EXPECT_EQ(msdm.value, compute_msdm(p.reference, p.test).value);
  EXPECT_EQ(msdm.bbox_side, L);
  o.metric = MeshMetric::Msdm2;
  o.msdm2.scales = 2;
  const Comparison msdm2 = compare_meshes(p.reference, p.test, o);
  const Msdm2Result m2 = compute_msdm2(p.reference, p.test, o.msdm2);
  EXPECT_EQ(msdm2.value, m2.value);
  EXPECT_EQ(msdm2.reference_to_test, m2.reference_to_test);
  EXPECT_EQ(msdm2.test_to_reference, m2.test_to_reference);
  const SurfaceDistance d = surface_distance(p.reference, p.test);
  for (const MeshMetric m : {MeshMetric::Rms, MeshMetric::Hausdorff}) {
    o.metric = m;
    const Comparison c = compare_meshes(p.reference, p.test, o);
    const bool rms = m == MeshMetric::Rms;
    EXPECT_TRUE(c.is_distance());
    EXPECT_EQ(c.value, rms ? d.rms() : d.hausdorff());  // both fractions of L
    EXPECT_EQ(c.reference_to_test, rms ? d.rms_ab : d.hausdorff_ab);
    EXPECT_EQ(c.samples_test, d.samples_b);
    ASSERT_EQ(c.local.size(), p.test.V.rows());
    EXPECT_EQ(c.local.maxCoeff(), d.vertex_distance_b.maxCoeff());
  }
}

TEST(Compare, IdenticalMeshesGiveZero) {
  const Pair& p = pair();
  for (const auto& [name, m] : mesh_metric_names()) {
    CompareOptions o;
    o.metric = m;
    o.msdm2.scales = 1;
    EXPECT_EQ(compare_meshes(p.reference, p.reference, o).value, 0.0) << name;
    EXPECT_EQ(mesh_metric_name(m), name);
  }
  EXPECT_EQ(msdm2_direction_name(Msdm2Direction::TestToReference), "test-to-reference");
}

TEST(Compare, JsonHoldsTheReportFields) {
  const Pair& p = pair();
  CompareOptions o;
  o.metric = MeshMetric::Rms;
  const std::string j = to_json(compare_meshes(p.reference, p.test, o), "a.off", "b.off").str();
  for (const char* key :
       {"\"metric\": \"rms\"", "\"value_absolute\"", "\"units\": \"L\"", "\"reference\": \"a.off\"",
        "\"test\": \"b.off\"", "\"one_sided\"", "\"samples_per_vertex\": 10"})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
  EXPECT_LT(j.find("\"metric\""), j.find("\"reference\""));
  EXPECT_LT(j.find("\"bbox_side\""), j.find("\"parameters\""));
  o.metric = MeshMetric::Msdm2;
  o.msdm2.scales = 1;
  const std::string j2 = to_json(compare_meshes(p.reference, p.test, o), "a.off", "b.off").str();
  EXPECT_EQ(j2.find("\"one_sided\""), std::string::npos);
  EXPECT_NE(j2.find("\"direction\": \"symmetric\""), std::string::npos) << j2;
}

// One policy for every door: each metric refuses a non-manifold mesh (two triangles that share
// one vertex only), on either side, with or without the caller's reports.
TEST(Compare, EveryMetricRefusesANonManifoldMesh) {
  TriMesh bowtie;
  bowtie.V.resize(5, 3);
  bowtie.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0.1, 0, -1, 0.2;
  bowtie.F.resize(2, 3);
  bowtie.F << 0, 1, 2, 0, 3, 4;
  const TriMesh& good = pair().reference;
  for (const auto& [name, metric] : mesh_metric_names()) {
    CompareOptions o;
    o.metric = metric;
    EXPECT_THROW(compare_meshes(bowtie, bowtie, o), InvalidInput) << name;
    const MeshReport report = analyze(bowtie);
    EXPECT_THROW(compare_meshes(bowtie, bowtie, o, &report, &report), InvalidInput) << name;
    if (metric != MeshMetric::Msdm) {  // MSDM needs one connectivity for both
      EXPECT_THROW(compare_meshes(good, bowtie, o), InvalidInput) << name;
    }
  }
}

TEST(RoughnessRadiusRule, ARadiusAloneMeansFixed) {
  EXPECT_EQ(resolve_radius_rule(std::nullopt, false), RoughnessRadiusRule::HalfScale);
  EXPECT_EQ(resolve_radius_rule(std::nullopt, true), RoughnessRadiusRule::Fixed);
  EXPECT_EQ(resolve_radius_rule(RoughnessRadiusRule::AtLeastMeanEdge, true),
            RoughnessRadiusRule::AtLeastMeanEdge);
  EXPECT_EQ(resolve_radius_rule(RoughnessRadiusRule::HalfScale, false),
            RoughnessRadiusRule::HalfScale);
  EXPECT_THROW(resolve_radius_rule(RoughnessRadiusRule::HalfScale, true), InvalidInput);
  for (const auto& [name, rule] : roughness_radius_rule_names())
    EXPECT_EQ(roughness_radius_rule_name(rule), name);
  EXPECT_THROW(roughness_radius_rule_name(static_cast<RoughnessRadiusRule>(7)), InvalidInput);
}

}  // namespace
}  // namespace asperity
