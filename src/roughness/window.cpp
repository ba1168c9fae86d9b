#include "asperity/roughness/window.h"

#include <cmath>

#include "roughness/window_geometry.h"

namespace asperity {

WindowBuilder::WindowBuilder(const Adjacency& adjacency)
    : adjacency_(adjacency), members_(static_cast<size_t>(adjacency.num_vertices())) {}

const Window& WindowBuilder::build(const Positions& P, int32_t center, double r,
                                   bool with_inner_edges) {
  members_.begin();
  const uint32_t cur = members_.current();
  Window& w = window_;
  w.inner_edges.clear();
  const double r2 = r * r;
  const double* const pos = P.data();
  const double ox = pos[3 * center], oy = pos[3 * center + 1], oz = pos[3 * center + 2];
  const int32_t* const offsets = adjacency_.offsets.data();
  const int32_t* const neighbors = adjacency_.neighbors.data();
  const int32_t* const edges = adjacency_.edge_of.data();
  uint32_t* const stamp = members_.data();

  // Breadth-first over members, written without data-dependent branches: whether a
  // neighbour is a member, a new member or beyond the sphere is unpredictable, so every
  // candidate is stored and the write position advances by the outcome. `queue_` doubles
  // as the member list; `crossing_` collects (member, outside, edge) for the edge points.
  if (queue_.size() < members_.size() + 1) queue_.resize(members_.size() + 1);
  int32_t* const queue = queue_.data();
  size_t tail = 0, crossings = 0;
  stamp[center] = cur;
  queue[tail++] = center;
  for (size_t head = 0; head < tail; ++head) {
    const int32_t a = queue[head];
    const int32_t begin = offsets[a], end = offsets[a + 1];
    if (crossing_.size() < crossings + static_cast<size_t>(end - begin))
      crossing_.resize(2 * (crossings + static_cast<size_t>(end - begin)));
    Crossing* const out = crossing_.data();
    for (int32_t k = begin; k < end; ++k) {
      const int32_t b = neighbors[k];
      const double bx = pos[3 * b] - ox, by = pos[3 * b + 1] - oy, bz = pos[3 * b + 2] - oz;
      const bool member = stamp[b] == cur;
      const bool inside = bx * bx + by * by + bz * bz < r2;
      const bool joins = !member & inside;
      stamp[b] = joins ? cur : stamp[b];
      queue[tail] = b;
      tail += joins;
      out[crossings] = {a, b, edges[k]};
      crossings += !member & !inside;
      if (with_inner_edges && (member | inside) && a < b) w.inner_edges.push_back(edges[k]);
      // a > b: the edge is recorded when b is expanded and finds a already a member.
    }
  }
  w.vertices.assign(queue, queue + tail);
  w.edge_points.resize(crossings);
  for (size_t i = 0; i < crossings; ++i) {
    const auto [a, b, e] = crossing_[i];
    const double ax = pos[3 * a] - ox, ay = pos[3 * a + 1] - oy, az = pos[3 * a + 2] - oz;
    const double t =
        detail::sphere_exit(ax, ay, az, pos[3 * b] - pos[3 * a], pos[3 * b + 1] - pos[3 * a + 1],
                            pos[3 * b + 2] - pos[3 * a + 2], r2);
    w.edge_points[i] = {a, b, e, t};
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
