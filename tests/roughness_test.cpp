#include "asperity/roughness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "asperity/adjacency.h"
#include "asperity/colormap.h"
#include "asperity/threads.h"
#include "shapes.h"

namespace asperity {
namespace {

Roughness roughness_of(const TriMesh& m, RoughnessOptions o) {
  return compute_roughness(m, o);
}

// Mean of R over the vertices whose original position satisfies `pick`.
template <class Pick>
double mean_where(const TriMesh& m, const Eigen::VectorXd& R, Pick pick) {
  double sum = 0;
  int64_t n = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (pick(Eigen::Vector3d(m.V.row(v).transpose()))) {
      sum += R[v];
      ++n;
    }
  EXPECT_GT(n, 0);
  return n ? sum / static_cast<double>(n) : 0.0;
}

// A sphere of radius 0.5 (L = 1) whose cap z > 0.2 carries bumps of wavelength 0.05 and
// amplitude `amplitude`: a fixed geometric field, so every resolution gets the same bumps.
// 0.05 is about six edge lengths of the 40K-vertex sphere: resolved at both resolutions
// used below (at 0.03, 3.5 edges, the coarse mesh under-samples the bumps and its cap mean
// is 22 % below the fine one's; docs/algorithms.md).
TriMesh rough_cap_sphere(int n, double amplitude, uint32_t seed = 1) {
  TriMesh m = shapes::geodesic_sphere(n, 0.5);
  const auto field = shapes::bump_field(0.05, seed);
  shapes::displace(
      m, amplitude, field, [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0.2; });
  return m;
}

// Curvature ball fixed at 1 % of L on both resolutions, so only the triangulation changes.
RoughnessOptions cap_options() {
  RoughnessOptions o;
  o.scale = 0.03;
  o.curvature.radius = 0.01;
  o.curvature.rule = RadiusRule::Fixed;
  return o;
}

auto on_cap = [](const Eigen::Vector3d& p) { return p.z() > 0.25; };
auto off_cap = [](const Eigen::Vector3d& p) { return p.z() < 0.1; };

TEST(Roughness, SmoothSphereIsNearlyZero) {
  const TriMesh sphere = shapes::geodesic_sphere(40, 0.5);
  const Roughness r = roughness_of(sphere, cap_options());
  const Roughness rough = roughness_of(rough_cap_sphere(40, 0.003), cap_options());
  EXPECT_GE(r.roughness.minCoeff(), 0.0);
  // kmax on this sphere is 2 (1/L); what remains after smoothing is a few % of it.
  EXPECT_LT(r.roughness.maxCoeff(), 0.1);
  EXPECT_LT(r.roughness.maxCoeff(), 0.05 * rough.roughness.maxCoeff());
}

// The acceptance case: a rough cap at two resolutions that both resolve the bumps. The cap
// is at least 10 times as rough as the smooth part, the two cap means agree within 20 %, and
// so do the 10th, 50th and 90th percentiles of the cap values (close distributions).
TEST(Roughness, RoughCapAtTwoResolutions) {
  double cap_mean[2];
  std::vector<double> cap_values[2];
  int i = 0;
  for (const int n : {64, 128}) {  // 40,962 and 163,842 vertices
    const TriMesh m = rough_cap_sphere(n, 0.003);
    const Roughness r = roughness_of(m, cap_options());
    cap_mean[i] = mean_where(m, r.roughness, on_cap);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v)
      if (on_cap(Eigen::Vector3d(m.V.row(v).transpose()))) cap_values[i].push_back(r.roughness[v]);
    const double smooth_mean = mean_where(m, r.roughness, off_cap);
    EXPECT_GT(cap_mean[i], 10 * smooth_mean)
        << n << ": cap " << cap_mean[i] << " smooth " << smooth_mean;
    ++i;
  }
  EXPECT_NEAR(cap_mean[1] / cap_mean[0], 1.0, 0.2) << cap_mean[0] << " vs " << cap_mean[1];
  for (const double p : {10.0, 50.0, 90.0}) {
    const double coarse = percentile(cap_values[0], p), fine = percentile(cap_values[1], p);
    EXPECT_NEAR(fine / coarse, 1.0, 0.2) << "percentile " << p << ": " << coarse << " vs " << fine;
  }
}

// The paper's edge-versus-roughness claim: a cube with sharp edges and one bumpy face is rough
// on that face and nearly zero along its sharp edges.
TEST(Roughness, NoisyFaceVersusSharpEdges) {
  TriMesh cube = shapes::cube(60);  // L = 1, edge length 1/60
  const auto field = shapes::bump_field(0.08, 9);
  shapes::displace(
      cube, 0.006, field, [](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, 1); },
      [](const Eigen::Vector3d& p) {
        return p.z() > 0.499 && std::abs(p.x()) < 0.4 && std::abs(p.y()) < 0.4;
      });
  RoughnessOptions o;
  o.scale = 0.05;
  const Roughness r = roughness_of(cube, o);
  const double face = mean_where(cube, r.roughness, [](const Eigen::Vector3d& p) {
    return p.z() > 0.45 && std::abs(p.x()) < 0.35 && std::abs(p.y()) < 0.35;
  });
  // Vertices within 0.02 of one of the eight cube edges away from the bumpy face.
  const double edges = mean_where(cube, r.roughness, [](const Eigen::Vector3d& p) {
    if (p.z() > 0.3) return false;
    int near_faces = 0;
    for (int k = 0; k < 3; ++k) near_faces += std::abs(p[k]) > 0.48;
    return near_faces >= 2;
  });
  EXPECT_GT(face, 10 * edges) << "face " << face << " edges " << edges;
}

