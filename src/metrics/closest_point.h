#pragma once
// Closest point on a triangle mesh, with the face that holds it (MSDM2's matching step).
//
// A uniform grid of triangles binned by their bounding boxes, searched in rings of cells
// around the query. The answer does not depend on the search order: among faces tied to
// rounding the smallest index wins, so results are reproducible for any number of threads
// (every query is independent and read-only) and stable under a rigid motion.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "asperity/core/mesh.h"

namespace asperity::detail {

/// Closest point to p on triangle (a, b, c) by the Voronoi regions of its corners, edges and
/// face (Ericson, Real-Time Collision Detection, 5.1.5). A query exactly at a corner returns
/// that corner bit for bit, which MSDM2(X, X) = 0 relies on.
inline Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // degenerate triangle: the nearest corner
    const double da = ap.squaredNorm(), db = bp.squaredNorm(), dc = cp.squaredNorm();
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
  }
  const double v = vb / denom, w = vc / denom;
  return a + v * ab + w * ac;
}

struct ClosestFacePoint {
  int32_t face = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance2 = std::numeric_limits<double>::infinity();
};

/// Uniform grid over the faces of one mesh (CSR cell lists), at most 256 cells per axis.
class ClosestFaceGrid {
 public:
  ClosestFaceGrid(const TriMesh& m, double cell) : mesh_(m) {
    const BoundingBox box = bounding_box(m);
    cell_ = std::max(cell, box.max_side() / 256);
    origin_ = box.min;
    for (int k = 0; k < 3; ++k)
      dims_[k] = std::clamp(static_cast<int>(std::ceil((box.max[k] - box.min[k]) / cell_)), 1, 256);
    const int64_t cells = int64_t{dims_[0]} * dims_[1] * dims_[2];
    start_.assign(cells + 1, 0);
    auto for_cells = [&](Eigen::Index f, auto&& fn) {
      Eigen::Vector3d lo = corner(f, 0), hi = lo;
      for (int k = 1; k < 3; ++k) {
        lo = lo.cwiseMin(corner(f, k));
        hi = hi.cwiseMax(corner(f, k));
      }
      const auto a = cell_of(lo), b = cell_of(hi);
      for (int z = a[2]; z <= b[2]; ++z)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x) fn(index(x, y, z));
    };
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) for_cells(f, [&](int64_t c) { ++start_[c + 1]; });
    for (int64_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    faces_.resize(start_[cells]);
    std::vector<int64_t> fill(start_.begin(), start_.end() - 1);
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for_cells(f, [&](int64_t c) { faces_[fill[c]++] = static_cast<int32_t>(f); });
  }

  /// Distance from p to the mesh surface (no face choice needed, so no tie pass).
  double distance(const Eigen::Vector3d& p) const { return std::sqrt(search(p).first); }

  /// Nearest face and point. Faces whose distances agree to rounding (a closest point on a
  /// shared edge or corner, computed from each face's own corners) count as tied and the
  /// smallest index wins, so the choice does not change when the coordinates are rounded
  /// differently (e.g. after a rigid motion). Rings of cells around p's cell are searched
  /// until no unvisited cell can hold a tied face, then the visited rings are scanned again
  /// for the tie.
  ClosestFacePoint nearest(const Eigen::Vector3d& p) const {
    const auto c = cell_of(p);
    const auto [best2, last_ring] = search(p);
    ClosestFacePoint best;
    const double limit = tie_limit(best2);
    for (int r = 0; r <= last_ring; ++r)
      for_shell(c, r, [&](int32_t f) {
        if (best.face >= 0 && f > best.face) return;
        const Eigen::Vector3d q =
            closest_point_on_triangle(p, corner(f, 0), corner(f, 1), corner(f, 2));
        const double d2 = (q - p).squaredNorm();
        if (d2 <= limit) best = {f, q, d2};
      });
    return best;
  }

 private:
  // Squared distance to the nearest face, and the last ring of cells that had to be searched
  // for it (and for any face tied with it).
  std::pair<double, int> search(const Eigen::Vector3d& p) const {
    const auto c = cell_of(p);
    double best2 = std::numeric_limits<double>::infinity();
    const int max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    int last_ring = max_ring;
    for (int r = 0; r <= max_ring; ++r) {
      for_shell(c, r, [&](int32_t f) {
        const Eigen::Vector3d q =
            closest_point_on_triangle(p, corner(f, 0), corner(f, 1), corner(f, 2));
        best2 = std::min(best2, (q - p).squaredNorm());
      });
      // Cells beyond ring r are at least r cells plus p's gap to its own cell's walls away.
      double wall = cell_;
      for (int k = 0; k < 3; ++k) {
        const double lo = origin_[k] + c[k] * cell_;
        wall = std::min({wall, p[k] - lo, lo + cell_ - p[k]});
      }
      const double reach = r * cell_ + std::max(0.0, wall);
      if (tie_limit(best2) < reach * reach) {
        last_ring = r;
        break;
      }
    }
    return {best2, last_ring};
  }

  // Squared distances up to this count as tied with best2: relative 1e-10 (far above
  // rounding, far below any real gap between faces) plus a floor of 1e-14 cells for
  // queries lying on the surface.
  double tie_limit(double best2) const {
    const double floor = 1e-14 * cell_;
    return best2 * (1 + 1e-10) + floor * floor;
  }
  template <class Fn>
  void for_shell(const std::array<int, 3>& c, int r, Fn&& fn) const {
    for (int z = c[2] - r; z <= c[2] + r; ++z)
      for (int y = c[1] - r; y <= c[1] + r; ++y)
        for (int x = c[0] - r; x <= c[0] + r; ++x) {
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r)
            continue;  // only the shell of ring r
          if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) continue;
          const int64_t cell = index(x, y, z);
          for (int64_t i = start_[cell]; i < start_[cell + 1]; ++i) fn(faces_[i]);
        }
  }
  Eigen::Vector3d corner(Eigen::Index f, int k) const {
    return mesh_.V.row(mesh_.F(f, k)).transpose();
  }
  std::array<int, 3> cell_of(const Eigen::Vector3d& p) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<int>(std::clamp(std::floor((p[k] - origin_[k]) / cell_), 0.0,
                                         static_cast<double>(dims_[k] - 1)));
    return c;
  }
  int64_t index(int x, int y, int z) const { return (int64_t{z} * dims_[1] + y) * dims_[0] + x; }

  const TriMesh& mesh_;
  double cell_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  std::array<int, 3> dims_{};
  std::vector<int64_t> start_;
  std::vector<int32_t> faces_;
};

}  // namespace asperity::detail
