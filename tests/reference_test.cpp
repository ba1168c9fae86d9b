// The optimised roughness pipeline against the plain brute-force reference of brute_force.h,
// stage by stage (window means, k_max, smoothing) and end to end (every field of Roughness),
// on meshes of a few hundred vertices: a closed sphere, two components close enough that
// windows hold vertices of the other one (inside the ball, not connected), and an open grid
// (boundary edges with one face). Agreement to 1e-12 relative: the two differ only in the
// order of their sums.

#include <gtest/gtest.h>

#include <random>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/smoothing.h"
#include "brute_force.h"
#include "roughness/shared_window.h"
#include "shapes.h"

namespace asperity {
namespace {

constexpr double kTolerance = 1e-12;

struct Case {
  std::string name;
  TriMesh mesh;
  double scale;  // eps, fraction of L
};

// 642 vertices, h = 0.067 L.
TriMesh jittered_sphere() {
  TriMesh m = shapes::geodesic_sphere(8, 0.5);
  shapes::jitter(m, 0.004, 21);
  return m;
}

// A sphere of radius 0.5 and one of radius 0.15 whose surfaces are 0.03 apart (804 vertices):
// the balls of radius eps L = 0.107 and 2 eps L reach across the gap.
TriMesh two_components() {
  TriMesh a = shapes::geodesic_sphere(8, 0.5), b = shapes::geodesic_sphere(4, 0.15);
  shapes::jitter(a, 0.003, 22);
  b.V.col(0).array() += 0.5 + 0.03 + 0.15;
  TriMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int32_t>(a.V.rows())).matrix();
  return m;
}

// An open 16 x 16 grid, jittered in all three coordinates (289 vertices).
TriMesh open_grid() {
  TriMesh m = shapes::grid(16, 1.0);
  shapes::jitter(m, 0.01, 23);
  return m;
}

std::vector<Case> cases() {
  return {{"sphere", jittered_sphere(), 0.1},
          {"two components", two_components(), 0.08},
          {"open grid", open_grid(), 0.1}};
}

// |got - want| <= tol max(1, max |want|) at every index.
void expect_equal(std::span<const double> want, const Eigen::VectorXd& got, const std::string& what,
                  double tol = kTolerance) {
  ASSERT_EQ(static_cast<size_t>(got.size()), want.size()) << what;
  double scale = 1;
  for (const double w : want) scale = std::max(scale, std::abs(w));
  double worst = 0;
  Eigen::Index at = 0;
  for (Eigen::Index v = 0; v < got.size(); ++v) {
    const double d = std::abs(got[v] - want[static_cast<size_t>(v)]);
    if (d > worst) worst = d, at = v;
  }
  EXPECT_LE(worst, tol * scale) << what << ": vertex " << at << " got " << got[at] << " want "
                                << want[static_cast<size_t>(at)];
}

Eigen::VectorXd as_vector(std::span<const double> x) {
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

TEST(Reference, WindowMeansEqualTheBruteForce) {
  for (const Case& c : cases()) {
    const Adjacency adj = build_adjacency(c.mesh);
    const brute::Topology topo = brute::topology(c.mesh);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 3);
    std::vector<double> field(static_cast<size_t>(c.mesh.V.rows()));
    for (double& x : field) x = u(rng);
    for (const double r : {0.07, 0.2}) {
      const std::vector<double> want = brute::window_means(c.mesh.V, topo, field, r);
      for (const bool shared : {true, false})
        expect_equal(want,
                     detail::window_means(c.mesh.V, adj, field, r, detail::Threads{1}, shared),
                     c.name + " r " + std::to_string(r) + (shared ? " shared" : " one by one"));
    }
  }
}

TEST(Reference, CurvatureEqualsTheBruteForce) {
  for (const Case& c : cases()) {
    const Adjacency adj = build_adjacency(c.mesh);
    const brute::Topology topo = brute::topology(c.mesh);
    for (const double rho : {0.05, 0.15}) {
      const Curvature k = compute_curvature(c.mesh, adj, {.radius_absolute = rho});
      expect_equal(brute::k_max(c.mesh, c.mesh.V, topo, rho), k.k_max,
                   c.name + " rho " + std::to_string(rho));
    }
  }
}

TEST(Reference, SmoothingEqualsTheBruteForce) {
  for (const Case& c : cases()) {
    const Adjacency adj = build_adjacency(c.mesh);
    const brute::Topology topo = brute::topology(c.mesh);
    const double eps = c.scale * bounding_box(c.mesh).max_side();
    const Positions want = brute::smooth(c.mesh, c.mesh.V, topo, eps);
    for (const bool shared : {true, false}) {
      SmoothingOptions o;  // the defaults: robust, 5 iterations, the paper's lambda and mu
      o.scale = c.scale;
      o.shared_windows = shared;
      const SmoothingResult s = smooth_adaptive(c.mesh, adj, o);
      const double worst = (s.V - want).cwiseAbs().maxCoeff();
      EXPECT_LE(worst, kTolerance * eps) << c.name << (shared ? " shared" : " one by one");
      // The comparison is not vacuous: the smoothing moved the mesh by far more.
      EXPECT_GT((want - c.mesh.V).cwiseAbs().maxCoeff(), 1e6 * kTolerance * eps) << c.name;
    }
  }
}

TEST(Reference, RoughnessEqualsTheBruteForce) {
  for (const Case& c : cases()) {
    const brute::Fields want = brute::roughness(c.mesh, c.scale);
    for (const bool shared : {true, false}) {
      RoughnessOptions o;
      o.scale = c.scale;
      o.shared_windows = shared;
      const Roughness r = compute_roughness(c.mesh, o);
      const std::string what = c.name + (shared ? " shared" : " one by one");
      expect_equal(want.k_max, r.k_max, what + " k_max");
      expect_equal(want.kav, r.kav, what + " kav");
      expect_equal(want.k_max_smoothed, r.k_max_smoothed, what + " k_max_smoothed");
      expect_equal(want.kav_smoothed, r.kav_smoothed, what + " kav_smoothed");
      expect_equal(want.roughness, r.roughness, what + " roughness");
      EXPECT_DOUBLE_EQ(r.curvature_radius, c.scale / 2) << what;
    }
    // Not a comparison of zeros: the jittered meshes are rough.
    EXPECT_GT(as_vector(want.roughness).maxCoeff(), 0.1) << c.name;
  }
}

}  // namespace
}  // namespace asperity
