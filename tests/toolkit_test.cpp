// The core mesh toolkit: unit-box normalisation, mean edge lengths, index masks, the umbrella
// step, the vertex -> face lists of the adjacency, VisitStamp and UnionFind::reset.

#include "asperity/core/toolkit.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/stats.h"
#include "asperity/core/timing.h"
#include "asperity/core/visit_stamp.h"
#include "core/union_find.h"
#include "plain_stats.h"
#include "shapes.h"

namespace asperity {
namespace {

// Two triangles sharing edge (1, 2), a face with a repeated index (2, 3, 3) and vertex 4
// used by no face.
TriMesh small_mesh() {
  TriMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0,  //
      2, 0, 0,     //
      0, 2, 0,     //
      2, 2, 0,     //
      9, 9, 9;
  m.F.resize(3, 3);
  m.F << 0, 1, 2,  //
      1, 3, 2,     //
      2, 3, 3;
  return m;
}

TEST(Toolkit, UnitBoxPositions) {
  const TriMesh m = small_mesh();
  const BoundingBox box = bounding_box(m);  // referenced vertices only: [0, 2]^2 x {0}
  const Positions u = unit_box_positions(m.V, box);
  EXPECT_EQ(u.row(0), Eigen::RowVector3d(-0.5, -0.5, 0));
  EXPECT_EQ(u.row(3), Eigen::RowVector3d(0.5, 0.5, 0));
  EXPECT_EQ(u.row(4), Eigen::RowVector3d(4, 4, 4.5));
  const std::vector<int32_t> order = {3, 0, 1, 2, 4};
  const Positions p = unit_box_positions(m.V, box, order);
  for (Eigen::Index i = 0; i < 5; ++i) EXPECT_EQ(p.row(i), u.row(order[i]));
  const TriMesh unit = unit_box_mesh(m);
  EXPECT_EQ(unit.V, u);
  EXPECT_EQ(unit.F, m.F);
  EXPECT_EQ(bounding_box(unit).max_side(), 1.0);
}

TEST(Toolkit, MeanEdgeLengths) {
  const TriMesh m = small_mesh();
  const Adjacency adj = build_adjacency(m);
  // Edges: (0,1) 2, (0,2) 2, (1,2) 2 sqrt2, (1,3) 2, (2,3) 2.
  EXPECT_DOUBLE_EQ(mean_edge_length(m.V, adj), (8 + 2 * std::sqrt(2.0)) / 5);
  // Face sides: face 0: 2 + 2 sqrt2 + 2; face 1: 2 + 2 + 2 sqrt2; face 2: 2 + 0 + 2.
  EXPECT_DOUBLE_EQ(mean_face_side_length(m), (12 + 4 * std::sqrt(2.0)) / 9);
  EXPECT_EQ(mean_face_side_length(TriMesh{m.V, Triangles(0, 3)}), 0.0);
  EXPECT_EQ(mean_edge_length(m.V, build_adjacency(TriMesh{m.V, Triangles(0, 3)})), 0.0);
}

TEST(Toolkit, IndexMasks) {
  const TriMesh m = small_mesh();
  EXPECT_EQ(referenced_mask(m), (std::vector<uint8_t>{1, 1, 1, 1, 0}));
  const std::vector<int32_t> indices = {4, -1, 7, 4, 0};
  EXPECT_EQ(index_mask(indices, 5), (std::vector<uint8_t>{1, 0, 0, 0, 1}));
}

TEST(Toolkit, UmbrellaStep) {
  const TriMesh m = small_mesh();
  const Adjacency adj = build_adjacency(m);
  Positions to(m.V.rows(), 3);
  umbrella_step(adj, m.V, to, 0.5);
  // Vertex 0: neighbours 1 and 2, mean (1, 1, 0): halfway is (0.5, 0.5, 0).
  EXPECT_EQ(to.row(0), Eigen::RowVector3d(0.5, 0.5, 0));
  // Vertex 3: neighbours 1 and 2 again.
  EXPECT_EQ(to.row(3), Eigen::RowVector3d(1.5, 1.5, 0));
  EXPECT_EQ(to.row(4), m.V.row(4));  // no neighbour: copied
  umbrella_step(adj, m.V, to, 1.0);  // gamma 1: the neighbour mean itself
  EXPECT_DOUBLE_EQ(to(1, 0), 2.0 / 3);
  EXPECT_DOUBLE_EQ(to(1, 1), 4.0 / 3);
  EXPECT_EQ(to(1, 2), 0.0);
}

TEST(Toolkit, VertexFaceLists) {
  const TriMesh m = small_mesh();
  const Adjacency adj = build_adjacency(m);
  auto faces = [&](int32_t v) {
    const auto s = adj.faces_of(v);
    return std::vector<int32_t>(s.begin(), s.end());
  };
  EXPECT_EQ(faces(0), (std::vector<int32_t>{0}));
  EXPECT_EQ(faces(1), (std::vector<int32_t>{0, 1}));
  EXPECT_EQ(faces(2), (std::vector<int32_t>{0, 1, 2}));
  EXPECT_EQ(faces(3), (std::vector<int32_t>{1, 2}));  // face 2 once despite its repeated 3
  EXPECT_TRUE(faces(4).empty());
  // On a closed sphere every face is listed at each of its three corners.
  const TriMesh s = shapes::geodesic_sphere(4, 1.0);
  const Adjacency sa = build_adjacency(s);
  EXPECT_EQ(sa.faces.size(), static_cast<size_t>(3 * s.F.rows()));
  for (int32_t v = 0; v < sa.num_vertices(); ++v)
    for (const int32_t f : sa.faces_of(v))
      EXPECT_TRUE(s.F(f, 0) == v || s.F(f, 1) == v || s.F(f, 2) == v);
}

TEST(Toolkit, VisitStamp) {
  VisitStamp seen(4);
  seen.begin();
  EXPECT_TRUE(seen.visit(2));
  EXPECT_FALSE(seen.visit(2));
  EXPECT_TRUE(seen.marked(2));
  EXPECT_FALSE(seen.marked(1));
  seen.mark(1);
  EXPECT_TRUE(seen.marked(1));
  seen.begin();  // a new walk forgets every mark
  for (int32_t i = 0; i < 4; ++i) EXPECT_FALSE(seen.marked(i));
  EXPECT_TRUE(seen.visit(2));
}

TEST(Toolkit, UnionFindReset) {
  detail::UnionFind sets(4);
  sets.unite(3, 1);
  EXPECT_EQ(sets.find(3), 1);
  sets.reset(6);
  for (int32_t i = 0; i < 6; ++i) EXPECT_EQ(sets.find(i), i);
  sets.unite(5, 4);
  EXPECT_EQ(sets.find(5), 4);
}

// The measurements of a run's report, in their units: seconds of wall and CPU time, bytes.
TEST(Timing, SecondsCpuAndPeakMemoryInTheirUnits) {
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_GE(seconds_since(t0), 0.03);
  EXPECT_LT(seconds_since(t0), 30.0);
  const double cpu0 = cpu_seconds();
  volatile double x = 0;
  for (int i = 0; i < 20000000 && cpu_seconds() - cpu0 < 0.02; ++i) x = x + std::sqrt(i);
  EXPECT_GE(cpu_seconds() - cpu0, 0.02);  // rusage counts in microseconds: it moves
  // 64 MiB touched: the peak resident size is at least that, in bytes (not kilobytes).
  const size_t n = size_t{64} << 20;
  const auto block = std::make_unique<char[]>(n);
  std::memset(block.get(), 1, n);
  EXPECT_GE(peak_rss_bytes(), static_cast<int64_t>(n));
  EXPECT_EQ(block[n / 2], 1);
}

// The percentiles by selection are bit for bit those of a sorted copy: values with many
// ties, +0 and -0 mixed, non-finite values left out, sizes 1 to a few thousand.
TEST(Stats, PercentilesEqualThoseOfASortedCopy) {
  std::mt19937_64 rng(22);
  for (const size_t n : {size_t{1}, size_t{2}, size_t{3}, size_t{10}, size_t{101}, size_t{4000}}) {
    for (const int kind : {0, 1, 2}) {
      std::vector<double> values(n), finite;
      for (double& x : values) {
        const uint64_t r = rng();
        x = kind == 0   ? static_cast<double>(r % 5) - 2.0                          // ties
            : kind == 1 ? ((r & 1) ? 0.0 : -0.0) + static_cast<double>(r % 3 == 0)  // +-0, 1
                        : static_cast<double>(r >> 11) * 0x1p-53;                   // distinct
        if (r % 17 == 0) x = std::numeric_limits<double>::quiet_NaN();
        if (std::isfinite(x)) finite.push_back(x);
      }
      const Summary s = summarize(values);
      EXPECT_EQ(s.count, static_cast<int64_t>(finite.size()));
      if (finite.empty()) continue;
      for (const auto& [got, p] : {std::pair{s.median, 50.0}, {s.p90, 90.0}, {s.p99, 99.0}}) {
        const double want = test_support::plain_percentile(finite, p);
        EXPECT_EQ(std::signbit(got), std::signbit(want)) << n << " values, p" << p;
        EXPECT_EQ(got, want) << n << " values, kind " << kind << ", p" << p;
      }
      for (const double p : {0.0, 2.0, 33.3, 50.0, 98.0, 100.0}) {
        const double got = percentile(values, p), want = test_support::plain_percentile(finite, p);
        EXPECT_EQ(got, want) << n << " values, kind " << kind << ", p" << p;
        EXPECT_EQ(std::signbit(got), std::signbit(want));
      }
    }
  }
}

TEST(Stats, PearsonCorrelation) {
  const std::vector<double> a = {1, 2, 3, 4}, b = {1, 3, 2, 4}, c = {5, 7, 9, 11};
  const std::vector<double> d = {-1, -2, -3, -4}, k = {2, 2, 2, 2}, k2 = {3, 3, 3, 3};
  EXPECT_DOUBLE_EQ(pearson_correlation(a, b), 0.8);  // sum of products 4 over sqrt(5 * 5)
  EXPECT_DOUBLE_EQ(pearson_correlation(a, c), 1.0);  // c = 2a + 3
  EXPECT_DOUBLE_EQ(pearson_correlation(a, d), -1.0);
  EXPECT_EQ(pearson_correlation(k, k), 1.0);  // undefined: equal constants count as 1
  EXPECT_EQ(pearson_correlation(k, k2), 0.0);
  EXPECT_EQ(pearson_correlation(a, std::vector<double>{1, 2}), 0.0);
}

}  // namespace
}  // namespace asperity
