// PreparedMesh (core/prepared_mesh.h): the report, box and adjacency derived once give the
// same results as the plain-mesh entry points, and every command derives them once per mesh.

#include "asperity/core/prepared_mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/codec/codec.h"
#include "asperity/codec/codec_target.h"
#include "asperity/core/toolkit.h"
#include "asperity/experiments/compression.h"
#include "asperity/experiments/simplification.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/estimators.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/roughness/classes.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/roughness.h"
#include "asperity/runs/process.h"
#include "shapes.h"

namespace asperity {
namespace {
namespace fs = std::filesystem;

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

void expect_same_map(const Roughness& a, const Roughness& b) {
  EXPECT_TRUE(same_bits(a.roughness, b.roughness));
  EXPECT_TRUE(same_bits(a.k_max, b.k_max));
  EXPECT_TRUE(same_bits(a.kav, b.kav));
  EXPECT_TRUE(same_bits(a.k_max_smoothed, b.k_max_smoothed));
  EXPECT_TRUE(same_bits(a.kav_smoothed, b.kav_smoothed));
  EXPECT_EQ(a.curvature_radius, b.curvature_radius);
  EXPECT_EQ(a.mean_edge, b.mean_edge);
  EXPECT_EQ(a.scale, b.scale);
  EXPECT_EQ(a.suggested_scale, b.suggested_scale);
  EXPECT_EQ(a.bbox_side, b.bbox_side);
  EXPECT_EQ(a.max_displacement, b.max_displacement);
  EXPECT_EQ(a.flipped_faces_fraction, b.flipped_faces_fraction);
}

void expect_same_report(const MeshReport& a, const MeshReport& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.counts(), b.counts());
  EXPECT_EQ(a.bbox.min, b.bbox.min);
  EXPECT_EQ(a.bbox.max, b.bbox.max);
}

// A jittered sphere (not in spatial order: the jitter and the subdivision numbering).
TriMesh sphere() {
  TriMesh m = shapes::geodesic_sphere(8, 1.0);
  shapes::jitter(m, 0.01, 3);
  return m;
}

// Three triangles on one edge (a non-manifold edge) and two fans on one vertex (a bowtie),
// plus a duplicate face, a zero-area face on its own vertices and an unreferenced vertex.
TriMesh defective() {
  TriMesh m;
  m.V.resize(12, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1,  // fin on edge 0-1
      2, 1, 0, 2, -1, 0,                                      // bowtie wing at vertex 1
      3, 3, 3,                                                // unreferenced
      5, 5, 5, 6, 6, 6, 7, 7, 7,                              // collinear: zero area
      0, 1, 0;
  m.F.resize(7, 3);
  m.F << 0, 1, 2, 0, 3, 1, 0, 1, 4,  // three faces on edge {0, 1}
      1, 5, 6,                       // a second fan at vertex 1
      1, 5, 6,                       // its duplicate
      8, 9, 10,                      // degenerate (zero area), a component of its own
      2, 11, 0;
  return m;
}

TEST(PreparedMesh, ReportIsTheMeshsReport) {
  // Counts known from the construction, then equal to analyze() of the plain mesh.
  const PreparedMesh cube = prepare_mesh(shapes::cube(4));
  EXPECT_EQ(cube.report.euler_characteristic, 2);
  EXPECT_EQ(cube.report.components, 1);
  EXPECT_EQ(cube.report.boundary_edges, 0);
  EXPECT_TRUE(cube.report.clean());
  const PreparedMesh grid = prepare_mesh(shapes::grid(6));
  EXPECT_EQ(grid.report.boundary_loops, 1);
  EXPECT_EQ(grid.report.boundary_edges, 4 * 6);
  const PreparedMesh bad = prepare_mesh(defective());
  EXPECT_EQ(bad.report.non_manifold_edges, 1);
  EXPECT_EQ(bad.report.non_manifold_vertices, 1);
  EXPECT_EQ(bad.report.unreferenced_vertices, 1);
  EXPECT_EQ(bad.report.duplicate_faces, 1);
  EXPECT_EQ(bad.report.degenerate_faces, 1);
  EXPECT_EQ(bad.report.components, 2);
  for (const TriMesh& m : {shapes::cube(4), shapes::grid(6), defective(), sphere()})
    expect_same_report(prepare_mesh(m).report, analyze(m));
  // The cube [-1/2, 1/2]^3: L = 1 about the origin.
  EXPECT_DOUBLE_EQ(cube.L(), 1.0);
  EXPECT_LT(cube.centre().norm(), 1e-15);
}

TEST(PreparedMesh, RefusesWhatRequireValidRefuses) {
  TriMesh m = sphere();
  m.V(3, 1) = std::nan("");
  EXPECT_THROW(prepare_mesh(m), InvalidInput);
  EXPECT_THROW(prepare_mesh(TriMesh{}), InvalidInput);
}

TEST(PreparedMesh, RoughnessIsBitIdenticalToThePlainMesh) {
  const TriMesh m = sphere();
  const PreparedMesh p = prepare_mesh(m);
  RoughnessOptions o;
  o.scale = 0.03;
  expect_same_map(compute_roughness(p, o), compute_roughness(m, o));
  o.radius_rule = RoughnessRadiusRule::AtLeastMeanEdge;
  expect_same_map(compute_roughness(p, o), compute_roughness(m, o));
  o.radius_rule = RoughnessRadiusRule::Fixed;
  o.curvature_radius = 0.02;
  expect_same_map(compute_roughness(p, o), compute_roughness(m, o));
  RoughnessOptions a;
  a.auto_scale = true;
  expect_same_map(compute_roughness(p, a), compute_roughness(m, a));
  const std::vector<double> scales = {0.02, 0.04, 0.03};
  const std::vector<Roughness> x = compute_roughness(p, RoughnessOptions{}, scales),
                               y = compute_roughness(m, RoughnessOptions{}, scales);
  ASSERT_EQ(x.size(), 3u);
  ASSERT_EQ(y.size(), 3u);
  for (size_t k = 0; k < 3; ++k) expect_same_map(x[k], y[k]);
  // A non-manifold mesh keeps its vertex -> face table (the curvature's normals need it).
  const TriMesh fin = defective();
  const PreparedMesh pf = prepare_mesh(fin);
  EXPECT_TRUE(pf.adjacency.has_vertex_faces());
  EXPECT_FALSE(p.adjacency.has_vertex_faces());
  expect_same_map(compute_roughness(pf, RoughnessOptions{}), compute_roughness(fin, {}));
}

TEST(PreparedMesh, EncodeIsByteIdenticalToThePlainMesh) {
  const TriMesh m = sphere();
  const PreparedMesh p = prepare_mesh(m);
  for (const QuantizationMode mode :
       {QuantizationMode::Static, QuantizationMode::TwoLevel, QuantizationMode::Continuous}) {
    CodecOptions o;
    o.mode = mode;
    EXPECT_EQ(encode_mesh(p, o), encode_mesh(m, o)) << name_of(mode);
  }
  // The target search encodes many settings: the same choice and stream.
  const CompressionTarget target{TargetMetric::Rms, 2e-4};
  const TargetSearch a = compress_to_target(p, target), b = compress_to_target(m, target);
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.candidates.size(), b.candidates.size());
  EXPECT_EQ(a.stream, b.stream);
}

TEST(PreparedMesh, ClassesAreTheSameLabels) {
  const TriMesh m = sphere();
  const PreparedMesh p = prepare_mesh(m);
  const Roughness r = compute_roughness(p, RoughnessOptions{});
  for (const double beta : {0.5, 2.0}) {
    const TwoClasses a = mrf_two_classes(p, span_of(r.roughness), {.beta = beta}),
                     b = mrf_two_classes(m, span_of(r.roughness), {.beta = beta});
    EXPECT_EQ(a.rough, b.rough);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_GT(a.rough_count, 0);
    EXPECT_LT(a.rough_count, m.V.rows());
  }
}

// Every field of two adjacencies, element for element (the CSR rows in the same order).
void expect_same_adjacency(const Adjacency& a, const Adjacency& b) {
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.neighbors, b.neighbors);
  EXPECT_EQ(a.edge_of, b.edge_of);
  EXPECT_EQ(a.edge_vertices, b.edge_vertices);
  EXPECT_EQ(a.edge_faces, b.edge_faces);
  EXPECT_EQ(a.edge_face_count, b.edge_face_count);
  EXPECT_EQ(a.face_offsets, b.face_offsets);
  EXPECT_EQ(a.faces, b.faces);
}

