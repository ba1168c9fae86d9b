// The shared traversal (SharedWindowBuilder: up to 64 windows in one walk) against the
// one-centre WindowBuilder: the same members and the same edge points, bit for bit, for every
// lane; and the pipeline on top of it equal to the one-centre pipeline up to summation order,
// bit-identical across thread counts and across the dispatched instruction sets.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/smoothing.h"
#include "asperity/roughness/window.h"
#include "core/spatial_order.h"
#include "roughness/shared_window.h"
#include "roughness/window_geometry.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

using detail::SharedWindowBuilder;
using detail::WindowIsa;

uint64_t bits(double x) {
  uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

using PointKey = std::tuple<int32_t, int32_t, int32_t, uint64_t>;  // inside, outside, edge, t
std::vector<PointKey> keys(std::span<const EdgePoint> ep) {
  std::vector<PointKey> k;
  for (const EdgePoint& e : ep) k.emplace_back(e.inside, e.outside, e.edge, bits(e.t));
  std::sort(k.begin(), k.end());
  return k;
}

// Every lane of a shared build equals WindowBuilder's window of its centre: members (as
// sets, the centre first), edge points (the same (inside, outside, edge) triples with the same
// t to the bit), membership queries; and each lane's edge points come grouped by member.
void expect_same_windows(const TriMesh& mesh, const Adjacency& adj, std::span<const int32_t> c,
                         double r, SharedWindowBuilder& shared) {
  WindowBuilder one(adj);
  shared.build(mesh.V, c, r);
  ASSERT_EQ(shared.lanes(), static_cast<int>(c.size()));
  std::vector<int32_t> got;
  for (int l = 0; l < shared.lanes(); ++l) {
    const Window& w = one.build(mesh.V, c[l], r);
    shared.members(l, got);
    ASSERT_EQ(got.front(), c[l]);
    std::vector<int32_t> want = w.vertices;
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want) << "lane " << l << ", centre " << c[l] << ", r " << r;
    const auto ep = shared.edge_points(l);
    ASSERT_EQ(keys(ep), keys(w.edge_points)) << "lane " << l << ", centre " << c[l];
    ASSERT_EQ(shared.edge_point_count(l), ep.size());
    std::vector<int32_t> groups;  // the member of each run of edge points: no member twice
    for (size_t i = 0; i < ep.size(); ++i)
      if (i == 0 || ep[i].inside != ep[i - 1].inside) groups.push_back(ep[i].inside);
    std::sort(groups.begin(), groups.end());
    ASSERT_TRUE(std::adjacent_find(groups.begin(), groups.end()) == groups.end());
    for (Eigen::Index v = 0; v < mesh.V.rows(); v += 7)
      ASSERT_EQ(shared.is_member(l, static_cast<int32_t>(v)),
                one.is_member(static_cast<int32_t>(v)));
  }
}

// The crossings of a build hold the lane lists' edge points, in their order: lane l's edge
// points are, crossing by crossing, those whose mask has bit l, with the t at point_index;
// point_lanes and point_crossings name each one's lane and crossing; crossing_index finds
// every crossing from its two ends and nothing else.
void expect_consistent_crossings(const Adjacency& adj, const SharedWindowBuilder& shared) {
  const auto crossings = shared.crossings();
  const auto t = shared.exits();
  std::vector<std::vector<EdgePoint>> lanes(static_cast<size_t>(shared.lanes()));
  size_t points = 0;
  for (size_t u = 0; u < crossings.size(); ++u) {
    const detail::SharedCrossing& cr = crossings[u];
    ASSERT_NE(cr.lanes, 0u);
    ASSERT_EQ(cr.first, static_cast<int32_t>(points));
    ASSERT_EQ(shared.crossing_index(cr.inside, cr.outside), static_cast<int32_t>(u));
    for (int l = 0; l < shared.lanes(); ++l) {
      if (((cr.lanes >> l) & 1u) == 0) continue;
      const auto p = static_cast<size_t>(SharedWindowBuilder::point_index(cr, l));
      ASSERT_EQ(shared.point_lanes()[p], l);
      ASSERT_EQ(shared.point_crossings()[p], static_cast<int32_t>(u));
      lanes[static_cast<size_t>(l)].push_back({cr.inside, cr.outside, cr.edge, t[p]});
      ++points;
    }
  }
  ASSERT_EQ(points, t.size());
  for (int l = 0; l < shared.lanes(); ++l) {
    const auto ep = shared.edge_points(l);
    ASSERT_EQ(lanes[static_cast<size_t>(l)].size(), ep.size());
    for (size_t i = 0; i < ep.size(); ++i) {
      const EdgePoint &a = lanes[static_cast<size_t>(l)][i], &b = ep[i];
      ASSERT_TRUE(a.inside == b.inside && a.outside == b.outside && a.edge == b.edge &&
                  bits(a.t) == bits(b.t));
    }
  }
  // A member's edge to a neighbour that no window crosses from its side, and a non-edge.
  for (int32_t v = 0; v < adj.num_vertices(); v += 5) {
    if (shared.member_mask(v) == 0) continue;
    for (const int32_t b : adj.neighbors_of(v)) {
      const int32_t u = shared.crossing_index(v, b);
      if (u >= 0) {
        ASSERT_EQ(crossings[static_cast<size_t>(u)].inside, v);
        ASSERT_EQ(crossings[static_cast<size_t>(u)].outside, b);
      }
    }
    ASSERT_EQ(shared.crossing_index(v, v), -1);
  }
}

