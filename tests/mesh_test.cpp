#include "asperity/core/mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/threads.h"
#include "shapes.h"

namespace asperity {
namespace {

TriMesh make(std::initializer_list<std::array<double, 3>> v,
             std::initializer_list<std::array<int32_t, 3>> f) {
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  Eigen::Index i = 0;
  for (const auto& p : v) m.V.row(i++) << p[0], p[1], p[2];
  i = 0;
  for (const auto& t : f) m.F.row(i++) << t[0], t[1], t[2];
  return m;
}

TEST(Adjacency, ClosedSphereIsConsistent) {
  const TriMesh s = shapes::geodesic_sphere(6);
  const Adjacency adj = build_adjacency(s);
  EXPECT_EQ(adj.num_edges(), 3 * s.F.rows() / 2);
  for (int32_t v = 0; v < adj.num_vertices(); ++v) {
    const auto nb = adj.neighbors_of(v);
    EXPECT_TRUE(std::is_sorted(nb.begin(), nb.end()));
    for (size_t k = 0; k < nb.size(); ++k) {
      const auto [a, b] = adj.edge_vertices[adj.edges_of(v)[k]];
      EXPECT_EQ(std::min(v, nb[k]), a);
      EXPECT_EQ(std::max(v, nb[k]), b);
    }
  }
  for (int32_t e = 0; e < adj.num_edges(); ++e) EXPECT_EQ(adj.edge_face_count[e], 2);
}

// build_adjacency (parallel, with shared counters) equals an adjacency written out plainly
// from its definition, on every thread count: a sphere with shuffled faces, a non-manifold
// fin on one edge (three faces, then four), faces with a repeated index and an unused vertex.
TEST(Adjacency, EqualsAPlainReferenceOnEveryThreadCount) {
  TriMesh m = shapes::geodesic_sphere(30);
  std::vector<std::array<int32_t, 3>> faces;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) faces.push_back({m.F(f, 0), m.F(f, 1), m.F(f, 2)});
  std::shuffle(faces.begin(), faces.end(), std::mt19937(3));
  const auto nv0 = static_cast<int32_t>(m.V.rows());
  m.V.conservativeResize(nv0 + 3, 3);
  m.V.bottomRows(3).setRandom();
  const int32_t a = faces[100][0], b = faces[100][1];
  faces.insert(faces.begin() + 500, {a, b, nv0});    // a third face on edge (a, b)
  faces.push_back({b, a, nv0 + 1});                  // a fourth
  faces.insert(faces.begin() + 7, {a, a, nv0 + 1});  // repeated index: edge (a, nv0 + 1)
  faces.insert(faces.begin() + 9000, {b, b, b});     // a point: no edge
  // nv0 + 2 is used by no face.
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    m.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];

  std::map<std::pair<int32_t, int32_t>, std::vector<int32_t>> edge_faces;
  std::vector<std::vector<int32_t>> vertex_faces(static_cast<size_t>(m.V.rows()));
  for (int32_t f = 0; f < static_cast<int32_t>(faces.size()); ++f) {
    std::set<std::pair<int32_t, int32_t>> pairs;
    std::set<int32_t> corners(faces[f].begin(), faces[f].end());
    for (const int32_t i : faces[f])
      for (const int32_t j : faces[f])
        if (i < j) pairs.insert({i, j});
    for (const auto& e : pairs) edge_faces[e].push_back(f);
    for (const int32_t v : corners) vertex_faces[static_cast<size_t>(v)].push_back(f);
  }
  std::map<std::pair<int32_t, int32_t>, int32_t> edge_id;
  for (const auto& [e, fs] : edge_faces) edge_id.emplace(e, static_cast<int32_t>(edge_id.size()));
  std::vector<std::vector<int32_t>> neighbours(static_cast<size_t>(m.V.rows()));
  for (const auto& [ends, id] : edge_id) {
    neighbours[static_cast<size_t>(ends.first)].push_back(ends.second);
    neighbours[static_cast<size_t>(ends.second)].push_back(ends.first);
  }