TEST(PreparedMesh, InputOrderAdjacencyIsTheAdjacencyOfTheInput) {
  // The renumbered-back adjacency of the prepared mesh against build_adjacency of the plain
  // mesh, on shapes whose input order is far from the spatial one, a non-manifold mesh (its
  // table kept) and faces with a repeated index (one edge each, one corner per vertex).
  TriMesh repeated = defective();
  repeated.F.conservativeResize(repeated.F.rows() + 2, 3);
  repeated.F.row(repeated.F.rows() - 2) << 3, 3, 4;
  repeated.F.row(repeated.F.rows() - 1) << 5, 5, 5;
  TriMesh shuffled = sphere();
  {
    // Reverse the vertex numbering: the spatial order then differs from the input's.
    const auto n = static_cast<int32_t>(shuffled.V.rows());
    shuffled.V = shuffled.V.colwise().reverse().eval();
    for (Eigen::Index f = 0; f < shuffled.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) shuffled.F(f, k) = n - 1 - shuffled.F(f, k);
  }
  for (const TriMesh& m :
       {sphere(), shuffled, shapes::cube(4), shapes::grid(6), defective(), repeated}) {
    const PreparedMesh p = prepare_mesh(m);
    const PassCounts before = pass_counts();
    const Adjacency a = input_order_adjacency(p);
    EXPECT_EQ(pass_counts().adjacencies, before.adjacencies);
    expect_same_adjacency(a, build_adjacency(m));
  }
}