// The curve weights the smoothing computes by crossing (each face's topology found once for
// all the windows crossing an edge, the other end of a segment read from the window's own
// edge points) equal, bit for bit, the per-window ones of the one-centre smoothing: for each
// face of the edge point's edge, half the distance to the sphere's crossing of the face's
// other crossing edge, recomputed.
void expect_same_curve_weights(const TriMesh& mesh, const Adjacency& adj,
                               const SharedWindowBuilder& shared, double r) {
  std::vector<double> got;
  detail::shared_curve_weights(shared, mesh.V, mesh.F, adj, r, got);
  ASSERT_EQ(got.size(), shared.exits().size());
  WindowBuilder one(adj);
  const double r2 = r * r;
  auto crossing_point = [&](const Eigen::Vector3d& p, int32_t a, int32_t b) {
    const Eigen::Vector3d pa = mesh.V.row(a).transpose(), d = mesh.V.row(b).transpose() - pa,
                          f = pa - p;
    return Eigen::Vector3d(pa +
                           detail::sphere_exit(f.x(), f.y(), f.z(), d.x(), d.y(), d.z(), r2) * d);
  };
  for (int l = 0; l < shared.lanes(); ++l) {
    const int32_t centre = shared.centre(l);
    one.build(mesh.V, centre, r);
    const Eigen::Vector3d p = mesh.V.row(centre).transpose();
    for (size_t i = 0; i < got.size(); ++i) {
      if (shared.point_lanes()[i] != l) continue;
      const detail::SharedCrossing& cr =
          shared.crossings()[static_cast<size_t>(shared.point_crossings()[i])];
      const Eigen::Vector3d a = mesh.V.row(cr.inside).transpose();
      const Eigen::Vector3d x = a + shared.exits()[i] * (mesh.V.row(cr.outside).transpose() - a);
      double want = 0;
      for (const int32_t f : adj.edge_faces[cr.edge]) {
        if (f < 0) continue;
        const int32_t c = mesh.F(f, 0) + mesh.F(f, 1) + mesh.F(f, 2) - cr.inside - cr.outside;
        if (c == cr.inside || c == cr.outside) continue;
        const Eigen::Vector3d y =
            one.is_member(c) ? crossing_point(p, c, cr.outside) : crossing_point(p, cr.inside, c);
        want += 0.5 * (y - x).norm();
      }
      ASSERT_EQ(bits(got[i]), bits(want)) << "lane " << l << ", centre " << centre << ", edge "
                                          << cr.inside << " -> " << cr.outside;
    }
  }
}

