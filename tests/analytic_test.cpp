// Analytic truths of every stage of the roughness pipeline, through the public calls: each
// expected value is a closed form (or the spec's window mean of a closed-form field), never
// a number the code produced. A roof (two planes meeting at a straight crease) has k_max in
// closed form at every vertex and for every ball radius; spheres and cylinders have 1/r; a
// sinusoid on a plane is an eigenfunction of the smoothing with a known multiplier; and R
// is the asymmetric difference of the two returned window means.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/smoothing.h"
#include "brute_force.h"
#include "shapes.h"

namespace asperity {
namespace {

using std::numbers::pi;

// ---------------------------------------------------------------------------------------
// The roof: the grid [-1/2, 1/2]^2 (n by n cells, n even) folded along the grid line x = 0 by
// z = -|x| tan(alpha). Its box has L = 1 and centre (0, 0, -tan(alpha)/4), so the unit-box
// mesh is the roof itself shifted in z. Every edge off the crease lies in one plane (beta =
// 0); the crease edges have beta = 2 alpha. For a vertex at distance d < rho from the crease
// line, the ball of radius rho holds a chord of it of length 2 sqrt(rho^2 - d^2), reached
// through members (the grid row towards the crease and the crease itself are inside), so
//   T = 2 alpha 2 sqrt(rho^2 - d^2) / (pi rho^2) e_y e_yᵀ  and  k_max = 4 alpha sqrt(rho^2 - d^2) /
//   (pi rho^2)
// (0 beyond rho), as long as the chord stays inside the grid (|y| < 1/2 - rho).
constexpr int kRoofCells = 60;
const double kAlpha = 15 * pi / 180;

TriMesh roof() {
  TriMesh m = shapes::grid(kRoofCells, 1.0);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    m.V(v, 0) -= 0.5;
    m.V(v, 1) -= 0.5;
    m.V(v, 2) = -std::abs(m.V(v, 0)) * std::tan(kAlpha);
  }
  return m;
}

// Distance of a roof vertex to the crease line: |x| / cos(alpha) along its slope.
double crease_distance(const TriMesh& m, Eigen::Index v) {
  return std::abs(m.V(v, 0)) / std::cos(kAlpha);
}

double roof_k_max(double d, double rho) {
  return d < rho ? 4 * kAlpha * std::sqrt(rho * rho - d * d) / (pi * rho * rho) : 0.0;
}

// Mean length of the undirected edges (the h of RadiusRule::AtLeastMeanEdge), counted here.
double mean_edge_length_of(const TriMesh& m) {
  const brute::Topology topo = brute::topology(m);
  double sum = 0;
  int64_t n = 0;
  for (const auto& [e, faces] : topo.edge_faces) {
    sum += (m.V.row(e.first) - m.V.row(e.second)).norm();
    ++n;
  }
  return sum / static_cast<double>(n);
}

// k_max of the roof at every vertex whose chord lies inside the grid, for each radius rule:
// rho = eps / 2 (the default), max(curvature_radius, h) on either side of h, and
// curvature_radius exactly, also below one edge length (where the paper's rule would use h).
TEST(Analytic, RoofCurvatureAtEveryRadiusRule) {
  const TriMesh m = roof();
  const double h = mean_edge_length_of(m);
  ASSERT_GT(h, 1.0 / kRoofCells);
  struct Rule {
    RoughnessRadiusRule rule;
    double scale, curvature_radius, rho;
  };
  const std::vector<Rule> rules = {
      {RoughnessRadiusRule::HalfScale, 0.1, 0.005, 0.05},
      {RoughnessRadiusRule::HalfScale, 0.03, 0.005, 0.015},
      {RoughnessRadiusRule::AtLeastMeanEdge, 0.03, 0.005, h},
      {RoughnessRadiusRule::AtLeastMeanEdge, 0.03, 0.045, 0.045},
      {RoughnessRadiusRule::Fixed, 0.03, 0.01, 0.01},  // below h: still 0.01
      {RoughnessRadiusRule::Fixed, 0.03, 0.045, 0.045},
  };
  for (const Rule& rule : rules) {
    RoughnessOptions o;
    o.scale = rule.scale;
    o.radius_rule = rule.rule;
    o.curvature_radius = rule.curvature_radius;
    o.smoothing.iterations = 0;  // k_max of the input only: no need to smooth
    const Roughness r = compute_roughness(m, o);
    const std::string what =
        "rule " + std::to_string(static_cast<int>(rule.rule)) + " rho " + std::to_string(rule.rho);
    EXPECT_NEAR(r.curvature_radius, rule.rho, 1e-15) << what;
    const double peak = roof_k_max(0, rule.rho);  // 4 alpha / (pi rho) on the crease
    int on_crease = 0, beside = 0;
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
      if (std::abs(m.V(v, 1)) > 0.5 - rule.rho - 1e-9) continue;
      const double d = crease_distance(m, v);
      EXPECT_NEAR(r.k_max[v], roof_k_max(d, rule.rho), 1e-9 * peak) << what << " d " << d;
      on_crease += d == 0;
      beside += d > 0 && d < rule.rho;
    }
    EXPECT_GT(on_crease, 20) << what;
    if (rule.rho > 1.5 / kRoofCells) {
      EXPECT_GT(beside, 20) << what;  // off-crease values too
    }
  }
}