TEST(PreparedMesh, InputOrderEntryPointsAreBitIdenticalToThePlainMesh) {
  for (const TriMesh& m : {sphere(), defective()}) {
    const PreparedMesh p = prepare_mesh(m);
    const Adjacency adj = build_adjacency(m);
    for (const RadiusRule rule : {RadiusRule::Fixed, RadiusRule::AtLeastMeanEdge}) {
      CurvatureOptions o;
      o.rule = rule;
      const Curvature a = compute_curvature(p, o), b = compute_curvature(m, adj, o);
      EXPECT_TRUE(same_bits(a.k_max, b.k_max));
      EXPECT_TRUE(same_bits(a.k_min, b.k_min));
      EXPECT_EQ(a.radius, b.radius);
    }
    const ScaleSuggestion s = suggest_scale(p), t = suggest_scale(m);
    EXPECT_EQ(s.mean_edge, t.mean_edge);
    EXPECT_EQ(s.mean_edge_absolute, t.mean_edge_absolute);
    EXPECT_EQ(s.ring_radius, t.ring_radius);
    EXPECT_EQ(s.scale, t.scale);
    for (const RoughnessMethod method :
         {RoughnessMethod::GeometricLaplacian, RoughnessMethod::M1, RoughnessMethod::M2,
          RoughnessMethod::CurvatureVariance, RoughnessMethod::Fmpd})
      EXPECT_TRUE(same_bits(estimate_roughness(p, method), estimate_roughness(m, method)))
          << method_name(method);
  }
  const TriMesh m = sphere();
  const PreparedMesh p = prepare_mesh(m);
  const Roughness r = compute_roughness(p, RoughnessOptions{});
  const Segmentation a = segment_by_roughness(p, span_of(r.roughness), {.regions = 6}),
                     b = segment_by_roughness(m, span_of(r.roughness), {.regions = 6});
  EXPECT_EQ(a.face_region, b.face_region);
  EXPECT_EQ(a.vertex_region, b.vertex_region);
}

