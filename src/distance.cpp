#include "asperity/distance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "asperity/errors.h"
#include "detail/parallel.h"

namespace asperity {
namespace {

using Vec = Eigen::Vector3d;
Vec row(const Positions& P, int32_t i) {
  return P.row(i).transpose();
}

// Squared distance from p to triangle (a, b, c): the closest point by Voronoi regions of the
// triangle's vertices, edges and face (Ericson, Real-Time Collision Detection, 5.1.5).
double point_triangle_distance2(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  const Vec cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (c - b)).squaredNorm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // degenerate triangle: nearest of its three edges' ends
    return std::min({ap.squaredNorm(), bp.squaredNorm(), cp.squaredNorm()});
  }
  const double v = vb / denom, w = vc / denom;
  return (ap - v * ab - w * ac).squaredNorm();
}

// Uniform grid over a box with the triangles of a mesh binned by their bounding boxes (CSR).
class TriangleGrid {
 public:
  TriangleGrid(const TriMesh& m, const BoundingBox& box, double cell)
      : mesh_(m), cell_(std::max(cell, box.max_side() / 512)) {  // at most 512 cells per axis
    origin_ = box.min;
    for (int k = 0; k < 3; ++k)
      dims_[k] = std::clamp(static_cast<int>(std::ceil((box.max[k] - box.min[k]) / cell_)), 1, 512);
    const int64_t cells = int64_t{dims_[0]} * dims_[1] * dims_[2];
    start_.assign(cells + 1, 0);
    auto for_cells = [&](Eigen::Index f, auto&& fn) {
      Vec lo = row(m.V, m.F(f, 0)), hi = lo;
      for (int k = 1; k < 3; ++k) {
        lo = lo.cwiseMin(row(m.V, m.F(f, k)));
        hi = hi.cwiseMax(row(m.V, m.F(f, k)));
      }
      const auto a = cell_of(lo), b = cell_of(hi);
      for (int x = a[0]; x <= b[0]; ++x)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int z = a[2]; z <= b[2]; ++z) fn(index(x, y, z));
    };
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) for_cells(f, [&](int64_t c) { ++start_[c + 1]; });
    for (int64_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    tris_.resize(start_[cells]);
    std::vector<int64_t> fill(start_.begin(), start_.end() - 1);
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for_cells(f, [&](int64_t c) { tris_[fill[c]++] = static_cast<int32_t>(f); });
  }

  /// Distance from p to the nearest triangle: rings of cells around p's cell, stopping when
  /// no unvisited cell can hold anything nearer.
  double distance(const Vec& p) const {
    const auto c = cell_of(p);
    double best2 = std::numeric_limits<double>::infinity();
    const int max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    for (int r = 0; r <= max_ring; ++r) {
      for (int x = c[0] - r; x <= c[0] + r; ++x)
        for (int y = c[1] - r; y <= c[1] + r; ++y)
          for (int z = c[2] - r; z <= c[2] + r; ++z) {
            if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r)
              continue;  // only the shell of ring r
            if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2])
              continue;
            const int64_t cell = index(x, y, z);
            for (int64_t i = start_[cell]; i < start_[cell + 1]; ++i) {
              const int32_t f = tris_[i];
              best2 = std::min(best2, point_triangle_distance2(p, row(mesh_.V, mesh_.F(f, 0)),
                                                               row(mesh_.V, mesh_.F(f, 1)),
                                                               row(mesh_.V, mesh_.F(f, 2))));
            }
          }
      // Anything in ring r + 1 or beyond lies outside the block of rings 0..r around p's
      // cell: at least r cells plus p's distance to its own cell's nearest wall away.
      double wall = cell_;
      for (int k = 0; k < 3; ++k) {
        const double lo = origin_[k] + c[k] * cell_;
        wall = std::min({wall, p[k] - lo, lo + cell_ - p[k]});
      }
      const double reach = r * cell_ + std::max(0.0, wall);
      if (best2 <= reach * reach) break;
    }
    return std::sqrt(best2);
  }

 private:
  std::array<int, 3> cell_of(const Vec& p) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>(std::floor((p[k] - origin_[k]) / cell_)), 0, dims_[k] - 1);
    return c;
  }
  int64_t index(int x, int y, int z) const { return (int64_t{z} * dims_[1] + y) * dims_[0] + x; }
  const TriMesh& mesh_;
  double cell_;
  Vec origin_;
  std::array<int, 3> dims_{};
  std::vector<int64_t> start_;
  std::vector<int32_t> tris_;
};