TEST(Roughness, MonotoneInNoiseAmplitude) {
  double previous = -1;
  for (const double a : {0.0, 0.001, 0.002, 0.004}) {
    const TriMesh m = rough_cap_sphere(48, a);
    const double cap = mean_where(m, roughness_of(m, cap_options()).roughness, on_cap);
    EXPECT_GT(cap, previous) << "amplitude " << a;
    previous = cap;
  }
}

// R is computed on the mesh normalised to L = 1 (L = largest side of the axis-aligned
// bounding box). Scaling by a power of two is exact in floating point: bit-identical values.
// A translation with an exact rotation (a cyclic permutation of the axes) keeps L and changes
// only rounding. A general rotation also changes L (the box of a polyhedral sphere is not
// rotation invariant), hence the relative radii, slightly.
TEST(Roughness, InvariantToSimilarity) {
  const TriMesh m = rough_cap_sphere(40, 0.003);
  const Roughness base = roughness_of(m, cap_options());
  const Roughness scaled =
      roughness_of(shapes::transformed(m, {0, 0, 1}, 0, {0, 0, 0}, 8.0), cap_options());
  EXPECT_EQ(base.roughness, scaled.roughness);

  TriMesh moved = m;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    moved.V.row(v) << m.V(v, 1) + 3.25, m.V(v, 2) - 1.5, m.V(v, 0) + 7.0;
  const Roughness r = roughness_of(moved, cap_options());
  const double tol = 1e-6 * base.roughness.maxCoeff();
  Eigen::Index close = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    close += std::abs(r.roughness[v] - base.roughness[v]) <= tol;
  // Rounding can move a vertex lying on a window's sphere across it: nearly all agree.
  EXPECT_GT(static_cast<double>(close), 0.99 * static_cast<double>(m.V.rows()));

  const Roughness rotated =
      roughness_of(shapes::transformed(m, {1, -2, 0.5}, 0.9, {3, 1, -7}, 1.0), cap_options());
  EXPECT_NEAR(rotated.roughness.mean(), base.roughness.mean(), 0.02 * base.roughness.mean());
}

TEST(Roughness, BitIdenticalForAnyThreadCount) {
  const TriMesh m = rough_cap_sphere(40, 0.003, 4);
  set_thread_count(1);
  const Roughness one = roughness_of(m, cap_options());
  set_thread_count(2);
  const Roughness two = roughness_of(m, cap_options());
  set_thread_count(0);
  EXPECT_EQ(one.roughness, two.roughness);
  EXPECT_EQ(one.kav_smoothed, two.kav_smoothed);
}

// Degenerate input has a defined result: an isolated vertex and a zero-area face give
// finite values, and the isolated vertex (no window to smooth) gets R = 0.
TEST(Roughness, DegenerateInputIsDefined) {
  TriMesh m = rough_cap_sphere(12, 0.01);
  const auto nv = m.V.rows();
  m.V.conservativeResize(nv + 1, 3);
  m.V.row(nv) << 0.1, 0.1, 0.1;  // isolated, inside the sphere
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << 0, 0, 1;  // repeated index
  RoughnessOptions o;
  o.scale = 0.05;
  const Roughness r = roughness_of(m, o);
  EXPECT_TRUE(r.roughness.allFinite());
  EXPECT_TRUE(r.kav.allFinite() && r.kav_smoothed.allFinite());
  EXPECT_EQ(r.roughness[nv], 0.0);
}

}  // namespace
}  // namespace asperity