TEST(PreparedMesh, DerivesOneBoxAndOneAdjacency) {
  const TriMesh m = sphere();
  PassCounts before = pass_counts();
  const PreparedMesh p = prepare_mesh(m);
  PassCounts after = pass_counts();
  EXPECT_EQ(after.bounding_boxes - before.bounding_boxes, 1);
  EXPECT_EQ(after.adjacencies - before.adjacencies, 1);
  // The roughness of a prepared mesh builds no adjacency; of a plain mesh, one.
  before = pass_counts();
  compute_roughness(p, RoughnessOptions{});
  after = pass_counts();
  EXPECT_EQ(after.adjacencies - before.adjacencies, 0);
  before = pass_counts();
  compute_roughness(m, RoughnessOptions{});
  EXPECT_EQ(pass_counts().adjacencies - before.adjacencies, 1);
}

TEST(PreparedMesh, MetricsAndTheWatermarkBasisAreBitIdenticalToThePlainMesh) {
  // The experiments compare their prepared input with meshes they derive from it.
  const TriMesh m = sphere();
  const PreparedMesh p = prepare_mesh(m);
  TriMesh moved = m;
  shapes::jitter(moved, 0.002, 5);
  const MsdmResult a = compute_msdm(p, moved), b = compute_msdm(m, moved);
  EXPECT_EQ(a.value, b.value);
  EXPECT_TRUE(same_bits(a.local, b.local));
  const Msdm2Result c = compute_msdm2(p, moved), d = compute_msdm2(m, moved);
  EXPECT_EQ(c.value, d.value);
  EXPECT_EQ(c.test_to_reference, d.test_to_reference);
  EXPECT_EQ(c.reference_to_test, d.reference_to_test);
  EXPECT_TRUE(same_bits(c.local, d.local));
  EXPECT_GT(c.value, 0);
  // A non-manifold reference is refused by both, with the same message.
  const PreparedMesh bad = prepare_mesh(defective());
  std::string plain, prepared;
  try {
    compute_msdm2(defective(), defective());
  } catch (const InvalidInput& e) {
    plain = e.what();
  }
  try {
    compute_msdm2(bad, defective());
  } catch (const InvalidInput& e) {
    prepared = e.what();
  }
  EXPECT_FALSE(plain.empty());
  EXPECT_EQ(prepared, plain);
  // Roughness, regions and the spectral basis the watermark embeds with.
  const WatermarkAnalysis x = analyse_for_watermark(p), y = analyse_for_watermark(m);
  expect_same_map(x.roughness, y.roughness);
  EXPECT_EQ(x.segmentation.vertex_region, y.segmentation.vertex_region);
  ASSERT_EQ(x.basis->regions(), y.basis->regions());
  for (int32_t j = 0; j < x.basis->regions(); ++j) {
    EXPECT_EQ(x.basis->vertices(j), y.basis->vertices(j));
    const Eigen::MatrixXd &u = x.basis->eigenvectors(j), &v = y.basis->eigenvectors(j);
    ASSERT_EQ(u.size(), v.size());
    if (u.size() == 0) continue;  // an empty region's basis has no data (memcmp of null is UB)
    EXPECT_EQ(std::memcmp(u.data(), v.data(), sizeof(double) * static_cast<size_t>(u.size())), 0);
  }
  // The MSDM2 target search: the same candidates, measures and stream.
  const CompressionTarget target{TargetMetric::Msdm2, 0.1};
  const TargetSearch s = search_target(p, target), t = search_target(m, target);
  ASSERT_EQ(s.candidates.size(), t.candidates.size());
  for (size_t k = 0; k < s.candidates.size(); ++k)
    EXPECT_TRUE(s.candidates[k].metric == t.candidates[k].metric ||
                (std::isnan(s.candidates[k].metric) && std::isnan(t.candidates[k].metric)));
  EXPECT_EQ(s.stream, t.stream);
}

// ------------------------------------------------------------------- the commands, counted

// The passes a child process printed (ASPERITY_COUNT_PASSES), or {-1, -1}.
PassCounts passes_of(const std::string& out) {
  PassCounts c{-1, -1};
  const size_t at = out.find("asperity: passes: ");
  long long b = -1, a = -1;
  if (at != std::string::npos &&
      std::sscanf(out.c_str() + at, "asperity: passes: %lld bounding boxes, %lld adjacencies", &b,
                  &a) == 2)
    c = {b, a};
  return c;
}

