#include "asperity/metrics/estimators.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

const std::vector<RoughnessMethod> kRivals = {
    RoughnessMethod::GeometricLaplacian, RoughnessMethod::M1, RoughnessMethod::M2,
    RoughnessMethod::CurvatureVariance, RoughnessMethod::Fmpd};

const double kFmpdFloor = std::pow(0.0005, 0.15);
const double kFmpdCeiling = std::pow(0.2, 0.15);

std::string name_of(RoughnessMethod m) {
  return std::string(method_name(m));
}

// Sphere of radius 0.5 (L = 1), 10 n^2 + 2 vertices (n = 12: mean edge about 0.045), with seeded
// uniform noise of `amplitude` (fraction of L) on every coordinate.
TriMesh noisy_sphere(double amplitude, uint32_t seed = 7, int n = 12) {
  TriMesh m = shapes::geodesic_sphere(n, 0.5);
  if (amplitude > 0) shapes::jitter(m, amplitude, seed);
  return m;
}

double mean(const Eigen::VectorXd& x) {
  return x.mean();
}

// "No roughness" value of each estimator: 0, or FMPD's clamped floor.
double floor_of(RoughnessMethod m) {
  return m == RoughnessMethod::Fmpd ? kFmpdFloor : 0.0;
}

TEST(EstimatorNames, RoundTripAndErrors) {
  for (const RoughnessMethod m : kRivals) EXPECT_EQ(parse_method(method_name(m)), m);
  EXPECT_EQ(parse_method("lavoue2009"), RoughnessMethod::Lavoue2009);
  EXPECT_EQ(name_of(RoughnessMethod::CurvatureVariance), "curvature-variance");
  EXPECT_EQ(method_names(), "lavoue2009, gl, m1, m2, curvature-variance, fmpd");
  try {
    parse_method("GL");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("curvature-variance"), std::string::npos) << e.what();
  }
  // Lavoue2009 goes through compute_roughness with the options' lavoue2009 field.
  EstimatorOptions lavoue;
  lavoue.lavoue2009.scale = 0.02;
  const TriMesh sphere = noisy_sphere(0.01);
  EXPECT_EQ(estimate_roughness(sphere, RoughnessMethod::Lavoue2009, lavoue),
            compute_roughness(sphere, {.scale = 0.02}).roughness);
  lavoue.lavoue2009.scale = 0.5;
  EXPECT_THROW(estimate_roughness(sphere, RoughnessMethod::Lavoue2009, lavoue), InvalidInput);
  EstimatorOptions bad;
  bad.m2_scales = 0;
  EXPECT_THROW(estimate_roughness(noisy_sphere(0), RoughnessMethod::M2, bad), InvalidInput);
  bad = {};
  bad.cv_sigma = 0;
  EXPECT_THROW(estimate_roughness(noisy_sphere(0), RoughnessMethod::CurvatureVariance, bad),
               InvalidInput);
}

// On a flat grid every rival is exactly its "no roughness" value away from the boundary
// (2 rings in): GL's neighbour offsets are symmetric and dyadic, all dihedral angles,
// normal offsets and curvatures are exactly 0, and FMPD's angle deficits vanish to rounding.
TEST(EstimatorPlane, ExactlyFlatInside) {
  const int n = 16;
  const TriMesh plane = shapes::grid(n);  // coordinates k / 16: exact in binary
  for (const RoughnessMethod m : kRivals) {
    const Eigen::VectorXd r = estimate_roughness(plane, m);
    ASSERT_EQ(r.size(), plane.V.rows());
    for (Eigen::Index v = 0; v < plane.V.rows(); ++v) {
      const double x = plane.V(v, 0), y = plane.V(v, 1);
      const bool inside = std::min({x, 1 - x, y, 1 - y}) > 2.5 / n;
      if (inside) {
        EXPECT_EQ(r[v], floor_of(m)) << name_of(m) << " vertex " << v;
      }
      EXPECT_TRUE(std::isfinite(r[v]));
    }
  }
  // M1 and M2 are exactly 0 everywhere, boundary included (boundary edges are excluded, the
  // smoothing stays in the plane).
  EXPECT_EQ(estimate_roughness(plane, RoughnessMethod::M1).maxCoeff(), 0.0);
  EstimatorOptions incident;
  incident.m1_star = DihedralStar::Incident;
  EXPECT_EQ(estimate_roughness(plane, RoughnessMethod::M1, incident).maxCoeff(), 0.0);
  EXPECT_EQ(estimate_roughness(plane, RoughnessMethod::M2).maxCoeff(), 0.0);
}