// Samples of a mesh: its referenced vertices, then points spread over the faces in
// proportion to area (count per face = floor of its share plus a seeded remainder draw).
std::vector<Vec> surface_samples(const TriMesh& m, double per_vertex, uint64_t seed) {
  std::vector<Vec> out;
  std::vector<char> used(m.V.rows(), 0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[m.F(f, k)] = 1;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (used[v]) out.push_back(row(m.V, static_cast<int32_t>(v)));
  std::vector<double> area(m.F.rows());
  double total = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec a = row(m.V, m.F(f, 0)), b = row(m.V, m.F(f, 1)), c = row(m.V, m.F(f, 2));
    area[f] = 0.5 * (b - a).cross(c - a).norm();
    total += area[f];
  }
  if (!(total > 0)) return out;
  const double wanted = per_vertex * static_cast<double>(out.size());
  uint64_t state = seed;
  auto uniform = [&] {  // SplitMix64 -> [0, 1)
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const double share = wanted * area[f] / total;
    auto n = static_cast<int64_t>(share);
    if (uniform() < share - static_cast<double>(n)) ++n;
    const Vec a = row(m.V, m.F(f, 0)), b = row(m.V, m.F(f, 1)), c = row(m.V, m.F(f, 2));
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

OneSided one_sided(const std::vector<Vec>& samples, const TriangleGrid& grid) {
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

double mean_edge(const TriMesh& m) {
  double sum = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
  return m.F.rows() ? sum / static_cast<double>(3 * m.F.rows()) : 0.0;
}

}  // namespace

SurfaceDistance surface_distance(const TriMesh& a, const TriMesh& b,
                                 const SurfaceDistanceOptions& o) {
  if (!(o.samples_per_vertex >= 0 && o.samples_per_vertex <= 1000))
    throw InvalidInput("surface_distance: samples_per_vertex must be in [0, 1000]");
  SurfaceDistance r;
  r.L = bounding_box(a).max_side();
  r.vertex_distance_b = Eigen::VectorXd::Zero(b.V.rows());
  if (a.V == b.V && a.F == b.F) return r;  // the same surface: every distance is exactly 0

  BoundingBox box = bounding_box(a);
  const BoundingBox bb = bounding_box(b);
  box.min = box.min.cwiseMin(bb.min);
  box.max = box.max.cwiseMax(bb.max);
  const TriangleGrid grid_a(a, box, std::max(2 * mean_edge(a), 1e-3 * box.max_side()));
  const TriangleGrid grid_b(b, box, std::max(2 * mean_edge(b), 1e-3 * box.max_side()));
  const std::vector<Vec> sa = surface_samples(a, o.samples_per_vertex, o.seed);
  const std::vector<Vec> sb = surface_samples(b, o.samples_per_vertex, o.seed + 1);
  const OneSided ab = one_sided(sa, grid_b), ba = one_sided(sb, grid_a);
  r.rms_ab = ab.rms;
  r.hausdorff_ab = ab.max;
  r.rms_ba = ba.rms;
  r.hausdorff_ba = ba.max;
  r.samples_a = static_cast<int64_t>(sa.size());
  r.samples_b = static_cast<int64_t>(sb.size());
  detail::parallel_for(b.V.rows(), [&](int64_t v) {
    r.vertex_distance_b[v] = grid_a.distance(row(b.V, static_cast<int32_t>(v)));
  });
  return r;
}

}  // namespace asperity