// Every group of kMaxLanes (64) consecutive vertices of the mesh in Morton order (as
// compute_roughness builds them), and a few scattered and partial groups, at each radius.
void expect_same_windows_everywhere(TriMesh mesh, std::initializer_list<double> radii,
                                    int max_groups = 1 << 30) {
  const std::vector<int32_t> order = detail::spatial_order(mesh.V, bounding_box(mesh));
  std::vector<int32_t> rank(order.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int32_t>(i);
  Positions V(mesh.V.rows(), 3);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) V.row(rank[v]) = mesh.V.row(v);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) mesh.F(f, k) = rank[mesh.F(f, k)];
  mesh.V = V;
  const Adjacency adj = build_adjacency(mesh);
  SharedWindowBuilder shared(adj);
  const auto nv = static_cast<int32_t>(mesh.V.rows());
  constexpr int32_t kLanes = SharedWindowBuilder::kMaxLanes;
  const int32_t groups = (nv + kLanes - 1) / kLanes, step = std::max(1, groups / max_groups);
  std::vector<int32_t> c;
  for (const double r : radii) {
    for (int32_t g = 0; g < groups; g += step) {
      c.clear();
      for (int32_t v = kLanes * g; v < std::min(nv, kLanes * g + kLanes); ++v) c.push_back(v);
      expect_same_windows(mesh, adj, c, r, shared);
      expect_consistent_crossings(adj, shared);
      expect_same_curve_weights(mesh, adj, shared, r);
    }
    c = {nv - 1, 0, nv / 2, nv / 3};  // far apart, fewer than kMaxLanes lanes
    expect_same_windows(mesh, adj, c, r, shared);
    expect_consistent_crossings(adj, shared);
    expect_same_curve_weights(mesh, adj, shared, r);
  }
}

TriMesh concatenated(const std::vector<TriMesh>& parts) {
  TriMesh m;
  Eigen::Index nv = 0, nf = 0;
  for (const TriMesh& p : parts) nv += p.V.rows(), nf += p.F.rows();
  m.V.resize(nv, 3);
  m.F.resize(nf, 3);
  nv = nf = 0;
  for (const TriMesh& p : parts) {
    m.V.middleRows(nv, p.V.rows()) = p.V;
    m.F.middleRows(nf, p.F.rows()) = (p.F.array() + static_cast<int32_t>(nv)).matrix();
    nv += p.V.rows();
    nf += p.F.rows();
  }
  return m;
}

TEST(SharedWindow, SameWindowsOnAJitteredSphere) {
  TriMesh mesh = shapes::geodesic_sphere(12, 1.0);
  shapes::jitter(mesh, 0.01, 11);
  expect_same_windows_everywhere(mesh, {0.05, 0.2, 0.6}, 12);
}

// Three components close together (a second sheet just above a grid, a small cube), so that
// balls reach vertices they are not connected to; open boundaries on the grids and cylinder.
TEST(SharedWindow, SameWindowsOnSeveralComponentsWithBoundaries) {
  TriMesh a = shapes::grid(24, 1.0), b = shapes::grid(17, 1.0);
  b.V.col(2).array() += 0.03;
  TriMesh cube = shapes::cube(3, 0.1), cyl = shapes::cylinder(0.2, 0.5, 16, 9);
  cube.V.rowwise() += Eigen::RowVector3d(0.5, 0.5, -0.08);
  cyl.V.rowwise() += Eigen::RowVector3d(1.2, 0.5, 0.0);
  const TriMesh mesh = concatenated({a, b, cube, cyl});
  expect_same_windows_everywhere(mesh, {0.04, 0.1, 0.3});
}

// A ball larger than the mesh: every window is its whole component and has no edge point.
TEST(SharedWindow, WindowIsTheWholeMesh) {
  const TriMesh mesh = concatenated({shapes::geodesic_sphere(4, 1.0), shapes::grid(6, 0.5)});
  expect_same_windows_everywhere(mesh, {10.0});
  const Adjacency adj = build_adjacency(mesh);
  SharedWindowBuilder shared(adj);
  const std::vector<int32_t> c = {0, 5, 161};
  shared.build(mesh.V, c, 10.0);
  std::vector<int32_t> members;
  shared.members(0, members);
  EXPECT_EQ(members.size(), 162u);  // the sphere, 10 * 4^2 + 2 vertices
  EXPECT_TRUE(shared.edge_points(0).empty());
}

// Degenerate input: a duplicated vertex (zero-length edge), an isolated vertex, a face with a
// repeated index, a non-manifold edge shared by three faces.
TriMesh degenerate_grid() {
  TriMesh m = shapes::grid(8, 1.0);
  const auto n = static_cast<int32_t>(m.V.rows());
  m.V.conservativeResize(n + 3, 3);
  m.V.row(n) = m.V.row(40);          // twin of vertex 40
  m.V.row(n + 1) << 0.5, 0.5, 0.0;   // isolated (coincides with a grid vertex)
  m.V.row(n + 2) << 0.45, 0.5, 0.2;  // apex of a third face on edge (40, 41)
  m.F.conservativeResize(m.F.rows() + 3, 3);
  m.F.row(m.F.rows() - 3) << 40, n, 41;      // uses the zero-length edge (40, n)
  m.F.row(m.F.rows() - 2) << 40, 41, n + 2;  // non-manifold edge (40, 41)
  m.F.row(m.F.rows() - 1) << 30, 30, 31;     // repeated index
  return m;
}