// The mean strictly increases with the noise amplitude, and a smooth sphere stays well below a
// noisy one (5762 vertices, noise 0.01 L, about half the edge length). GL and the curvature
// variance are not 0 on the smooth sphere: GL keeps the normal part of the discrete Laplacian
// (the sagitta, about h^2 / 2R) and the curvature estimate varies with the triangulation.
TEST(EstimatorSphere, SmoothBelowNoisyAndMonotone) {
  const std::vector<double> amplitudes = {0.001, 0.002, 0.004};
  for (const RoughnessMethod m : kRivals) {
    std::vector<double> noisy;
    for (const double a : amplitudes)
      noisy.push_back(mean(estimate_roughness(noisy_sphere(a), m)) - floor_of(m));
    // Monotone from amplitude 0: the noise-free sphere is below the faintest noise.
    const double none = mean(estimate_roughness(noisy_sphere(0), m)) - floor_of(m);
    EXPECT_LT(none, noisy[0]) << name_of(m);
    EXPECT_LT(noisy[0], noisy[1]) << name_of(m);
    EXPECT_LT(noisy[1], noisy[2]) << name_of(m);
    const double smooth = mean(estimate_roughness(noisy_sphere(0, 7, 24), m)) - floor_of(m);
    const double rough = mean(estimate_roughness(noisy_sphere(0.01, 7, 24), m)) - floor_of(m);
    EXPECT_LT(smooth, 0.25 * rough) << name_of(m) << " smooth " << smooth << " noisy " << rough;
  }
}

TEST(EstimatorInvariance, UniformScalingByEightIsBitwise) {
  const TriMesh m = noisy_sphere(0.003);
  TriMesh big = m;
  big.V *= 8.0;
  big.V.col(0).array() += 16.0;  // and a translation by a power of two
  for (const RoughnessMethod method : kRivals) {
    const Eigen::VectorXd a = estimate_roughness(m, method), b = estimate_roughness(big, method);
    ASSERT_EQ(a.size(), b.size());
    for (Eigen::Index v = 0; v < a.size(); ++v)
      ASSERT_NEAR(a[v], b[v], 1e-9 * a.maxCoeff()) << name_of(method) << " vertex " << v;
  }
  // Pure scaling by 8 leaves every bit in place.
  TriMesh scaled = m;
  scaled.V *= 8.0;
  for (const RoughnessMethod method : kRivals) {
    const Eigen::VectorXd a = estimate_roughness(m, method), b = estimate_roughness(scaled, method);
    EXPECT_TRUE(a == b) << name_of(method);
  }
}

TEST(EstimatorThreads, BitIdenticalForOneAndTwoThreads) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh m = noisy_sphere(0.003);
  for (const RoughnessMethod method : kRivals) {
    set_thread_count(1);
    const Eigen::VectorXd one = estimate_roughness(m, method);
    set_thread_count(2);
    const Eigen::VectorXd two = estimate_roughness(m, method);
    EXPECT_TRUE(one == two) << name_of(method);
  }
  set_thread_count(0);
}

// An isolated vertex, a face with a repeated index, and a zero-length edge (a duplicated
// vertex used by a zero-area face): every value finite, the isolated vertex at the floor.
TEST(EstimatorDegenerate, FiniteWithIsolatedVertexAndRepeatedIndex) {
  TriMesh m = noisy_sphere(0.002);
  const auto nv = static_cast<int32_t>(m.V.rows());
  const auto nf = m.F.rows();
  m.V.conservativeResize(nv + 2, 3);
  m.V.row(nv) << 0.0, 0.0, 0.0;          // isolated
  m.V.row(nv + 1) = m.V.row(m.F(0, 0));  // duplicate of a face's corner
  m.F.conservativeResize(nf + 2, 3);
  m.F.row(nf) << m.F(1, 0), m.F(1, 0), m.F(1, 1);   // repeated index
  m.F.row(nf + 1) << m.F(0, 0), nv + 1, m.F(0, 1);  // zero-length edge, zero area
  for (const RoughnessMethod method : kRivals) {
    const Eigen::VectorXd r = estimate_roughness(m, method);
    ASSERT_EQ(r.size(), m.V.rows());
    EXPECT_TRUE(r.allFinite()) << name_of(method);
    EXPECT_EQ(r[nv], floor_of(method)) << name_of(method);
    EXPECT_GE(r.minCoeff(), floor_of(method)) << name_of(method);
  }
}

