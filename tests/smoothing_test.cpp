#include "asperity/roughness/smoothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "shapes.h"

namespace asperity {
namespace {

double radial_rms(const Positions& V, double r) {
  double sum = 0;
  for (Eigen::Index v = 0; v < V.rows(); ++v) sum += std::pow(V.row(v).norm() - r, 2);
  return std::sqrt(sum / static_cast<double>(V.rows()));
}

SmoothingResult smooth(const TriMesh& m, SmoothingOptions o) {
  return smooth_adaptive(m, build_adjacency(m), o);
}

SmoothingOptions with(SmoothingVariant variant, double scale) {
  return {.scale = scale, .variant = variant};
}

// Taubin's lambda/mu pair barely changes a smooth sphere: no shrinkage, tiny motion.
TEST(Smoothing, SmoothSphereBarelyMoves) {
  const TriMesh sphere = shapes::geodesic_sphere(30, 0.5);  // L = 1
  const SmoothingResult s = smooth(sphere, with(SmoothingVariant::Robust, 0.05));
  EXPECT_LT(s.max_displacement, 2e-3);
  EXPECT_LT(radial_rms(s.V, 0.5), 1e-3);
  EXPECT_EQ(s.flipped_faces_fraction, 0.0);
  // The literal variant keeps the shape too but slides vertices along the surface (the
  // tangential drift of docs/algorithms.md): three times as far.
  const SmoothingResult literal = smooth(sphere, with(SmoothingVariant::Literal, 0.05));
  EXPECT_LT(radial_rms(literal.V, 0.5), 1e-3);
  EXPECT_GT(literal.max_displacement, 2e-3);
}

// Spread of the distances to the centre: the noise, whatever the mean radius.
double radial_spread(const Positions& V) {
  const Eigen::VectorXd r = V.rowwise().norm();
  return std::sqrt((r.array() - r.mean()).square().mean());
}

// High-frequency noise (at the vertex scale) shrinks by a large factor, in both variants.
TEST(Smoothing, VertexNoiseShrinks) {
  TriMesh sphere = shapes::geodesic_sphere(30, 0.5);
  shapes::jitter(sphere, 0.004, 5);
  const double before = radial_spread(sphere.V);
  for (const auto variant : {SmoothingVariant::Robust, SmoothingVariant::Literal})
    EXPECT_LT(radial_spread(smooth(sphere, with(variant, 0.06)).V), before / 4);
}

// Relative difference of the displacement fields of a bumpy sphere smoothed at ~5K and
// ~44K vertices; the coarse lattice is a subset of the fine one, so they are compared at the
// shared vertices.
double resolution_difference(SmoothingVariant variant) {
  const auto field = shapes::bump_field(0.12, 3);
  auto make = [&](int n) {
    TriMesh m = shapes::geodesic_sphere(n, 0.5);
    shapes::displace(
        m, 0.02, field, [](const Eigen::Vector3d& p) { return p.normalized(); },
        [](const Eigen::Vector3d&) { return true; });
    return m;
  };
  const TriMesh coarse = make(22), fine = make(66);
  const SmoothingResult sc = smooth(coarse, with(variant, 0.06));
  const SmoothingResult sf = smooth(fine, with(variant, 0.06));
  std::map<std::array<long long, 3>, Eigen::Index> index;  // fine vertices by position
  auto key = [](const Eigen::Vector3d& p) {
    return std::array<long long, 3>{std::llround(p.x() * 1e9), std::llround(p.y() * 1e9),
                                    std::llround(p.z() * 1e9)};
  };
  for (Eigen::Index v = 0; v < fine.V.rows(); ++v) index[key(fine.V.row(v))] = v;
  double diff2 = 0, disp2 = 0;
  Eigen::Index matched = 0;
  for (Eigen::Index v = 0; v < coarse.V.rows(); ++v) {
    const auto it = index.find(key(coarse.V.row(v)));
    if (it == index.end()) continue;
    ++matched;
    const Eigen::Vector3d dc = (sc.V.row(v) - coarse.V.row(v)).transpose();
    const Eigen::Vector3d df = (sf.V.row(it->second) - fine.V.row(it->second)).transpose();
    diff2 += (dc - df).squaredNorm();
    disp2 += df.squaredNorm();
  }
  EXPECT_EQ(matched, coarse.V.rows());
  return std::sqrt(diff2 / disp2);
}

// The paper's Fig. 7 claim: the operator depends on eps, not on the triangulation. It holds
// for the curve-weighted variant (a few % difference); the literal mean over crossed edges
// is pulled towards the denser side of each window and differs many times more.
TEST(Smoothing, SameSurfaceAtTwoResolutions) {
  const double robust = resolution_difference(SmoothingVariant::Robust);
  const double literal = resolution_difference(SmoothingVariant::Literal);
  EXPECT_LT(robust, 0.05);
  EXPECT_GT(literal, 3 * robust);
}

TEST(Smoothing, BoundaryCanBeFixed) {
  TriMesh g = shapes::grid(30, 1.0);
  shapes::jitter(g, 0.003, 2);
  const Adjacency adj = build_adjacency(g);
  const SmoothingResult s = smooth_adaptive(g, adj, {.scale = 0.1, .fix_boundary = true});
  int checked = 0;
  for (int32_t e = 0; e < adj.num_edges(); ++e) {
    if (adj.edge_face_count[e] != 1) continue;
    for (const int32_t v : adj.edge_vertices[e]) {
      EXPECT_EQ(s.V.row(v), g.V.row(v));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2 * 120);         // 120 boundary edges
  EXPECT_GT(s.max_displacement, 0.0);  // the interior did move
}

TEST(Smoothing, ZeroIterationsIsIdentity) {
  TriMesh g = shapes::geodesic_sphere(8);
  const SmoothingResult s = smooth(g, {.iterations = 0});
  EXPECT_EQ(s.V, g.V);
  EXPECT_EQ(s.max_displacement, 0.0);
}

// Feature-preserving smoothing keeps the sharp edges of a clean cube: every prediction of an
// edge vertex lies on a face plane through it, and the planes across an edge predict the
// vertices beside it far from where they are. The robust variant rounds the edges.
TEST(Smoothing, FeaturePreservingKeepsCubeEdges) {
  const TriMesh box = shapes::cube(16);  // h = L / 16; eps = 0.1 L spans about 1.6 rings
  const SmoothingResult robust = smooth(box, with(SmoothingVariant::Robust, 0.1));
  const SmoothingResult feature = smooth(box, with(SmoothingVariant::FeaturePreserving, 0.1));
  EXPECT_GT(robust.max_displacement, 0.01);
  EXPECT_LT(feature.max_displacement, robust.max_displacement / 4);
  // On the edges themselves (two coordinates at the box's side) the difference is largest.
  double robust_edge = 0, feature_edge = 0;
  for (Eigen::Index v = 0; v < box.V.rows(); ++v) {
    if ((box.V.row(v).array().abs() > 0.5 - 1e-12).count() < 2) continue;
    robust_edge = std::max(robust_edge, (robust.V.row(v) - box.V.row(v)).norm());
    feature_edge = std::max(feature_edge, (feature.V.row(v) - box.V.row(v)).norm());
  }
  EXPECT_LT(feature_edge, robust_edge / 4);
}

// ...and still smooths noise on a flat part when the window spans more than a ring, but far
// less than the robust variant (which divides it by more than 4, VertexNoiseShrinks): the
// tangent planes of noisy edges, seen from eps away, predict p with errors of eps times the
// normals' tilt (docs/algorithms.md §3.4b).
TEST(Smoothing, FeaturePreservingSmoothsNoiseOnAPlane) {
  TriMesh plane = shapes::grid(40);  // z = 0, h = L / 40
  const double L = 1.0;
  for (Eigen::Index v = 0; v < plane.V.rows(); ++v) plane.V(v, 2) = 0;
  shapes::jitter(plane, 0.2 / 40 * L, 3);
  auto spread = [&](const Positions& V) {
    double sum = 0;
    int64_t n = 0;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double x = plane.V(v, 0), y = plane.V(v, 1);
      if (std::abs(x - 0.5) > 0.35 || std::abs(y - 0.5) > 0.35) continue;  // away from the rim
      sum += V(v, 2) * V(v, 2);
      ++n;
    }
    return std::sqrt(sum / static_cast<double>(n));
  };
  const double before = spread(plane.V);
  EXPECT_LT(spread(smooth(plane, with(SmoothingVariant::FeaturePreserving, 0.06)).V),
            0.75 * before);
}

// Below one ring the variant cannot move anything (docs/algorithms.md §3.4b), and bad
// influence widths are refused.
TEST(Smoothing, FeaturePreservingBelowARingAndOptions) {
  TriMesh sphere = shapes::geodesic_sphere(10, 0.5);
  shapes::jitter(sphere, 0.004, 5);
  const double h = shapes::mean_edge(sphere);
  const SmoothingResult s = smooth(sphere, with(SmoothingVariant::FeaturePreserving, 0.4 * h));
  EXPECT_LT(s.max_displacement, 1e-12);
  SmoothingOptions bad = with(SmoothingVariant::FeaturePreserving, 0.05);
  bad.influence = 0;
  EXPECT_THROW(smooth(sphere, bad), InvalidInput);
}

}  // namespace
}  // namespace asperity