  for (const int threads : {1, 2, 3, 7}) {
    set_thread_count(threads);
    const Adjacency adj = build_adjacency(m);
    set_thread_count(0);
    ASSERT_EQ(adj.num_edges(), static_cast<int32_t>(edge_faces.size())) << threads;
    int32_t e = 0;
    for (const auto& [ends, fs] : edge_faces) {
      EXPECT_EQ(adj.edge_vertices[e], (std::array<int32_t, 2>{ends.first, ends.second}));
      EXPECT_EQ(adj.edge_faces[e], (std::array<int32_t, 2>{fs[0], fs.size() > 1 ? fs[1] : -1}));
      EXPECT_EQ(adj.edge_face_count[e], fs.size()) << threads << " threads, edge " << e;
      ++e;
    }
    EXPECT_EQ(adj.edge_face_count[edge_id.at({std::min(a, b), std::max(a, b)})], 4);
    for (int32_t v = 0; v < static_cast<int32_t>(m.V.rows()); ++v) {
      std::vector<int32_t> nb = neighbours[static_cast<size_t>(v)], edges;
      std::sort(nb.begin(), nb.end());
      for (const int32_t w : nb) edges.push_back(edge_id.at({std::min(v, w), std::max(v, w)}));
      const auto got_nb = adj.neighbors_of(v), got_edges = adj.edges_of(v);
      const auto got_faces = adj.faces_of(v);
      EXPECT_EQ(std::vector<int32_t>(got_nb.begin(), got_nb.end()), nb) << threads << ", " << v;
      EXPECT_EQ(std::vector<int32_t>(got_edges.begin(), got_edges.end()), edges) << v;
      EXPECT_EQ(std::vector<int32_t>(got_faces.begin(), got_faces.end()),
                vertex_faces[static_cast<size_t>(v)])
          << threads << " threads, vertex " << v;
    }
    // And the report's counts, which sort and count on the same threads.
    set_thread_count(threads);
    const MeshReport r = analyze(m);
    set_thread_count(0);
    EXPECT_EQ(r.non_manifold_edges, 1) << threads;
    EXPECT_EQ(r.unreferenced_vertices, 1) << threads;
    EXPECT_EQ(r.degenerate_faces, 2) << threads;
    EXPECT_EQ(r.edges, static_cast<int64_t>(edge_faces.size())) << threads;
    EXPECT_EQ(r.components, 1) << threads;
  }
  // Three spheres, the faces of each interleaved with the others': three components.
  const TriMesh one = shapes::geodesic_sphere(20);
  const auto nv1 = static_cast<int32_t>(one.V.rows()), nf1 = static_cast<int32_t>(one.F.rows());
  TriMesh three;
  three.V.resize(3 * nv1, 3);
  three.F.resize(3 * nf1, 3);
  for (int32_t c = 0; c < 3; ++c) {
    three.V.middleRows(c * nv1, nv1) = one.V.array() + 3.0 * c;
    for (int32_t f = 0; f < nf1; ++f)
      for (int k = 0; k < 3; ++k) three.F(3 * f + c, k) = one.F(f, k) + c * nv1;
  }
  for (const int threads : {1, 2, 3, 7}) {
    set_thread_count(threads);
    EXPECT_EQ(analyze(three).components, 3) << threads << " threads";
    set_thread_count(0);
  }
}

