// The curvature tensor as the author's MEPP / MEPP2 code integrates it (mepp_curvature.h).
#include "metrics/mepp_curvature.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "asperity/core/toolkit.h"
#include "asperity/core/visit_stamp.h"
#include "core/parallel.h"

namespace asperity {
namespace detail {
namespace {

using Vec = Eigen::Vector3d;

// Clips v (starting at p) to the sphere (o, r), the curvature walk's version (MEPP2
// ClippingAndIntersection): a vector shorter than machine epsilon squared counts as inside,
// a negative root is not guarded. Returns true when v was cut (or the root is missing).
bool clip_curvature(const Vec& o, double r, const Vec& p, Vec& v) {
  const MeppRoot root = mepp_sphere_root(o, r, p, v);
  if (std::abs(root.a) < std::numeric_limits<double>::epsilon()) return false;
  if (root.delta < 0.) return true;
  if (root.t >= 1.) return false;
  v = v * root.t;
  return true;
}

// The face on the left of the directed edge from -> to (the half-edge's own face in MEPP),
// first, then the other one: this orientation makes the sign of beta consistent over the
// walk. Inconsistently oriented pairs keep the stored order.
std::array<int32_t, 2> faces_left_right(const TriMesh& m, const std::array<int32_t, 2>& f,
                                        int32_t from, int32_t to) {
  for (int k = 0; k < 3; ++k)
    if (m.F(f[0], k) == from && m.F(f[0], (k + 1) % 3) == to) return f;
  for (int k = 0; k < 3; ++k)
    if (m.F(f[1], k) == from && m.F(f[1], (k + 1) % 3) == to) return {f[1], f[0]};
  return f;
}

// Per-thread scratch of the walks: the visited vertices and the depth-first stack.
struct Walk {
  VisitStamp seen;
  std::vector<int32_t> stack;
  explicit Walk(Eigen::Index n) : seen(static_cast<size_t>(n)) {}
};

// Eigenvalues as MEPP2 gets them: the diagonal when the matrix is already diagonal, else
// Eigen's general (non-symmetric) solver, real parts; then sorted by decreasing |lambda|
// with an insertion that keeps earlier indices first among equal magnitudes.
bool sorted_eigenvalues(const Eigen::Matrix3d& T, Eigen::Vector3d& out) {
  Eigen::Vector3d ev;
  if (T(0, 1) == 0 && T(0, 2) == 0 && T(1, 0) == 0 && T(1, 2) == 0 && T(2, 1) == 0 &&
      T(2, 0) == 0) {
    ev = T.diagonal();
  } else {
    const Eigen::EigenSolver<Eigen::Matrix3d> solver(T, true);
    if (solver.info() != Eigen::Success) return false;
    ev = solver.eigenvalues().real();
  }
  std::vector<int> order{0};
  for (int i = 1; i < 3; ++i) {
    auto it = order.begin();
    while (it != order.end() && !(std::abs(ev[*it]) < std::abs(ev[i]))) ++it;
    order.insert(it, i);
  }
  for (int i = 0; i < 3; ++i) out[i] = ev[order[i]];
  return true;
}

}  // namespace

Positions mepp_face_normals(const TriMesh& m) {
  Positions N(m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec p = position(m.V, m.F(f, 0)), q = position(m.V, m.F(f, 1)),
              r = position(m.V, m.F(f, 2));
    const Vec n = (q - p).cross(r - q);
    const double len = n.norm();
    const Vec unit = len > 0 ? Vec(n / len) : Vec(Vec::Zero());
    N.row(f) = unit.transpose();
  }
  return N;
}

MeppCurvature mepp_curvature(const TriMesh& m, const Adjacency& adj, const Positions& normals,
                             double rho) {
  const Eigen::Index n = m.V.rows();
  MeppCurvature out{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  const double area = std::numbers::pi * rho * rho;
  parallel_for(
      n, [&] { return Walk(n); },
      [&](int64_t vi, Walk& walk) {
        const auto v = static_cast<int32_t>(vi);
        const Vec o = position(m.V, v);
        Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
        walk.seen.begin();
        walk.stack.clear();
        walk.seen.mark(v);
        walk.stack.push_back(v);
        while (!walk.stack.empty()) {
          const int32_t P = walk.stack.back();
          walk.stack.pop_back();
          const Vec p = position(m.V, P);
          const auto nb = adj.neighbors_of(P);
          const auto ed = adj.edges_of(P);
          for (size_t k = 0; k < nb.size(); ++k) {
            const int32_t w = nb[k];
            Vec vec = position(m.V, w) - p;
            // Only edges leaving the centre's 1-ring outwards (the MEPP "away" test).
            if (!(P == v || vec.dot(p - o) > 0.0)) continue;
            const bool cut = clip_curvature(o, rho, p, vec);
            const int32_t e = ed[k];
            if (adj.edge_face_count[e] == 2) {
              const double len = std::sqrt(vec.dot(vec));
              if (len > 0) {
                // The half-edge w -> P carries face(h); its twin the other face.
                const auto f = faces_left_right(m, adj.edge_faces[e], w, P);
                const Vec n1 = normals.row(f[0]).transpose(), n2 = normals.row(f[1]).transpose();
                const double sine = n1.cross(n2).dot(vec) / len;
                const double beta = std::asin(std::clamp(sine, -1.0, 1.0));
                T += (beta / len) * (vec * vec.transpose());
              }
            }
            if (!cut && walk.seen.visit(w)) walk.stack.push_back(w);
          }
        }
        T /= area;
        Eigen::Vector3d ev;
        if (!sorted_eigenvalues(T, ev)) return;  // solver failure: zero, as MEPP2
        if (ev[0] > 0) {
          out.k_max[v] = ev[0];
          out.k_min[v] = ev[1];
        } else {
          out.k_max[v] = -ev[0];
          out.k_min[v] = -ev[1];
        }
      },
      64);
  return out;
}

}  // namespace detail

}  // namespace asperity