// kav = the mean of k_max over W_2eps (eq. 3 with eq. 2 edge values): on the roof, the
// closed-form k_max above averaged over the spec's window built plainly (brute_force.h), at
// the vertices whose window stays where the closed form holds. And its support in closed
// form: kav > 0 exactly where W_2eps reaches the band d < rho: a vertex at distance D sees
// grid vertices down to D - 2eps (spacing s = h_x / cos(alpha) along the slope), so kav > 0
// for D < 2eps + rho - s and kav = 0 for D > 2eps + rho + s (edge points reach one edge
// beyond the sphere).
TEST(Analytic, RoofWindowMeanOverTwiceTheScale) {
  const TriMesh m = roof();
  RoughnessOptions o;
  o.scale = 0.1;
  const double eps = o.scale, rho = eps / 2;
  const Roughness r = compute_roughness(m, o);
  ASSERT_NEAR(r.curvature_radius, rho, 1e-15);
  const brute::Topology topo = brute::topology(m);
  const Positions U = brute::unit_box(m.V);
  std::vector<double> field(static_cast<size_t>(m.V.rows()));
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) field[v] = roof_k_max(crease_distance(m, v), rho);
  const double peak = roof_k_max(0, rho);
  const double s = 1.0 / kRoofCells / std::cos(kAlpha);
  int compared = 0, positive = 0, zero = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double y = m.V(v, 1), D = crease_distance(m, v);
    if (std::abs(y) < 0.5 - rho - 2 * eps - s && std::abs(y) < 0.06) {
      const double want =
          brute::mean(brute::window(U, topo, static_cast<int32_t>(v), 2 * eps), field);
      EXPECT_NEAR(r.kav[v], want, 1e-9 * peak) << "vertex " << v << " D " << D;
      ++compared;
    }
    if (std::abs(y) > 0.5 - rho - 2 * eps - s) continue;
    if (D < 2 * eps + rho - s) {
      EXPECT_GT(r.kav[v], 1e-4 * peak) << "D " << D;
      ++positive;
    } else if (D > 2 * eps + rho + s) {
      EXPECT_LT(r.kav[v], 1e-12 * peak) << "D " << D;
      ++zero;
    }
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(positive, 100);
  EXPECT_GT(zero, 100);
}

