#include "asperity/smoothing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "asperity/errors.h"
#include "asperity/window.h"
#include "detail/parallel.h"

namespace asperity {
namespace {

Eigen::Vector3d row(const Positions& P, int32_t i) { return P.row(i).transpose(); }

// Per-thread scratch: the window builder, and for the curve-weighted variant which edge
// point (if any) lies on each edge, so that edge points can be paired face by face.
struct Scratch {
  explicit Scratch(const Adjacency& adj, bool curve)
      : builder(adj), stamp(curve ? adj.num_edges() : 0, 0), point_of_edge(stamp.size()) {}
  WindowBuilder builder;
  std::vector<uint32_t> stamp;
  std::vector<int32_t> point_of_edge;
  std::vector<Eigen::Vector3d> points;
  std::vector<double> weight;
  uint32_t current = 0;
};

// The three edges of every face, for pairing the edge points of a window face by face.
std::vector<std::array<int32_t, 3>> face_edges(const Triangles& F, const Adjacency& adj) {
  std::vector<std::array<int32_t, 3>> out(F.rows());
  detail::parallel_for(F.rows(), [&](int64_t f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = F(f, k), b = F(f, (k + 1) % 3);
      int32_t e = -1;
      if (a != b) {
        const auto nb = adj.neighbors_of(a);
        const auto it = std::lower_bound(nb.begin(), nb.end(), b);
        e = adj.edge_of[adj.offsets[a] + (it - nb.begin())];
      }
      out[f][k] = e;
    }
  });
  return out;
}

// s(v) of eqs. 4-5 for the window `w` of vertex position p. Literal: the plain mean of the
// edge points. Curve-weighted: inside a face the sphere enters through one crossing edge and
// leaves through the other, so the edge points are the vertices of the polyline where the
// sphere meets the surface; weighting each by half of its two segments turns the mean into
// the trapezoidal integral over that curve, which no longer depends on how many edges happen
// to cross it. Falls back to the plain mean when the curve has no length.
Eigen::Vector3d window_step(const Window& w, const Positions& P, const Eigen::Vector3d& p,
                            const Adjacency& adj, const std::vector<std::array<int32_t, 3>>& fedges,
                            bool curve, Scratch& s) {
  const auto& ep = w.edge_points;
  if (ep.empty()) return Eigen::Vector3d::Zero();
  s.points.resize(ep.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < ep.size(); ++k) {
    const Eigen::Vector3d a = row(P, ep[k].inside);
    s.points[k] = a + ep[k].t * (row(P, ep[k].outside) - a);
    mean += s.points[k];
  }
  mean /= static_cast<double>(ep.size());
  if (!curve) return mean - p;

  if (++s.current == 0) {
    std::fill(s.stamp.begin(), s.stamp.end(), 0);
    s.current = 1;
  }
  for (size_t k = 0; k < ep.size(); ++k) {
    s.stamp[ep[k].edge] = s.current;
    s.point_of_edge[ep[k].edge] = static_cast<int32_t>(k);
  }
  s.weight.assign(ep.size(), 0.0);
  for (size_t k = 0; k < ep.size(); ++k)
    for (const int32_t f : adj.edge_faces[ep[k].edge]) {
      if (f < 0) continue;
      for (const int32_t other : fedges[f]) {
        if (other == ep[k].edge || other < 0 || s.stamp[other] != s.current) continue;
        s.weight[k] += 0.5 * (s.points[s.point_of_edge[other]] - s.points[k]).norm();
      }
    }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0;
  for (size_t k = 0; k < ep.size(); ++k) {
    sum += s.weight[k] * s.points[k];
    total += s.weight[k];
  }
  return total > 0 ? Eigen::Vector3d(sum / total - p) : Eigen::Vector3d(mean - p);
}

}  // namespace

double flipped_faces_fraction(const Triangles& F, const Positions& before, const Positions& after) {
  int64_t counted = 0, flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n0 = (row(before, F(f, 1)) - row(before, F(f, 0)))
                                   .cross(row(before, F(f, 2)) - row(before, F(f, 0)));
    const Eigen::Vector3d n1 = (row(after, F(f, 1)) - row(after, F(f, 0)))
                                   .cross(row(after, F(f, 2)) - row(after, F(f, 0)));
    if (n0.squaredNorm() == 0 || n1.squaredNorm() == 0) continue;
    ++counted;
    flipped += n0.dot(n1) < 0;
  }
  return counted ? static_cast<double>(flipped) / static_cast<double>(counted) : 0.0;
}

SmoothingResult smooth_adaptive(const TriMesh& mesh, const Adjacency& adjacency,
                                const SmoothingOptions& o) {
  double eps = o.scale_absolute;
  if (eps != 0) {
    if (!(eps > 0) || !std::isfinite(eps))
      throw InvalidInput("smoothing: scale_absolute must be a positive finite length");
  } else {
    if (!(o.scale > 0 && o.scale <= 0.5))
      throw InvalidInput("smoothing: scale must be in (0, 0.5] (a fraction of L), got " +
                         std::to_string(o.scale));
    eps = o.scale * bounding_box(mesh).max_side();
  }
  if (o.iterations < 0 || o.iterations > 1000)
    throw InvalidInput("smoothing: iterations must be in [0, 1000]");
  if (!(o.lambda > 0 && o.lambda < 1) || !(o.mu < 0 && o.mu > -1))
    throw InvalidInput("smoothing: lambda must be in (0, 1) and mu in (-1, 0)");

  const bool curve = o.variant == SmoothingVariant::Robust;
  const auto nv = mesh.V.rows();
  std::vector<char> fixed(nv, 0);
  if (o.fix_boundary)
    for (int32_t e = 0; e < adjacency.num_edges(); ++e)
      if (adjacency.edge_face_count[e] == 1)
        fixed[adjacency.edge_vertices[e][0]] = fixed[adjacency.edge_vertices[e][1]] = 1;
  std::vector<std::array<int32_t, 3>> fedges;
  if (curve) fedges = face_edges(mesh.F, adjacency);

  Positions current = mesh.V, next(nv, 3);
  for (int pass = 0; pass < 2 * o.iterations; ++pass) {
    const double gamma = pass % 2 == 0 ? o.lambda : o.mu;
    detail::parallel_for(
        nv, [&] { return Scratch(adjacency, curve); },
        [&](int64_t i, Scratch& s) {
          const auto v = static_cast<int32_t>(i);
          const Eigen::Vector3d p = row(current, v);
          Eigen::Vector3d step = Eigen::Vector3d::Zero();
          if (!fixed[v])
            step = window_step(s.builder.build(current, v, eps), current, p, adjacency, fedges,
                               curve, s);
          next.row(v) = (p + gamma * step).transpose();
        },
        64);
    current.swap(next);
  }

  SmoothingResult r;
  r.flipped_faces_fraction = flipped_faces_fraction(mesh.F, mesh.V, current);
  for (Eigen::Index v = 0; v < nv; ++v)
    r.max_displacement = std::max(r.max_displacement, (current.row(v) - mesh.V.row(v)).norm());
  r.V = std::move(current);
  return r;
}

}  // namespace asperity
