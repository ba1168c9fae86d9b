#include "asperity/roughness/window.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "asperity/core/adjacency.h"
#include "shapes.h"

namespace asperity {
namespace {

Eigen::Vector3d pos(const TriMesh& m, int32_t v) {
  return m.V.row(v).transpose();
}

// Reference membership by a plain flood fill with std::set, independent of the builder.
std::set<int32_t> reference_members(const TriMesh& m, const Adjacency& adj, int32_t c, double r) {
  std::set<int32_t> members = {c};
  std::vector<int32_t> stack = {c};
  while (!stack.empty()) {
    const int32_t a = stack.back();
    stack.pop_back();
    for (const int32_t b : adj.neighbors_of(a))
      if ((pos(m, b) - pos(m, c)).norm() < r && members.insert(b).second) stack.push_back(b);
  }
  return members;
}

TEST(Window, MembersInsideConnectedAndEdgePointsOnSphere) {
  TriMesh mesh = shapes::geodesic_sphere(20, 1.0);
  shapes::jitter(mesh, 0.01, 11);
  const Adjacency adj = build_adjacency(mesh);
  WindowBuilder builder(adj);
  for (const int32_t c : {0, 17, 999, 2500}) {
    for (const double r : {0.05, 0.2, 0.6}) {
      const Window& w = builder.build(mesh.V, c, r, true);
      ASSERT_EQ(w.vertices.front(), c);
      const std::set<int32_t> got(w.vertices.begin(), w.vertices.end());
      EXPECT_EQ(got.size(), w.vertices.size()) << "a member listed twice";
      EXPECT_EQ(got, reference_members(mesh, adj, c, r));
      for (const int32_t v : w.vertices) EXPECT_LT((pos(mesh, v) - pos(mesh, c)).norm(), r);
      // One edge point per (member, non-member) edge, each exactly on the sphere.
      size_t crossing = 0;
      for (const int32_t a : w.vertices)
        for (const int32_t b : adj.neighbors_of(a)) crossing += got.count(b) == 0;
      EXPECT_EQ(w.edge_points.size(), crossing);
      for (const EdgePoint& e : w.edge_points) {
        EXPECT_TRUE(got.count(e.inside) == 1 && got.count(e.outside) == 0);
        EXPECT_GT(e.t, 0.0);
        EXPECT_LE(e.t, 1.0);
        const Eigen::Vector3d p =
            pos(mesh, e.inside) + e.t * (pos(mesh, e.outside) - pos(mesh, e.inside));
        EXPECT_NEAR((p - pos(mesh, c)).norm(), r, 1e-12);
      }
      // Inner edges: every edge between two members, once.
      size_t inner = 0;
      for (const int32_t a : w.vertices)
        for (const int32_t b : adj.neighbors_of(a)) inner += a < b && got.count(b);
      EXPECT_EQ(w.inner_edges.size(), inner);
    }
  }
}

// On a flat regular grid of spacing h, |W| h^2 approximates the disc area pi r^2.
TEST(Window, FlatGridCoversDiscArea) {
  const int n = 200;
  const TriMesh g = shapes::grid(n, 1.0);
  const Adjacency adj = build_adjacency(g);
  const double h = 1.0 / n;
  const int32_t center = (n / 2) * (n + 1) + n / 2;  // grid point (n/2, n/2)
  for (const double r : {0.05, 0.1, 0.2}) {
    const Window w = local_window(g, adj, center, r);
    const double area = static_cast<double>(w.vertices.size()) * h * h;
    EXPECT_NEAR(area / (std::numbers::pi * r * r), 1.0, 0.03) << "r = " << r;
  }
}

// Vertices inside the ball that are not connected to the centre through inside vertices do
// not belong to the window: a second sheet just above the first.
TEST(Window, DisconnectedInsideVerticesExcluded) {
  TriMesh a = shapes::grid(20, 1.0), b = shapes::grid(20, 1.0);
  b.V.col(2).array() += 0.02;
  TriMesh both;
  both.V.resize(a.V.rows() * 2, 3);
  both.V << a.V, b.V;
  both.F.resize(a.F.rows() * 2, 3);
  both.F << a.F, (b.F.array() + static_cast<int32_t>(a.V.rows())).matrix();
  const Adjacency adj = build_adjacency(both);
  const Window w = local_window(both, adj, 10 * 21 + 10, 0.2);
  for (const int32_t v : w.vertices) EXPECT_LT(v, a.V.rows());
  EXPECT_GT(w.vertices.size(), 20u);
}

TEST(Window, MeanOfConstantAndLinearFields) {
  const TriMesh g = shapes::grid(60, 1.0);
  const Adjacency adj = build_adjacency(g);
  const int32_t center = 30 * 61 + 30;
  const Window w = local_window(g, adj, center, 0.17);
  std::vector<double> one(g.V.rows(), 4.25), linear(g.V.rows());
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) linear[v] = 3 * g.V(v, 0) - 2 * g.V(v, 1);
  EXPECT_NEAR(window_mean(w, one), 4.25, 1e-12);
  // Edge points carry exact linear interpolation, so the mean of a linear field is the
  // field at the mean sample position: within the window's radius of the centre value.
  EXPECT_NEAR(window_mean(w, linear), 3 * 0.5 - 2 * 0.5, 0.05);
}

TEST(Window, IsolatedVertexIsItsOwnWindow) {
  TriMesh m = shapes::grid(2, 1.0);
  m.V.conservativeResize(m.V.rows() + 1, 3);
  m.V.row(m.V.rows() - 1) << 0.5, 0.5, 0.0;  // coincides with a grid vertex, no faces
  const Adjacency adj = build_adjacency(m);
  const Window w = local_window(m, adj, static_cast<int32_t>(m.V.rows() - 1), 0.3);
  EXPECT_EQ(w.vertices.size(), 1u);
  EXPECT_TRUE(w.edge_points.empty());
}

}  // namespace
}  // namespace asperity
