#include "asperity/roughness/smoothing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"
#include "roughness/window_geometry.h"

namespace asperity {
namespace {

// s(v) of eqs. 4-5 for the window `w` of the vertex at p, just built by `builder`.
// Literal: the plain mean of the edge points. Curve-weighted: inside a face crossed by the
// sphere the curve enters through one crossing edge and leaves through the other, so the edge
// points are the vertices of the polyline where the sphere meets the surface; weighting each
// by half of its two segments turns the mean into the trapezoidal integral over that curve,
// which no longer depends on how many edges happen to cross it. In face (a, b, c) with member
// a and outside b, the other crossing edge is (c, b) when c is a member, else (a, c); its
// point is recomputed here rather than looked up, so no per-edge table is needed.
Eigen::Vector3d window_step(const Window& w, const WindowBuilder& builder, const Positions& P,
                            const Triangles& F, const Adjacency& adj, const Eigen::Vector3d& p,
                            double r2, bool curve) {
  const auto& ep = w.edge_points;
  if (ep.empty()) return Eigen::Vector3d::Zero();
  auto crossing_point = [&](int32_t inside, int32_t outside) {
    const Eigen::Vector3d a = position(P, inside), d = position(P, outside) - a, f = a - p;
    return Eigen::Vector3d(a +
                           detail::sphere_exit(f.x(), f.y(), f.z(), d.x(), d.y(), d.z(), r2) * d);
  };
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), weighted = Eigen::Vector3d::Zero();
  double total = 0;
  for (const EdgePoint& e : ep) {
    const Eigen::Vector3d a = position(P, e.inside);
    const Eigen::Vector3d x = a + e.t * (position(P, e.outside) - a);
    mean += x;
    if (!curve) continue;
    double weight = 0;
    for (const int32_t f : adj.edge_faces[e.edge]) {
      if (f < 0) continue;
      const auto c = static_cast<int32_t>(int64_t{F(f, 0)} + F(f, 1) + F(f, 2) - e.inside -
                                          e.outside);  // the third vertex
      if (c == e.inside || c == e.outside) continue;   // repeated index: no third vertex
      const Eigen::Vector3d y =
          builder.is_member(c) ? crossing_point(c, e.outside) : crossing_point(e.inside, c);
      weight += 0.5 * (y - x).norm();
    }
    weighted += weight * x;
    total += weight;
  }
  mean /= static_cast<double>(ep.size());
  if (curve && total > 0) return weighted / total - p;
  return mean - p;
}

}  // namespace

double flipped_faces_fraction(const Triangles& F, const Positions& before, const Positions& after) {
  int64_t counted = 0, flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n0 = (position(before, F(f, 1)) - position(before, F(f, 0)))
                                   .cross(position(before, F(f, 2)) - position(before, F(f, 0)));
    const Eigen::Vector3d n1 = (position(after, F(f, 1)) - position(after, F(f, 0)))
                                   .cross(position(after, F(f, 2)) - position(after, F(f, 0)));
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
  if (o.threads < 0) throw InvalidInput("smoothing: threads must be >= 0 (0: the process setting)");

  const bool curve = o.variant == SmoothingVariant::Robust;
  const auto nv = mesh.V.rows();
  std::vector<char> fixed(nv, 0);
  if (o.fix_boundary)
    for (int32_t e = 0; e < adjacency.num_edges(); ++e)
      if (adjacency.edge_face_count[e] == 1)
        fixed[adjacency.edge_vertices[e][0]] = fixed[adjacency.edge_vertices[e][1]] = 1;
  const double r2 = eps * eps;

  Positions current = mesh.V, next(nv, 3);
  for (int pass = 0; pass < 2 * o.iterations; ++pass) {
    const double gamma = pass % 2 == 0 ? o.lambda : o.mu;
    detail::parallel_for(
        detail::Threads{o.threads}, nv, [&] { return WindowBuilder(adjacency); },
        [&](int64_t i, WindowBuilder& builder) {
          const auto v = static_cast<int32_t>(i);
          const Eigen::Vector3d p = position(current, v);
          Eigen::Vector3d step = Eigen::Vector3d::Zero();
          if (!fixed[v])
            step = window_step(builder.build(current, v, eps), builder, current, mesh.F, adjacency,
                               p, r2, curve);
          next.row(v) = (p + gamma * step).transpose();
        },
        64);
    current.swap(next);
    if (o.progress) o.progress(static_cast<double>(pass + 1) / (2 * o.iterations));
  }

  SmoothingResult r;
  r.flipped_faces_fraction = flipped_faces_fraction(mesh.F, mesh.V, current);
  for (Eigen::Index v = 0; v < nv; ++v)
    r.max_displacement = std::max(r.max_displacement, (current.row(v) - mesh.V.row(v)).norm());
  r.V = std::move(current);
  return r;
}

}  // namespace asperity