class CommandPasses : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("asperity_passes_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write_mesh(path("a.off"), sphere());
    TriMesh b = shapes::cube(5);
    shapes::jitter(b, 0.005, 9);
    write_mesh(path("b.off"), b);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // quiet: pass --quiet (info has none: it prints its report and no warnings).
  PassCounts run(const std::string& args, bool quiet = true) const {
    const runs::ProcessResult r =
        runs::run_process("ASPERITY_COUNT_PASSES=1 " + std::string(ASPERITY_CLI) + " " + args +
                          (quiet ? " --quiet" : ""));
    EXPECT_EQ(r.code, 0) << args << "\n" << r.out;
    return passes_of(r.out);
  }
  // The bounding boxes the library's roughness takes on its own, on a prepared mesh (those of
  // the unit mesh inside it): a command may add only the one of prepare_mesh.
  static int64_t roughness_boxes(const std::string& file, const RoughnessOptions& o,
                                 std::span<const double> scales = {}) {
    const PreparedMesh p = prepare_mesh(read_mesh(file));
    const PassCounts before = pass_counts();
    if (scales.empty())
      compute_roughness(p, o);
    else
      compute_roughness(p, o, scales);
    return pass_counts().bounding_boxes - before.bounding_boxes;
  }
  fs::path dir_;
};

TEST_F(CommandPasses, RoughnessAnalysesTheMeshOnce) {
  const PassCounts one =
      run("roughness " + path("a.off") + " -o " + path("a.ply") + " --json " + path("a.json"));
  EXPECT_EQ(one.adjacencies, 1);
  EXPECT_EQ(one.bounding_boxes, roughness_boxes(path("a.off"), {}) + 1);
  const std::vector<double> scales = {0.01, 0.02};
  const PassCounts two =
      run("roughness " + path("a.off") + " -o " + path("b.ply") + " --scale 0.01,0.02");
  EXPECT_EQ(two.adjacencies, 1);
  EXPECT_EQ(two.bounding_boxes, roughness_boxes(path("a.off"), {}, scales) + 1);
}

TEST_F(CommandPasses, BatchAnalysesEachMeshOnce) {
  const PassCounts c = run("batch " + path("a.off") + " " + path("b.off") + " -o " + path("out"));
  EXPECT_EQ(c.adjacencies, 2);
  EXPECT_EQ(c.bounding_boxes,
            roughness_boxes(path("a.off"), {}) + roughness_boxes(path("b.off"), {}) + 2);
}

TEST_F(CommandPasses, RenderMaskNoiseAndCompressAnalyseTheMeshOnce) {
  const PassCounts render = run("render " + path("a.off") + " -o " + path("a.png"));
  EXPECT_EQ(render.adjacencies, 1);
  const PassCounts noise =
      run("mask-noise " + path("a.off") + " -o " + path("n.off") + " --on rough --rms 0.001");
  EXPECT_EQ(noise.adjacencies, 1);
  const PassCounts codec =
      run("compress " + path("a.off") + " -o " + path("a.asp") + " --mode two-level");
  EXPECT_EQ(codec.adjacencies, 1);
  EXPECT_EQ(codec.bounding_boxes, roughness_boxes(path("a.off"), {}) + 1);
}

TEST_F(CommandPasses, CurvatureInfoAndSegmentAnalyseTheMeshOnce) {
  // Curvature and info need no box beyond prepare_mesh's; segment only the roughness's.
  const PassCounts k = run("curvature " + path("a.off") + " -o " + path("k.ply"));
  EXPECT_EQ(k.adjacencies, 1);
  EXPECT_EQ(k.bounding_boxes, 1);
  const PassCounts info = run("info " + path("a.off"), false);
  EXPECT_EQ(info.adjacencies, 1);
  EXPECT_EQ(info.bounding_boxes, 1);
  const PassCounts seg = run("segment " + path("a.off") + " -o " + path("s.ply"));
  EXPECT_EQ(seg.adjacencies, 1);
  EXPECT_EQ(seg.bounding_boxes, roughness_boxes(path("a.off"), {}) + 1);
}