// A vertex of high valence whose index is the largest: its whole row comes from edges (i, c)
// scattered by the threads, and must still be in neighbour order with the right edges.
TEST(Adjacency, HighValenceRowOnEveryThreadCount) {
  constexpr int32_t n = 20000;  // ring vertices 0..n-1, centre c = n
  TriMesh m;
  m.V.resize(n + 1, 3);
  for (int32_t i = 0; i < n; ++i)
    m.V.row(i) << std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0;
  m.V.row(n) << 0, 0, 0;
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  m.F.resize(n, 3);
  for (int32_t f = 0; f < n; ++f) m.F.row(f) << order[f], (order[f] + 1) % n, n;
  for (const int threads : {1, 2, 3, 7}) {
    set_thread_count(threads);
    const Adjacency adj = build_adjacency(m);
    set_thread_count(0);
    const auto nb = adj.neighbors_of(n), edges = adj.edges_of(n);
    ASSERT_EQ(nb.size(), static_cast<size_t>(n)) << threads;
    for (int32_t i = 0; i < n; ++i) {
      ASSERT_EQ(nb[static_cast<size_t>(i)], i) << threads << " threads";
      ASSERT_EQ(adj.edge_vertices[static_cast<size_t>(edges[static_cast<size_t>(i)])],
                (std::array<int32_t, 2>{i, n}))
          << threads << " threads";
    }
  }
}

// Every array of build_adjacency equals a plain serial construction from the definitions, on
// every thread count and for faces in row order (the threads' pieces touch narrow vertex
// windows), in row order with a few faces joining far vertices (wide windows), and shuffled.
TEST(Adjacency, EveryArrayEqualsASerialConstruction) {
  const TriMesh base = shapes::grid(120);
  std::vector<std::array<int32_t, 3>> in_order;
  for (Eigen::Index f = 0; f < base.F.rows(); ++f)
    in_order.push_back({base.F(f, 0), base.F(f, 1), base.F(f, 2)});
  const auto nv = static_cast<int32_t>(base.V.rows());
  std::vector<std::array<int32_t, 3>> far = in_order;
  far.insert(far.begin() + 10, {0, nv - 1, nv / 2});
  far.push_back({nv - 2, 1, 1});
  far.push_back({3, 3, 3});
  std::vector<std::array<int32_t, 3>> shuffled = far;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(11));
  for (const auto* faces : {&in_order, &far, &shuffled}) {
    TriMesh m{base.V, Triangles(static_cast<Eigen::Index>(faces->size()), 3)};
    for (size_t f = 0; f < faces->size(); ++f)
      for (int k = 0; k < 3; ++k) m.F(static_cast<Eigen::Index>(f), k) = (*faces)[f][k];
    // Edges in (a, b) order with their faces in increasing order; rows by increasing
    // neighbour; each vertex's faces in increasing order, a face once however often it
    // names the vertex.
    std::map<std::pair<int32_t, int32_t>, std::vector<int32_t>> edges;
    std::vector<std::vector<int32_t>> vertex_faces(static_cast<size_t>(nv));
    for (int32_t f = 0; f < static_cast<int32_t>(faces->size()); ++f) {
      const auto& t = (*faces)[static_cast<size_t>(f)];
      std::set<std::pair<int32_t, int32_t>> pairs;
      for (const int32_t i : t)
        for (const int32_t j : t)
          if (i < j) pairs.insert({i, j});
      for (const auto& e : pairs) edges[e].push_back(f);
      for (const int32_t v : std::set<int32_t>(t.begin(), t.end()))
        vertex_faces[static_cast<size_t>(v)].push_back(f);
    }
    std::vector<std::array<int32_t, 2>> edge_vertices, edge_faces;
    std::vector<uint8_t> edge_face_count;
    std::vector<std::map<int32_t, int32_t>> rows(static_cast<size_t>(nv));  // neighbour -> edge
    for (const auto& [ends, fs] : edges) {
      const auto e = static_cast<int32_t>(edge_vertices.size());
      edge_vertices.push_back({ends.first, ends.second});
      edge_faces.push_back({fs[0], fs.size() > 1 ? fs[1] : -1});
      edge_face_count.push_back(static_cast<uint8_t>(fs.size()));
      rows[static_cast<size_t>(ends.first)][ends.second] = e;
      rows[static_cast<size_t>(ends.second)][ends.first] = e;
    }
    std::vector<int32_t> offsets{0}, neighbors, edge_of, face_offsets{0}, vfaces;
    for (int32_t v = 0; v < nv; ++v) {
      for (const auto& [w, e] : rows[static_cast<size_t>(v)]) {
        neighbors.push_back(w);
        edge_of.push_back(e);
      }
      offsets.push_back(static_cast<int32_t>(neighbors.size()));
      for (const int32_t f : vertex_faces[static_cast<size_t>(v)]) vfaces.push_back(f);
      face_offsets.push_back(static_cast<int32_t>(vfaces.size()));
    }
    const auto as_vector = [](const auto& a) {
      return std::vector<typename std::decay_t<decltype(a)>::value_type>(a.begin(), a.end());
    };
    for (const int threads : {1, 2, 3, 7}) {
      set_thread_count(threads);
      const Adjacency adj = build_adjacency(m);
      set_thread_count(0);
      const auto which = std::to_string(threads) + " threads, faces " +
                         (faces == &in_order ? "in order"
                          : faces == &far    ? "far"
                                             : "shuffled");
      EXPECT_EQ(as_vector(adj.edge_vertices), edge_vertices) << which;
      EXPECT_EQ(as_vector(adj.edge_faces), edge_faces) << which;
      EXPECT_EQ(as_vector(adj.edge_face_count), edge_face_count) << which;
      EXPECT_EQ(adj.offsets, offsets) << which;
      EXPECT_EQ(as_vector(adj.neighbors), neighbors) << which;
      EXPECT_EQ(as_vector(adj.edge_of), edge_of) << which;
      EXPECT_EQ(adj.face_offsets, face_offsets) << which;
      EXPECT_EQ(as_vector(adj.faces), vfaces) << which;
    }
  }
}