// ---------------------------------------------------------------------------------------
// Spheres and cylinders: k_max = 1/r, in units of 1/L (the unit box), at every radius rule,
// with the ball spanning two to four edge lengths (the tolerances of Curvature's tests:
// mean within 5 %, every vertex within 7.5 %; cylinder within 3 % of 1/r off the rims).
TEST(Analytic, SphereAndCylinderCurvatureAtEveryRule) {
  const TriMesh sphere = shapes::geodesic_sphere(24, 0.5);  // 5,762 vertices, h = 0.022
  const double L = bounding_box(sphere).max_side();
  const double h = mean_edge_length_of(sphere) / L;
  struct Rule {
    RoughnessRadiusRule rule;
    double scale, curvature_radius, rho;
  };
  // (The scale sets rho only under HalfScale; elsewhere a small one keeps the kav windows cheap.)
  for (const Rule& rule :
       std::vector<Rule>{{RoughnessRadiusRule::HalfScale, 0.12, 0.005, 0.06},
                         {RoughnessRadiusRule::AtLeastMeanEdge, 0.02, 0.07, 0.07},
                         {RoughnessRadiusRule::Fixed, 0.02, 0.08, 0.08}}) {
    ASSERT_GT(rule.rho, 2 * h);
    RoughnessOptions o;
    o.scale = rule.scale;
    o.radius_rule = rule.rule;
    o.curvature_radius = rule.curvature_radius;
    o.smoothing.iterations = 0;
    const Roughness r = compute_roughness(sphere, o);
    EXPECT_DOUBLE_EQ(r.curvature_radius, rule.rho);
    const double k = L / 0.5;
    EXPECT_NEAR(r.k_max.mean() / k, 1.0, 0.05) << static_cast<int>(rule.rule);
    EXPECT_NEAR(r.k_max.minCoeff() / k, 1.0, 0.075) << static_cast<int>(rule.rule);
    EXPECT_NEAR(r.k_max.maxCoeff() / k, 1.0, 0.075) << static_cast<int>(rule.rule);
  }

  // Radius 0.5 and height 0.9: L = 1 (the ring's diameter); h about 0.034.
  const TriMesh cylinder = shapes::cylinder(0.5, 0.9, 96, 28);
  ASSERT_DOUBLE_EQ(bounding_box(cylinder).max_side(), 1.0);
  for (const RoughnessRadiusRule rule :
       {RoughnessRadiusRule::HalfScale, RoughnessRadiusRule::AtLeastMeanEdge,
        RoughnessRadiusRule::Fixed}) {
    RoughnessOptions o;
    o.scale = rule == RoughnessRadiusRule::HalfScale ? 0.2 : 0.02;
    o.radius_rule = rule;
    o.curvature_radius = 0.1;
    o.smoothing.iterations = 0;
    const Roughness r = compute_roughness(cylinder, o);
    EXPECT_DOUBLE_EQ(r.curvature_radius, 0.1);
    int checked = 0;
    for (Eigen::Index v = 0; v < cylinder.V.rows(); ++v) {
      const double z = cylinder.V(v, 2);
      if (z < 0.1 + 0.04 || z > 0.9 - 0.1 - 0.04) continue;
      EXPECT_NEAR(r.k_max[v], 2.0, 0.03 * 2.0) << static_cast<int>(rule) << " z " << z;
      ++checked;
    }
    EXPECT_GT(checked, 1000);
  }
}

