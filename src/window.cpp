#include "asperity/window.h"

#include <cmath>

#include "detail/window_geometry.h"

namespace asperity {

WindowBuilder::WindowBuilder(const Adjacency& adjacency)
    : adjacency_(adjacency), stamp_(static_cast<size_t>(adjacency.num_vertices()), 0) {}

const Window& WindowBuilder::build(const Positions& P, int32_t center, double r,
                                   bool with_inner_edges) {
  if (++current_ == 0) {  // stamps wrapped around: forget every old mark once in 2^32 builds
    std::fill(stamp_.begin(), stamp_.end(), 0);
    current_ = 1;
  }
  Window& w = window_;
  w.vertices.clear();
  w.edge_points.clear();
  w.inner_edges.clear();
  const double r2 = r * r;
  const double* const pos = P.data();
  const double ox = pos[3 * center], oy = pos[3 * center + 1], oz = pos[3 * center + 2];
  const int32_t* const offsets = adjacency_.offsets.data();
  const int32_t* const neighbors = adjacency_.neighbors.data();
  const int32_t* const edges = adjacency_.edge_of.data();

  stamp_[center] = current_;
  w.vertices.push_back(center);
  // Breadth-first over members; w.vertices doubles as the queue.
  for (size_t head = 0; head < w.vertices.size(); ++head) {
    const int32_t a = w.vertices[head];
    const double ax = pos[3 * a] - ox, ay = pos[3 * a + 1] - oy, az = pos[3 * a + 2] - oz;
    for (int32_t k = offsets[a]; k < offsets[a + 1]; ++k) {
      const int32_t b = neighbors[k];
      if (stamp_[b] == current_) {  // already a member: the edge is inner
        if (with_inner_edges && a < b) w.inner_edges.push_back(edges[k]);
        continue;
      }
      const double bx = pos[3 * b] - ox, by = pos[3 * b + 1] - oy, bz = pos[3 * b + 2] - oz;
      const double b2 = bx * bx + by * by + bz * bz;
      if (b2 < r2) {
        stamp_[b] = current_;
        w.vertices.push_back(b);
        if (with_inner_edges && a < b) w.inner_edges.push_back(edges[k]);
        // a > b: the edge is recorded when b is expanded and finds a already a member.
      } else {
        const double t = detail::sphere_exit(ax, ay, az, bx - ax, by - ay, bz - az, r2);
        w.edge_points.push_back({a, b, edges[k], t});
      }
    }
  }
  return w;
}

Window local_window(const TriMesh& mesh, const Adjacency& adjacency, int32_t center, double r) {
  WindowBuilder builder(adjacency);
  return builder.build(mesh.V, center, r, true);
}

double window_mean(const Window& window, std::span<const double> values) {
  const size_t n = window.vertices.size() + window.edge_points.size();
  if (n == 0) return 0.0;
  double sum = 0;
  for (const int32_t v : window.vertices) sum += values[v];
  for (const EdgePoint& e : window.edge_points)
    sum += (1 - e.t) * values[e.inside] + e.t * values[e.outside];
  return sum / static_cast<double>(n);
}

}  // namespace asperity