// The CSR offsets are int32: 3 #F vertex -> face entries must fit. 715,827,882 faces is the
// last count with 3 #F <= 2^31 - 1; one more would wrap the offsets (signed overflow).
TEST(Adjacency, RefusesMeshesBeyondTheThirtyTwoBitOffsets) {
  EXPECT_EQ(3 * kMaxAdjacencyFaces, int64_t{2147483646});
  EXPECT_NO_THROW(require_adjacency_fits(int64_t{1} << 31 >> 1, 715827882));
  EXPECT_THROW(require_adjacency_fits(1000, 715827883), InvalidInput);
  EXPECT_THROW(require_adjacency_fits((int64_t{1} << 31), 10), InvalidInput);
  try {
    require_adjacency_fits(400000000, 800000000);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("800000000 faces"), std::string::npos) << e.what();
  }
}

TEST(MeshReport, CleanClosedAndOpenShapes) {
  const MeshReport cube = analyze(shapes::cube(4));
  EXPECT_TRUE(cube.clean());
  EXPECT_EQ(cube.boundary_edges, 0);
  EXPECT_EQ(cube.components, 1);
  EXPECT_EQ(cube.euler_characteristic, 2);
  const MeshReport grid = analyze(shapes::grid(5));
  EXPECT_EQ(grid.boundary_edges, 20);
  EXPECT_EQ(grid.boundary_loops, 1);
  EXPECT_EQ(grid.euler_characteristic, 1);
  const MeshReport cyl = analyze(shapes::cylinder(1, 2, 12, 5));
  EXPECT_EQ(cyl.boundary_loops, 2);
  EXPECT_EQ(cyl.euler_characteristic, 0);
  EXPECT_DOUBLE_EQ(grid.bbox.max_side(), 1.0);
}