TEST(SharedWindow, SameWindowsOnDegenerateInput) {
  expect_same_windows_everywhere(degenerate_grid(), {0.07, 0.2, 0.5});
}

// Smoothing with the shared windows against the one-centre path: the same up to summation
// order, and a real move. Returns the shared result.
SmoothingResult expect_same_smoothing(const TriMesh& mesh, SmoothingOptions o) {
  const Adjacency adj = build_adjacency(mesh);
  o.shared_windows = false;
  const SmoothingResult a = smooth_adaptive(mesh, adj, o);
  o.shared_windows = true;
  SmoothingResult b = smooth_adaptive(mesh, adj, o);
  EXPECT_LT((a.V - b.V).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_GT((b.V - mesh.V).cwiseAbs().maxCoeff(), 1e-4);
  return b;
}

// The curve weights there too: the third face of the non-manifold edge is listed by only one
// of its crossing edges, so its segment is recomputed rather than paired.
TEST(SharedWindow, SmoothingOnDegenerateInputEqualsTheOneCentrePath) {
  TriMesh m = degenerate_grid();
  shapes::jitter(m, 0.01, 4);
  for (const SmoothingVariant variant :
       {SmoothingVariant::Robust, SmoothingVariant::FeaturePreserving})
    expect_same_smoothing(m, {.scale = 0.15, .variant = variant});
}

// A vertex of degree 40, beyond the four bits of the smoothing's per-half-edge face positions:
// the crossings of the faces around it are searched for instead, with the same weights.
TriMesh wavy_fan(int n) {
  TriMesh m;
  m.V.resize(1 + 2 * n, 3);
  m.F.resize(3 * n, 3);
  m.V.row(0) << 0, 0, 0.01;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, z = 0.02 * std::sin(3 * a);
    m.V.row(1 + i) << 0.1 * std::cos(a), 0.1 * std::sin(a), z;
    m.V.row(1 + n + i) << 0.2 * std::cos(a), 0.2 * std::sin(a), -z;
    const int j = (i + 1) % n;
    m.F.row(3 * i) << 0, 1 + i, 1 + j;
    m.F.row(3 * i + 1) << 1 + i, 1 + n + i, 1 + n + j;
    m.F.row(3 * i + 2) << 1 + i, 1 + n + j, 1 + j;
  }
  return m;
}

TEST(SharedWindow, SameWindowsAndCurveWeightsAroundAHighDegreeVertex) {
  expect_same_windows_everywhere(wavy_fan(40), {0.03, 0.12, 0.3});
}

TEST(SharedWindow, SmoothingAroundAHighDegreeVertexEqualsTheOneCentrePath) {
  expect_same_smoothing(wavy_fan(40), {.scale = 0.2});
}

// A flat fan of n faces around vertex 0 (ring vertices on the unit circle). At a radius below
// the spokes, the centre's window is the centre alone with all n spokes as crossings, and each
// spoke's two faces ask for the crossing of the neighbouring spoke (a neighbour at a position
// beyond the per-half-edge four bits, so it is looked up in the centre's row). The lookups must
// cost about log(n) each, not n: by the count of compared row entries, 2n crossing lookups
// stay below 2n * (log2(n) + 2); a scan of the row would compare 2n * n entries (issue 21: a
// 40k-face fan took 5 s, 200k faces 90 s).
TEST(SharedWindow, HighValenceCentreCostsItsWindowNotItsValenceSquared) {
  for (const int n : {1024, 16384}) {
    const TriMesh m = shapes::fan(n);
    const Adjacency adj = build_adjacency(m);
    SharedWindowBuilder shared(adj);
    const int32_t centre[] = {0};
    shared.build(m.V, centre, 0.5);
    ASSERT_EQ(shared.crossings().size(), static_cast<size_t>(n));
    std::vector<double> w;
    detail::shared_curve_weights(shared, m.V, m.F, adj, 0.5, w);
    // Every edge point lies at 0.5 on its spoke; its two half segments reach the points on
    // the neighbouring spokes, at chord 2 * 0.5 * sin(pi / n) each: weight 2 * 0.5 * chord.
    ASSERT_EQ(w.size(), static_cast<size_t>(n));
    const double chord = std::sin(M_PI / n);
    for (const double x : w) EXPECT_NEAR(x, chord, 1e-12);
    const double bound = 2.0 * n * (std::log2(n) + 2);
    EXPECT_LE(static_cast<double>(shared.row_probes()), bound) << n << " faces";
  }
}