TEST_F(CommandPasses, RivalsAndTheContinuousCodecAnalyseTheMeshOnce) {
  for (const char* method : {"gl", "m1", "m2", "curvature-variance", "fmpd"}) {
    const PassCounts c =
        run("roughness " + path("a.off") + " -o " + path("r.ply") + " --method " + method);
    EXPECT_EQ(c.adjacencies, 1) << method;
  }
  const PassCounts codec =
      run("compress " + path("a.off") + " -o " + path("c.asp") + " --mode continuous");
  EXPECT_EQ(codec.adjacencies, 1);
  EXPECT_EQ(codec.bounding_boxes, roughness_boxes(path("a.off"), {}) + 1);
}

// The experiments analyse each input once: its adjacency is built when it is loaded and never
// again; what they build beyond it belongs to the meshes they derive (simplified levels,
// noisy, watermarked and decoded copies), each counted below from what the experiment makes.
TEST_F(CommandPasses, ExperimentsAnalyseEachInputOnce) {
  // estimators: six estimators on the one prepared input; the boxes beyond prepare_mesh's are
  // those the estimators take on a prepared mesh.
  const PassCounts est = run("experiment estimators " + path("a.off") + " -o " + path("e"));
  EXPECT_EQ(est.adjacencies, 1);
  {
    const PreparedMesh p = prepare_mesh(read_mesh(path("a.off")));
    const PassCounts before = pass_counts();
    for (const RoughnessMethod method : experiments::all_methods())
      if (method == RoughnessMethod::Lavoue2009)
        compute_roughness(p, RoughnessOptions{});
      else
        estimate_roughness(p, method);
    EXPECT_EQ(est.bounding_boxes, pass_counts().bounding_boxes - before.bounding_boxes + 1);
  }
  // simplification: each level's mesh is prepared once for its six estimators.
  for (const std::string targets : {"300", "300,200"}) {
    const int levels = targets == "300" ? 1 : 2;
    const PassCounts c = run("experiment simplification " + path("a.off") + " -o " +
                             path("s" + targets) + " --targets " + targets);
    EXPECT_EQ(c.adjacencies, 1 + levels) << targets;
  }
  // masking: per level two noisy copies, each analysed by MSDM2 (its report and its own
  // adjacency); MSDM and MSDM2 take the input's from its preparation.
  for (const std::string levels : {"0.001", "0.001,0.002"}) {
    const int n = levels == "0.001" ? 1 : 2;
    const PassCounts c = run("experiment masking " + path("a.off") + " -o " + path("m" + levels) +
                             " --levels " + levels);
    EXPECT_EQ(c.adjacencies, 1 + 2 * 2 * n) << levels;
  }
  // watermark: the roughness, regions and spectral basis of the input from its preparation;
  // the first watermarked copy of each of the two schemes is measured by MSDM2 (twice each).
  const PassCounts wm = run("experiment watermark " + path("a.off") + " -o " + path("w") +
                            " --noise 0.001 --scaling 0.1 --trials 2 --regions 4");
  EXPECT_EQ(wm.adjacencies, 1 + 2 * 2);
  // watermark embed: the input's analysis from its preparation; the marked copy is measured by
  // MSDM2 (twice) for the JSON.
  const PassCounts embed = run("watermark embed " + path("a.off") + " -o " + path("wm.off") +
                               " --key 7 --regions 4 --json " + path("wm.json"));
  EXPECT_EQ(embed.adjacencies, 1 + 2);
  // compression: every variant's decoded mesh is measured by MSDM2 (twice each); the codec's
  // encodings and MSDM2 read the input's preparation.
  const size_t variants =
      experiments::compression_variants(experiments::find_draco().available()).size();
  const PassCounts cx =
      run("experiment compression " + path("a.off") + " -o " + path("c") + " --repeat 1");
  EXPECT_EQ(cx.adjacencies, 1 + 2 * static_cast<int64_t>(variants));
}

}  // namespace
}  // namespace asperity
