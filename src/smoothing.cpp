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

// Per-thread scratch of the curve-weighted variant: which edge point (if any) lies on an edge.
struct Scratch {
  explicit Scratch(const Adjacency& adj, bool curve)
      : builder(adj), stamp(curve ? adj.num_edges() : 0, 0), point_of_edge(stamp.size()) {}
  WindowBuilder builder;
  std::vector<uint32_t> stamp;
  std::vector<int32_t> point_of_edge;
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

std::vector<Eigen::Vector3d> unit_vertex_normals(const Positions& P, const Triangles& F) {
  std::vector<Eigen::Vector3d> n(P.rows(), Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {  // serial: a fixed summation order
    const Eigen::Vector3d a = row(P, F(f, 0)), b = row(P, F(f, 1)), c = row(P, F(f, 2));
    const Eigen::Vector3d area_normal = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) n[F(f, k)] += area_normal;
  }
  for (auto& v : n) {
    const double len = v.norm();
    v = len > 0 ? Eigen::Vector3d(v / len) : Eigen::Vector3d::Zero();
  }
  return n;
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
  const bool normal_step = o.variant == SmoothingVariant::Robust;
  const auto nv = mesh.V.rows();
  std::vector<char> fixed(nv, 0);
  if (o.fix_boundary)
    for (int32_t e = 0; e < adjacency.num_edges(); ++e)
      if (adjacency.edge_face_count[e] == 1)
        fixed[adjacency.edge_vertices[e][0]] = fixed[adjacency.edge_vertices[e][1]] = 1;
  std::vector<std::array<int32_t, 3>> fedges;
  if (curve) fedges = face_edges(mesh.F, adjacency);

  Positions current = mesh.V, next(nv, 3);
  std::vector<Eigen::Vector3d> normals;
  for (int pass = 0; pass < 2 * o.iterations; ++pass) {
    const double gamma = pass % 2 == 0 ? o.lambda : o.mu;
    if (normal_step) normals = unit_vertex_normals(current, mesh.F);
    detail::parallel_for(
        nv, [&] { return Scratch(adjacency, curve); },
        [&](int64_t i, Scratch& s) {
          const auto v = static_cast<int32_t>(i);
          const Eigen::Vector3d p = row(current, v);
          const Window& w = s.builder.build(current, v, eps);
          const auto& eps_list = w.edge_points;
          Eigen::Vector3d step = Eigen::Vector3d::Zero();
          if (!eps_list.empty() && !fixed[v]) {
            auto point = [&](const EdgePoint& e) {
              return Eigen::Vector3d(row(current, e.inside) +
                                     e.t * (row(current, e.outside) - row(current, e.inside)));
            };
            double total = 0;
            if (curve) {
              // Weight each edge point by half the length of the two curve segments through
              // it: within a face the sphere enters through one crossing edge and leaves
              // through the other.
              if (++s.current == 0) {
                std::fill(s.stamp.begin(), s.stamp.end(), 0);
                s.current = 1;
              }
              for (size_t k = 0; k < eps_list.size(); ++k) {
                s.stamp[eps_list[k].edge] = s.current;
                s.point_of_edge[eps_list[k].edge] = static_cast<int32_t>(k);
              }
              s.weight.assign(eps_list.size(), 0.0);
              for (size_t k = 0; k < eps_list.size(); ++k) {
                const EdgePoint& e = eps_list[k];
                const Eigen::Vector3d x = point(e);
                for (const int32_t f : adjacency.edge_faces[e.edge]) {
                  if (f < 0) continue;
                  for (const int32_t other : fedges[f]) {
                    if (other == e.edge || other < 0 || s.stamp[other] != s.current) continue;
                    const double len = (point(eps_list[s.point_of_edge[other]]) - x).norm();
                    s.weight[k] += 0.5 * len;
                  }
                }
              }
              for (size_t k = 0; k < eps_list.size(); ++k) {
                step += s.weight[k] * (point(eps_list[k]) - p);
                total += s.weight[k];
              }
            }
            if (!(total > 0)) {  // the plain mean of eqs. 4-5 (and fallback)
              step.setZero();
              for (const EdgePoint& e : eps_list) step += point(e) - p;
              total = static_cast<double>(eps_list.size());
            }
            step /= total;
            if (normal_step) step = normals[v].dot(step) * normals[v];
          }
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