// ---------------------------------------------------------------------------------------
// Taubin's transfer on a plane. z = A sin(k x) on a flat grid of spacing h: the edge points
// of W_eps(v) lie on the circle of radius eps around v, and the curve-weighted mean over them
// is the mean of z along the polygon they span. That mean is J0(k eps) z(v) up to
//   (kh)^2/8        the grid's piecewise-linear z against the sinusoid (an edge spans h in x;
//                   along each polygon side z is linear, so the trapezoidal weights are exact),
//   kh (h/eps)/4    the sides' sagitta (a side of at most sqrt(2) h cuts (sqrt(2) h)^2/(8 eps)
//                   inside the circle, times the slope kA),
//   h^2/(12 eps^2)  chord against arc length as the weight (1 - dphi^2/24 per side),
//   2 (kA)^2        the second-order geometry (z moves the edge points off the circle),
// in units of A: a multiplier m = J0(k eps) +- delta. One pass scales the sinusoid by
// 1 + gamma (m - 1); with kappa = 1 - J0(k eps), an iteration (lambda, then mu) by
//   g = (1 - lambda kappa)(1 - mu kappa),
// and the errors add to at most delta A (|mu| |1 - lambda kappa| + (1 + 2|mu|) |lambda|): the
// first pass's error (lambda delta A) passes through the second, whose operator has norm at
// most 1 + 2|mu|. Vertices farther than 2 (eps + 1.5 h) from the rim do not see it in two
// passes (a step reads positions at most eps plus one edge away). To first order in A nothing
// moves tangentially: the windows of the lattice are point-symmetric.
TEST(Analytic, TaubinTransferOfASinusoidOnAPlane) {
  const double h = 1.0, wavelength = 40 * h, k = 2 * pi / wavelength;
  const double eps = 2.404825557695773 / k;  // the first zero of J0: kappa = 1
  const double A = wavelength / 1000;
  const double margin = 2 * (eps + 1.5 * h);
  const int nx = static_cast<int>(std::ceil(2 * margin / h)) + 40, ny = nx - 36;
  // A rectangular grid with the diagonals of shapes::grid.
  TriMesh m;
  m.V.resize((nx + 1) * (ny + 1), 3);
  auto id = [&](int i, int j) { return static_cast<int32_t>(i * (ny + 1) + j); };
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) m.V.row(id(i, j)) << i * h, j * h, A * std::sin(k * i * h);
  m.F.resize(2 * nx * ny, 3);
  Eigen::Index f = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      if ((i + j) % 2 == 0) {
        m.F.row(f++) << id(i, j), id(i + 1, j), id(i + 1, j + 1);
        m.F.row(f++) << id(i, j), id(i + 1, j + 1), id(i, j + 1);
      } else {
        m.F.row(f++) << id(i, j), id(i + 1, j), id(i, j + 1);
        m.F.row(f++) << id(i + 1, j), id(i + 1, j + 1), id(i, j + 1);
      }
  const double L = bounding_box(m).max_side();
  ASSERT_DOUBLE_EQ(L, nx * h);

  SmoothingOptions o;  // the defaults, but one iteration
  o.scale = eps / L;
  o.iterations = 1;
  const SmoothingResult s = smooth_adaptive(m, build_adjacency(m), o);

  const double kappa = 1 - std::cyl_bessel_j(0.0, k * eps);
  const double g = (1 - brute::kLambda * kappa) * (1 - brute::kMu * kappa);
  const double delta = (k * h) * (k * h) / 8 + (k * h) * (h / eps) / 4 + h * h / (12 * eps * eps) +
                       2 * (k * A) * (k * A);
  const double tolerance = delta * (std::abs(brute::kMu) * std::abs(1 - brute::kLambda * kappa) +
                                    (1 + 2 * std::abs(brute::kMu)) * brute::kLambda);
  ASSERT_LT(tolerance, 0.02);  // 1.7 % of g: a 10 % change of lambda or mu moves g by 4 to 17 %
  // |dz| <= 2A pulls an edge point in from the circle by at most (2A)^2 / (2 eps): the
  // tangential part of a step is at most 2 A^2 / eps, |gamma| < 1, two passes.
  const double tangential = 4 * A * A / eps;
  double fit_num = 0, fit_den = 0;
  int measured = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double x = m.V(v, 0), y = m.V(v, 1);
    if (x < margin || x > L - margin || y < margin || y > ny * h - margin) continue;
    const double wave = std::sin(k * x);
    EXPECT_NEAR(s.V(v, 2), g * A * wave, tolerance * A) << "x " << x << " y " << y;
    EXPECT_NEAR(s.V(v, 0), x, tangential);
    EXPECT_NEAR(s.V(v, 1), y, tangential);
    fit_num += s.V(v, 2) * wave;
    fit_den += wave * wave;
    ++measured;
  }
  EXPECT_GT(measured, 150);
  EXPECT_NEAR(fit_num / fit_den / A, g, tolerance);  // measured 0.61809 for g = 0.61791
}