TEST(MeshReport, FindsEveryKindOfDefect) {
  // Two triangles sharing only vertex 0 (a bowtie), a third and fourth face on edge (0,1) with
  // the first (non-manifold edge), a repeated-index face, a duplicate face, an unreferenced
  // vertex and a duplicate position.
  const TriMesh m = make({{0, 0, 0},
                          {1, 0, 0},
                          {0, 1, 0},
                          {-1, 0, 0},
                          {0, -1, 0},
                          {0.5, 0.5, 1},
                          {5, 5, 5},
                          {1, 0, 0}},
                         {{0, 1, 2}, {0, 3, 4}, {0, 1, 5}, {1, 0, 4}, {2, 2, 3}, {2, 0, 1}});
  const MeshReport r = analyze(m);
  EXPECT_EQ(r.vertices, 8);
  EXPECT_EQ(r.unreferenced_vertices, 2);  // 6 and 7 (7 duplicates 1's position)
  EXPECT_EQ(r.duplicate_vertices, 1);
  EXPECT_EQ(r.degenerate_faces, 1);
  EXPECT_EQ(r.duplicate_faces, 1);
  EXPECT_EQ(r.non_manifold_edges, 1);  // (0,1) used by faces 0, 2, 3, 5
  EXPECT_FALSE(r.clean());
  EXPECT_NE(r.warnings().find("non-manifold edges"), std::string::npos);
}

TEST(MeshReport, BowtieVertexIsNonManifold) {
  const TriMesh m =
      make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  const MeshReport r = analyze(m);
  EXPECT_EQ(r.non_manifold_vertices, 1);
  EXPECT_EQ(r.non_manifold_edges, 0);
  EXPECT_EQ(r.components, 1);
}

// The counts of non-manifold vertices and duplicate faces equal their definitions written
// out plainly: v is pinched when the faces with corner v, two of them linked when they share
// another corner, form more than one set; a face is a duplicate when an earlier face has the
// same corners in any order. Random faces on 3 vertices (hundreds of faces a vertex), on few
// (repeated indices, duplicate faces, edges of one to many faces) and on many (edges of at
// most two faces, so pinches without a non-manifold edge), at 1, 2 and 3 threads, by analyze
// and by prepare_mesh (whose adjacency numbers the vertices in another order).
TEST(MeshReport, NonManifoldVerticesAndDuplicateFacesEqualPlainCounts) {
  std::mt19937 rng(11);
  for (const auto& [nv, nf] : {std::pair{3, 200}, std::pair{6, 12}, std::pair{10, 30},
                               std::pair{40, 25}, std::pair{300, 120}, std::pair{2000, 1800}}) {
    TriMesh m;
    m.V.resize(nv, 3);
    for (int v = 0; v < nv; ++v) m.V.row(v) << v % 7, v % 11 * 0.5, v * 0.01;
    m.F.resize(nf, 3);
    std::uniform_int_distribution<int32_t> corner(0, nv - 1);
    for (int f = 0; f < nf; ++f) {
      m.F.row(f) << corner(rng), corner(rng), corner(rng);
      if (f % 9 == 4) m.F(f, 2) = m.F(f, 1);                   // a repeated index
      if (f % 13 == 6) m.F.row(f) = m.F.row(f - 1).reverse();  // a duplicate face
    }
    int64_t expected = 0;
    for (int32_t v = 0; v < nv; ++v) {
      std::vector<int> at;
      for (int f = 0; f < nf; ++f)
        if (m.F(f, 0) == v || m.F(f, 1) == v || m.F(f, 2) == v) at.push_back(f);
      std::vector<int> set(at.size());
      std::iota(set.begin(), set.end(), 0);
      const auto root = [&](int i) {
        while (set[i] != i) i = set[i];
        return i;
      };
      for (size_t i = 0; i < at.size(); ++i)
        for (size_t j = 0; j < i; ++j)
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
              if (m.F(at[i], a) != v && m.F(at[i], a) == m.F(at[j], b))
                set[root(static_cast<int>(i))] = root(static_cast<int>(j));
      int roots = 0;
      for (size_t i = 0; i < at.size(); ++i) roots += root(static_cast<int>(i)) == int(i);
      expected += roots > 1;
    }
    if (nv > 3) {
      EXPECT_GT(expected, 0) << nv;
    }
    int64_t duplicates = 0;
    for (int f = 0; f < nf; ++f) {
      bool earlier = false;
      for (int g = 0; g < f && !earlier; ++g) {
        std::multiset<int32_t> a, b;
        for (int k = 0; k < 3; ++k) a.insert(m.F(f, k)), b.insert(m.F(g, k));
        earlier = a == b;
      }
      duplicates += earlier;
    }
    EXPECT_GT(duplicates, 0) << nv;
    for (int threads : {1, 2, 3}) {
      set_thread_count(threads);
      const MeshReport r = analyze(m), p = prepare_mesh(m).report;
      EXPECT_EQ(r.non_manifold_vertices, expected) << nv << ", " << threads;
      EXPECT_EQ(p.non_manifold_vertices, expected) << nv << ", " << threads;
      EXPECT_EQ(r.duplicate_faces, duplicates) << nv << ", " << threads;
      EXPECT_EQ(p.duplicate_faces, duplicates) << nv << ", " << threads;
    }
    set_thread_count(0);
  }
}

