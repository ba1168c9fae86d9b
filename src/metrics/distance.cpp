#include "asperity/metrics/distance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "core/parallel.h"
#include "core/random.h"
#include "metrics/closest_point.h"

namespace asperity {
namespace {

using Vec = Eigen::Vector3d;
// Samples of a mesh: its referenced vertices, then points spread over the faces in
// proportion to area (count per face = floor of its share plus a seeded remainder draw).
std::vector<Vec> surface_samples(const TriMesh& m, double per_vertex, uint64_t seed) {
  std::vector<Vec> out;
  const std::vector<uint8_t> used = referenced_mask(m);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (used[v]) out.push_back(position(m.V, static_cast<int32_t>(v)));
  std::vector<double> area(m.F.rows());
  double total = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec a = position(m.V, m.F(f, 0)), b = position(m.V, m.F(f, 1)),
              c = position(m.V, m.F(f, 2));
    area[f] = 0.5 * (b - a).cross(c - a).norm();
    total += area[f];
  }
  if (!(total > 0)) return out;
  const double wanted = per_vertex * static_cast<double>(out.size());
  detail::SplitMix64 rng{seed};
  auto uniform = [&] { return rng.uniform(); };

  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const double share = wanted * area[f] / total;
    auto n = static_cast<int64_t>(share);
    if (uniform() < share - static_cast<double>(n)) ++n;
    const Vec a = position(m.V, m.F(f, 0)), b = position(m.V, m.F(f, 1)),
              c = position(m.V, m.F(f, 2));
    for (int64_t i = 0; i < n; ++i) {
      double u = uniform(), v = uniform();
      if (u + v > 1) {  // fold the unit square onto the triangle: uniform by area
        u = 1 - u;
        v = 1 - v;
      }
      out.push_back(a + u * (b - a) + v * (c - a));
    }
  }
  return out;
}

struct OneSided {
  double rms = 0, max = 0;
};

OneSided one_sided(const std::vector<Vec>& samples, const detail::ClosestFaceGrid& grid) {
  std::vector<double> d(samples.size());
  detail::parallel_for(static_cast<int64_t>(samples.size()),
                       [&](int64_t i) { d[i] = grid.distance(samples[i]); });
  OneSided r;
  double sum2 = 0;
  for (const double x : d) {  // serial: a fixed summation order
    sum2 += x * x;
    r.max = std::max(r.max, x);
  }
  r.rms = samples.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(samples.size()));
  return r;
}

}  // namespace

SurfaceDistance surface_distance(const TriMesh& a, const TriMesh& b,
                                 const SurfaceDistanceOptions& o) {
  if (!(o.samples_per_vertex >= 0 && o.samples_per_vertex <= 1000))
    throw InvalidInput("surface_distance: samples_per_vertex must be in [0, 1000]");
  SurfaceDistance r;
  const BoundingBox box = bounding_box(a);
  r.L = box.max_side();
  r.vertex_distance_b = Eigen::VectorXd::Zero(b.V.rows());
  // The same surface: every distance is exactly 0. Eigen's == requires equal sizes.
  if (a.V.rows() == b.V.rows() && a.F.rows() == b.F.rows() && a.V == b.V && a.F == b.F) return r;

  // Both meshes in a's unit box (centred, divided by L), as every other metric works: areas
  // and squared distances of a mesh scaled by 1e+-300 would overflow or underflow (inf, or a
  // grid search that never stops), and the values are fractions of L anyway.
  const TriMesh ua{unit_box_positions(a.V, box), a.F}, ub{unit_box_positions(b.V, box), b.F};
  const detail::ClosestFaceGrid grid_a(ua, 2 * mean_face_side_length(ua)),
      grid_b(ub, 2 * mean_face_side_length(ub));
  const std::vector<Vec> sa = surface_samples(ua, o.samples_per_vertex, o.seed);
  const std::vector<Vec> sb = surface_samples(ub, o.samples_per_vertex, o.seed + 1);
  const OneSided ab = one_sided(sa, grid_b), ba = one_sided(sb, grid_a);
  r.rms_ab = ab.rms;
  r.hausdorff_ab = ab.max;
  r.rms_ba = ba.rms;
  r.hausdorff_ba = ba.max;
  r.samples_a = static_cast<int64_t>(sa.size());
  r.samples_b = static_cast<int64_t>(sb.size());
  detail::parallel_for(b.V.rows(), [&](int64_t v) {
    r.vertex_distance_b[v] = grid_a.distance(position(ub.V, static_cast<int32_t>(v)));
  });
  return r;
}

}  // namespace asperity