// Tiny radius: every window is its centre alone, every edge leaving it an edge point.
TEST(SharedWindow, RadiusBelowEveryEdge) {
  expect_same_windows_everywhere(shapes::geodesic_sphere(3, 1.0), {1e-6});
}

Roughness roughness_with(const TriMesh& mesh, bool shared, int threads = 0,
                         SmoothingVariant variant = SmoothingVariant::Robust) {
  RoughnessOptions o;
  o.scale = 0.05;
  o.shared_windows = shared;
  o.threads = threads;
  o.smoothing.variant = variant;
  return compute_roughness(mesh, o);
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

double relative_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double scale = a.cwiseAbs().maxCoeff();
  return scale > 0 ? (a - b).cwiseAbs().maxCoeff() / scale : (a - b).cwiseAbs().maxCoeff();
}

TriMesh bumpy_sphere(int n) {
  TriMesh mesh = shapes::geodesic_sphere(n, 0.5);
  shapes::displace(
      mesh, 0.01, shapes::bump_field(0.08, 5),
      [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d&) { return true; });
  shapes::jitter(mesh, 0.002, 3);
  return mesh;
}

// The fields of the shared path equal the one-centre path's up to summation order (the bound
// of docs/algorithms.md §3: 1e-12 of the field's maximum, of kav_s's for R), with the robust and
// the feature-preserving smoothing (the literal one in the next test).
TEST(SharedWindow, RoughnessEqualsTheOneCentrePathUpToSummationOrder) {
  const TriMesh mesh = bumpy_sphere(9);
  for (const SmoothingVariant variant :
       {SmoothingVariant::Robust, SmoothingVariant::FeaturePreserving}) {
    const Roughness a = roughness_with(mesh, false, 0, variant);
    const Roughness b = roughness_with(mesh, true, 0, variant);
    EXPECT_LT(relative_difference(a.kav, b.kav), 1e-12);
    EXPECT_LT(relative_difference(a.kav_smoothed, b.kav_smoothed), 1e-12);
    EXPECT_LT(relative_difference(a.k_max_smoothed, b.k_max_smoothed), 1e-12);
    // R = max(0, kav - kav_s) cancels where the surface is smooth, so its difference is
    // bounded by those of kav and kav_s, not by a fraction of R itself.
    EXPECT_LT((a.roughness - b.roughness).cwiseAbs().maxCoeff(),
              1e-12 * a.kav_smoothed.cwiseAbs().maxCoeff());
    EXPECT_GT(a.roughness.maxCoeff(), 0.0);
  }
}

TEST(SharedWindow, SmoothingWithFixedBoundaryEqualsTheOneCentrePath) {
  TriMesh mesh = shapes::grid(20, 1.0);
  shapes::jitter(mesh, 0.006, 9);
  for (const SmoothingVariant variant : {SmoothingVariant::Robust, SmoothingVariant::Literal}) {
    const SmoothingResult b =
        expect_same_smoothing(mesh, {.scale = 0.08, .variant = variant, .fix_boundary = true});
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
      if (mesh.V(v, 0) == 0 || mesh.V(v, 1) == 0) {
        ASSERT_TRUE(b.V.row(v) == mesh.V.row(v));
      }
  }
}

TEST(SharedWindow, BitIdenticalAcrossThreadCounts) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh mesh = bumpy_sphere(8);
  const Roughness one = roughness_with(mesh, true, 1), two = roughness_with(mesh, true, 2);
  EXPECT_TRUE(same_bits(one.roughness, two.roughness));
  EXPECT_TRUE(same_bits(one.kav_smoothed, two.kav_smoothed));
}