TEST(EstimatorFmpd, WithinClampedRange) {
  for (const double a : {0.0, 0.002, 0.02}) {
    const Eigen::VectorXd r = estimate_roughness(noisy_sphere(a), RoughnessMethod::Fmpd);
    EXPECT_GE(r.minCoeff(), kFmpdFloor) << a;
    EXPECT_LE(r.maxCoeff(), kFmpdCeiling) << a;
  }
  // Heavy noise saturates some vertices at the ceiling.
  const Eigen::VectorXd r = estimate_roughness(noisy_sphere(0.02), RoughnessMethod::Fmpd);
  EXPECT_EQ(r.maxCoeff(), kFmpdCeiling);
}

// Regular hexagonal fan of radius 1 with its centre lifted by h: every neighbour is at the
// same distance, so GL(centre) = p - centroid = (0, 0, h) exactly, and |GL| = h / L with
// L = 2 (the x extent).
TriMesh hex_fan(double h) {
  TriMesh m;
  m.V.resize(7, 3);
  m.V.row(0) << 0.0, 0.0, h;
  for (int i = 0; i < 6; ++i) {
    const double a = i * std::numbers::pi / 3;
    m.V.row(i + 1) << std::cos(a), std::sin(a), 0.0;
  }
  m.F.resize(6, 3);
  for (int i = 0; i < 6; ++i) m.F.row(i) << 0, i + 1, (i + 1) % 6 + 1;
  return m;
}

TEST(EstimatorHandComputed, GeometricLaplacianOfLiftedHexFan) {
  for (const double h : {0.05, 0.1, 0.3}) {
    const Eigen::VectorXd r = estimate_roughness(hex_fan(h), RoughnessMethod::GeometricLaplacian);
    EXPECT_NEAR(r[0], h / 2, 1e-12 * h) << h;
  }
}

// M1 of the lifted fan's centre: its six spokes share one dihedral angle and the rim edges are
// boundary (excluded), so the variance is 0 with either star. A rim vertex sees two spokes of
// that same angle only (its rim edges are boundary): 0 too.
TEST(EstimatorHandComputed, DihedralVarianceOfLiftedHexFan) {
  EstimatorOptions incident;
  incident.m1_star = DihedralStar::Incident;
  for (const EstimatorOptions& o : {EstimatorOptions{}, incident}) {
    const Eigen::VectorXd r = estimate_roughness(hex_fan(0.2), RoughnessMethod::M1, o);
    EXPECT_NEAR(r.maxCoeff(), 0.0, 1e-24);
  }
  // A fan with alternating heights on the rim has two spoke angles a and b, three of each:
  // the population variance at the centre (incident star) is ((a - b) / 2)^2.
  TriMesh m = hex_fan(0.0);
  for (int i = 0; i < 6; ++i) m.V(i + 1, 2) = i % 2 ? 0.3 : 0.0;
  const Eigen::VectorXd r = estimate_roughness(m, RoughnessMethod::M1, incident);
  auto normal = [&](int f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    return Eigen::Vector3d((b - a).cross(c - a).normalized());
  };
  // Spoke to rim vertex 1 (low) lies between faces 5 and 0; to rim vertex 2 (high) between
  // faces 0 and 1. By symmetry the others repeat these two.
  const double a = std::acos(normal(5).dot(normal(0))), b = std::acos(normal(0).dot(normal(1)));
  EXPECT_GT(std::abs(a - b), 0.01);
  EXPECT_NEAR(r[0], (a - b) * (a - b) / 4, 1e-12);
}

// FMPD of the lifted fan's centre: the spokes u_i = (cos a_i, sin a_i, -h) meet at the
// centre's corner angles theta with cos theta = (cos 60 + h^2) / (1 + h^2); a rim vertex has
// two base angles (pi - theta) / 2, so GC(centre) = 2 pi - 6 theta, GC(rim) = pi + theta and,
// every neighbour of the centre having the same GC, LR(centre) = |pi - 7 theta| whatever the
// weights. The output is LR^0.15 within [0.0005, 0.2] and clamped outside: a flat-ish fan
// (h = 0.1, LR about 4.2) reads 0.2^0.15; steep fans with theta = (pi -+ 0.05) / 7 read
// LR = 0.05 from either side of the root.
double fan_theta(double h) {
  return std::acos((0.5 + h * h) / (1 + h * h));
}
double fan_height(double theta) {  // inverse of fan_theta
  const double c = std::cos(theta);
  return std::sqrt((c - 0.5) / (1 - c));
}