TEST(RequireManifold, NamesTheCountsOrPasses) {
  require_manifold(analyze(shapes::geodesic_sphere(3)), "sphere", "unused");
  const TriMesh bowtie =
      make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}, {0, 3, 4}});
  try {
    require_manifold(analyze(bowtie), "bowtie.off", "MSDM2 needs a manifold");
    ADD_FAILURE() << "accepted a non-manifold vertex";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "bowtie.off: non-manifold mesh (0 edges, 1 vertices); MSDM2 needs a manifold");
  }
}

TEST(RequireValid, RefusesBadMeshes) {
  EXPECT_THROW(require_valid(TriMesh{}), InvalidInput);
  TriMesh nan = make({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}, {{0, 1, 2}});
  EXPECT_THROW(require_valid(nan), InvalidInput);
  TriMesh range = make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}});
  EXPECT_THROW(require_valid(range), InvalidInput);
  TriMesh point = make({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}, {{0, 1, 2}});
  EXPECT_THROW(require_valid(point), InvalidInput);
  EXPECT_NO_THROW(require_valid(make({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}})));
}

// Coordinates whose bounding box overflows (L = inf) are refused with the two vertices that
// span it; so is a box too small to normalise (subnormal L).
TEST(RequireValid, RefusesOverflowingAndSubnormalBoxes) {
  const TriMesh wide = make({{0, 0, 0}, {-1e308, 1, 0}, {1e308, 0, 1}}, {{0, 1, 2}});
  try {
    require_valid(wide);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("vertex 1"), std::string::npos) << what;
    EXPECT_NE(what.find("vertex 2"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_NO_THROW(require_valid(make({{0, 0, 0}, {-1e307, 1, 0}, {1e307, 0, 1}}, {{0, 1, 2}})));
  EXPECT_THROW(require_valid(make({{0, 0, 0}, {4e-320, 0, 0}, {0, 4e-320, 0}}, {{0, 1, 2}})),
               InvalidInput);
}

// Degeneracy is relative to L: a clean sphere scaled to 1e300, 1e-300 or 1e-160 (where areas
// overflow or underflow in absolute units) gives the report of the unit sphere.
TEST(MeshReport, ScaleInvariant) {
  const TriMesh unit = shapes::geodesic_sphere(3);
  const MeshReport expected = analyze(unit);
  ASSERT_TRUE(expected.clean());
  for (const double scale : {1e300, 1e-300, 1e-160, 1e154, 3.0}) {
    TriMesh m = unit;
    m.V *= scale;
    require_valid(m);
    const MeshReport r = analyze(m);
    EXPECT_EQ(r.degenerate_faces, 0) << scale;
    EXPECT_TRUE(r.clean()) << scale << ": " << r.warnings();
    EXPECT_EQ(r.edges, expected.edges) << scale;
    EXPECT_EQ(r.components, expected.components) << scale;
  }
}

}  // namespace
}  // namespace asperity