// The SSE2 ball test and sphere exits forced against the dispatched ones (AVX2 where the CPU
// has it): the same windows and the same fields, bit for bit.
TEST(SharedWindow, BitIdenticalAcrossInstructionSets) {
  const TriMesh mesh = bumpy_sphere(8);
  const WindowIsa best = detail::window_isa();
  if (best == WindowIsa::Sse2) GTEST_SKIP() << "the CPU has no AVX2: only the SSE2 path runs";
  const Adjacency adj = build_adjacency(mesh);
  SharedWindowBuilder shared(adj);
  std::vector<int32_t> c(SharedWindowBuilder::kMaxLanes);
  for (int32_t l = 0; l < SharedWindowBuilder::kMaxLanes; ++l) c[l] = 9 * l;
  // The fields and one group's edge points (lanes, members, exit parameters), members, member
  // sums and curve weights with every instruction set the CPU has, against those of the best
  // (the SSE2 level also runs the baseline copies of the builder and of the smoothing's
  // loops, the others their x86-64-v3 copies).
  std::vector<double> values(static_cast<size_t>(mesh.V.rows()));
  for (size_t i = 0; i < values.size(); ++i) values[i] = std::sin(0.37 * static_cast<double>(i));
  struct Group {
    std::vector<std::vector<PointKey>> points;
    std::vector<std::vector<int32_t>> members;
    std::vector<uint64_t> sums;  // the bits of each lane's member sum
    std::vector<int64_t> counts;
    std::vector<uint64_t> weights;  // the bits of the curve weights
  };
  auto bits = [](double x) {
    uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  };
  auto points = [&] {
    shared.build(mesh.V, c, 0.1);
    Group out;
    std::vector<double> sums(SharedWindowBuilder::kMaxLanes);
    out.counts.resize(SharedWindowBuilder::kMaxLanes);
    shared.member_sums(values, sums.data(), out.counts.data());
    for (int l = 0; l < SharedWindowBuilder::kMaxLanes; ++l) {
      out.points.push_back(keys(shared.edge_points(l)));
      shared.members(l, out.members.emplace_back());
      out.sums.push_back(bits(sums[l]));
    }
    std::vector<double> w;
    detail::shared_curve_weights(shared, mesh.V, mesh.F, adj, 0.1, w);
    for (const double x : w) out.weights.push_back(bits(x));
    return out;
  };
  // The smoothed positions by themselves (the robust sums of the groups, one pass each way).
  auto smoothed = [&] {
    SmoothingOptions so;
    so.scale = 0.05;
    so.iterations = 1;
    return smooth_adaptive(mesh, adj, so).V;
  };
  const Roughness fast = roughness_with(mesh, true);
  const Group fast_group = points();
  const Positions fast_smoothed = smoothed();
  ASSERT_FALSE(fast_group.weights.empty());
  for (const WindowIsa isa : {WindowIsa::Sse2, WindowIsa::Avx2}) {
    if (isa >= best) continue;
    SCOPED_TRACE(detail::window_isa_name(isa));
    const WindowIsa before = detail::force_window_isa(isa);
    ASSERT_EQ(detail::window_isa(), isa);
    const Roughness slow = roughness_with(mesh, true);
    const Group slow_group = points();
    const Positions slow_smoothed = smoothed();
    detail::force_window_isa(before);
    EXPECT_EQ(detail::window_isa(), best);
    for (int l = 0; l < SharedWindowBuilder::kMaxLanes; ++l) {
      EXPECT_EQ(slow_group.points[l], fast_group.points[l]);
      EXPECT_EQ(slow_group.members[l], fast_group.members[l]);
    }
    EXPECT_EQ(slow_group.sums, fast_group.sums);
    EXPECT_EQ(slow_group.counts, fast_group.counts);
    EXPECT_EQ(slow_group.weights, fast_group.weights);
    EXPECT_TRUE(same_bits(fast.roughness, slow.roughness));
    EXPECT_TRUE(same_bits(fast.kav, slow.kav));
    EXPECT_TRUE(same_bits(fast.kav_smoothed, slow.kav_smoothed));
    EXPECT_TRUE(same_bits(fast.k_max_smoothed, slow.k_max_smoothed));
    ASSERT_EQ(slow_smoothed.size(), fast_smoothed.size());
    EXPECT_EQ(std::memcmp(slow_smoothed.data(), fast_smoothed.data(),
                          sizeof(double) * static_cast<size_t>(fast_smoothed.size())),
              0);
  }
  // Forcing more than the CPU has gives the best it has.
  const WindowIsa before = detail::force_window_isa(WindowIsa::Avx512);
  EXPECT_EQ(detail::window_isa(), best);
  detail::force_window_isa(before);
}

}  // namespace
}  // namespace asperity