TEST(EstimatorHandComputed, FmpdOfLiftedHexFan) {
  const double h = 0.1;
  ASSERT_GT(std::abs(std::numbers::pi - 7 * fan_theta(h)), 0.2);
  EXPECT_EQ(estimate_roughness(hex_fan(h), RoughnessMethod::Fmpd)[0], kFmpdCeiling);
  for (const double lr : {0.05, -0.05}) {
    const double steep = fan_height((std::numbers::pi - lr) / 7);
    const double theta = fan_theta(steep);
    ASSERT_NEAR(std::abs(std::numbers::pi - 7 * theta), 0.05, 1e-12);
    const Eigen::VectorXd r = estimate_roughness(hex_fan(steep), RoughnessMethod::Fmpd);
    EXPECT_NEAR(r[0], std::pow(std::abs(std::numbers::pi - 7 * theta), 0.15), 1e-12) << lr;
  }
}

// M1 on a roof (a grid folded along the grid line x = 0, so the crease edges have the
// dihedral angle 2 alpha and every other edge 0): over E(v) with a fraction p of crease edges
// the population variance is p (1 - p) (2 alpha)^2. A vertex on the crease has two crease
// edges among its incident ones; a vertex one column away has none incident, but where a crease
// edge is opposite it in one of its triangles the closed star adds it. E(v) is counted here from
// the faces, for both stars.
TEST(EstimatorOptionsEffect, M1StarChangesValues) {
  const int n = 8;
  const double alpha = 0.3;
  TriMesh roof = shapes::grid(n, 1.0);
  for (Eigen::Index v = 0; v < roof.V.rows(); ++v) {
    roof.V(v, 0) -= 0.5;
    roof.V(v, 2) = -std::abs(roof.V(v, 0)) * std::tan(alpha);
  }
  EstimatorOptions incident;
  incident.m1_star = DihedralStar::Incident;
  const Eigen::VectorXd closed = estimate_roughness(roof, RoughnessMethod::M1);
  const Eigen::VectorXd inc = estimate_roughness(roof, RoughnessMethod::M1, incident);
  auto on_crease = [&](int32_t v) { return roof.V(v, 0) == 0; };
  int checked = 0, differ = 0;
  for (int32_t v = 0; v < roof.V.rows(); ++v) {
    const double x = roof.V(v, 0), y = roof.V(v, 1);
    if (std::abs(x) > 1.5 / n || y < 1.5 / n || y > 1 - 1.5 / n) continue;  // no rim edge
    std::set<std::pair<int32_t, int32_t>> incident_edges, closed_edges;
    for (Eigen::Index f = 0; f < roof.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        if (roof.F(f, k) != v) continue;
        const int32_t b = roof.F(f, (k + 1) % 3), c = roof.F(f, (k + 2) % 3);
        incident_edges.insert({std::min(v, b), std::max(v, b)});
        incident_edges.insert({std::min(v, c), std::max(v, c)});
        closed_edges.insert({std::min(b, c), std::max(b, c)});
      }
    closed_edges.insert(incident_edges.begin(), incident_edges.end());
    auto variance = [&](const std::set<std::pair<int32_t, int32_t>>& edges) {
      double crease = 0;
      for (const auto& [a, b] : edges) crease += on_crease(a) && on_crease(b);
      const double p = crease / static_cast<double>(edges.size());
      return p * (1 - p) * 4 * alpha * alpha;
    };
    // acos near 1 turns a rounding of n1.n2 into up to 2e-8 rad on a flat edge.
    EXPECT_NEAR(inc[v], variance(incident_edges), 1e-7) << "x " << x << " y " << y;
    EXPECT_NEAR(closed[v], variance(closed_edges), 1e-7) << "x " << x << " y " << y;
    // The stars differ by construction where a crease edge is opposite v.
    differ += !on_crease(v) && variance(closed_edges) > 0.01 && variance(incident_edges) == 0;
    ++checked;
  }
  EXPECT_EQ(checked, 3 * (n - 3));
  EXPECT_GE(differ, 4);
  // M2's scales take effect too.
  const TriMesh m = noisy_sphere(0.003);
  EstimatorOptions one_scale;
  one_scale.m2_scales = 1;
  EXPECT_FALSE(estimate_roughness(m, RoughnessMethod::M2) ==
               estimate_roughness(m, RoughnessMethod::M2, one_scale));
}

}  // namespace
}  // namespace asperity