// ---------------------------------------------------------------------------------------
// A sphere with one inward bump of amplitude a against the smooth sphere. R is local: a
// vertex's R reads k_max within 2 eps (+ one edge) of it, k_max reads positions within
// rho (+ one edge), and each of the 10 smoothing passes reads positions within eps (+ one
// edge). So beyond D = b + 10 (eps + l) + 2 eps + rho + 2 l of the bump (radius b, l the
// longest edge) the two maps agree to rounding, while on the bump R grows with a and
// stands far above the smooth sphere's. The bump is away from the box's extremes, so L
// does not change.
TEST(Analytic, BumpAgainstTheSmoothSphere) {
  const TriMesh smooth = shapes::geodesic_sphere(24, 0.5);
  const Eigen::Vector3d centre = Eigen::Vector3d(1, 1, 1).normalized() * 0.5;
  const double b = 0.1;
  auto bumped = [&](double a) {
    TriMesh m = smooth;
    shapes::displace(
        m, -a,
        [&](const Eigen::Vector3d& p) {
          const double d = (p - centre).norm() / b;
          return d < 1 ? std::pow(std::cos(pi / 2 * d), 2) : 0.0;
        },
        [](const Eigen::Vector3d& p) { return p.normalized(); },
        [](const Eigen::Vector3d&) { return true; });
    return m;
  };
  RoughnessOptions o;
  o.scale = 0.03;
  const Roughness base = compute_roughness(smooth, o);
  const double L = bounding_box(smooth).max_side();
  double l = 0;
  for (Eigen::Index f = 0; f < smooth.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      l = std::max(l,
                   (smooth.V.row(smooth.F(f, k)) - smooth.V.row(smooth.F(f, (k + 1) % 3))).norm());
  const double eps = o.scale * L, rho = eps / 2;
  const double reach = b + 10 * (eps + l) + 2 * eps + rho + 2 * l;
  auto cap_mean = [&](const Eigen::VectorXd& R) {
    double sum = 0;
    int n = 0;
    for (Eigen::Index v = 0; v < R.size(); ++v)
      if ((smooth.V.row(v).transpose() - centre).norm() < b / 2) sum += R[v], ++n;
    return sum / n;
  };
  double previous = cap_mean(base.roughness);
  for (const double a : {0.002, 0.004}) {
    const TriMesh m = bumped(a);
    ASSERT_EQ(bounding_box(m).max_side(), L);
    const Roughness r = compute_roughness(m, o);
    int far = 0;
    const double tol = 1e-12 * base.kav.maxCoeff();
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
      if ((smooth.V.row(v).transpose() - centre).norm() < reach) continue;
      EXPECT_NEAR(r.roughness[v], base.roughness[v], tol) << "a " << a << " vertex " << v;
      ++far;
    }
    EXPECT_GT(far, 1000) << a;
    const double bump = cap_mean(r.roughness);
    EXPECT_GT(bump, 10 * base.roughness.mean()) << a;
    EXPECT_GT(bump, 1.5 * previous) << a;  // doubling a: more than half as rough again
    previous = bump;
  }
}

// ---------------------------------------------------------------------------------------
// Eqs. 6-7: R(v) = kav(v) - kav_s(v) where positive, else 0, at every vertex, from the two
// window means the call returns; on a sphere with a rough cap, where both signs occur.
TEST(Analytic, RoughnessIsTheAsymmetricDifference) {
  TriMesh m = shapes::geodesic_sphere(16, 0.5);
  shapes::displace(
      m, 0.006, shapes::bump_field(0.08, 3),
      [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0.1; });
  RoughnessOptions o;
  o.scale = 0.04;
  const Roughness r = compute_roughness(m, o);
  int above = 0, below = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double d = r.kav[v] - r.kav_smoothed[v];
    EXPECT_EQ(r.roughness[v], d > 0 ? d : 0.0) << v;
    above += d > 0;
    below += d < 0;
  }
  EXPECT_GT(above, 100);
  EXPECT_GT(below, 100);
}

}  // namespace
}  // namespace asperity
