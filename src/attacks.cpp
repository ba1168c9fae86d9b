#include "asperity/attacks.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "asperity/adjacency.h"
#include "asperity/errors.h"
#include "detail/parallel.h"
#include "detail/random.h"

namespace asperity {

Positions attack_noise(const TriMesh& mesh, double amplitude, uint64_t seed) {
  if (!(amplitude >= 0 && std::isfinite(amplitude)))
    throw InvalidInput("attack_noise: amplitude must be finite and >= 0");
  const double a = amplitude * bounding_box(mesh).max_side();
  detail::SplitMix64 g{seed};
  Positions out = mesh.V;
  // Sequential on purpose: one stream, so the noise does not depend on the thread count.
  for (Eigen::Index v = 0; v < out.rows(); ++v)
    for (int c = 0; c < 3; ++c) out(v, c) += a * g.symmetric();
  return out;
}

Positions attack_scale_nonuniform(const TriMesh& mesh, double s_max, uint64_t seed) {
  if (!(s_max >= 0 && s_max < 1))
    throw InvalidInput("attack_scale_nonuniform: S must be in [0, 1)");
  detail::SplitMix64 g{seed};
  Eigen::RowVector3d f;
  for (int c = 0; c < 3; ++c) f[c] = 1 + s_max * g.symmetric();
  const Eigen::RowVector3d centre = bounding_box(mesh).center().transpose();
  Positions out = mesh.V;
  for (Eigen::Index v = 0; v < out.rows(); ++v)
    out.row(v) = (mesh.V.row(v) - centre).cwiseProduct(f) + centre;
  return out;
}

Positions attack_smooth(const TriMesh& mesh, int steps, double gamma) {
  if (steps < 0) throw InvalidInput("attack_smooth: steps must be >= 0");
  if (!(gamma > 0 && gamma <= 1)) throw InvalidInput("attack_smooth: gamma must be in (0, 1]");
  const Adjacency adj = build_adjacency(mesh);
  Positions cur = mesh.V, next = mesh.V;
  for (int s = 0; s < steps; ++s) {
    detail::parallel_for(cur.rows(), [&](int64_t vv) {
      const auto v = static_cast<int32_t>(vv);
      const auto ns = adj.neighbors_of(v);
      if (ns.empty()) {
        next.row(v) = cur.row(v);
        return;
      }
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (const int32_t w : ns) mean += cur.row(w);
      mean /= static_cast<double>(ns.size());
      next.row(v) = cur.row(v) + gamma * (mean - cur.row(v));
    });
    std::swap(cur, next);
  }
  return cur;
}

Positions attack_quantize(const TriMesh& mesh, int bits) {
  if (bits < 1 || bits > 30) throw InvalidInput("attack_quantize: bits must be in [1, 30]");
  const BoundingBox box = bounding_box(mesh);
  const double cells = std::ldexp(1.0, bits), step = box.max_side() / cells;
  Positions out = mesh.V;
  for (Eigen::Index v = 0; v < out.rows(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double q =
          std::clamp(std::ceil((mesh.V(v, c) - box.min[c]) / step) - 1.0, 0.0, cells - 1.0);
      out(v, c) = box.min[c] + (q + 0.5) * step;
    }
  return out;
}

Positions attack_similarity(const TriMesh& mesh, uint64_t seed) {
  detail::SplitMix64 g{seed};
  // Uniform rotation: a unit quaternion from a rejection-sampled point of the 4-ball.
  Eigen::Quaterniond q;
  for (;;) {
    q.coeffs() << g.symmetric(), g.symmetric(), g.symmetric(), g.symmetric();
    const double n2 = q.coeffs().squaredNorm();
    if (n2 > 1e-6 && n2 <= 1) break;
  }
  q.normalize();
  const double L = bounding_box(mesh).max_side();
  const double s = std::exp2(g.symmetric());
  Eigen::RowVector3d t;
  for (int c = 0; c < 3; ++c) t[c] = L * g.symmetric();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  Positions out(mesh.V.rows(), 3);
  for (Eigen::Index v = 0; v < out.rows(); ++v)
    out.row(v) = s * (mesh.V.row(v) * R.transpose()) + t;
  return out;
}

Positions register_similarity(const TriMesh& original, const TriMesh& suspect) {
  const auto n = original.V.rows();
  if (suspect.V.rows() != n || n == 0)
    throw InvalidInput("register_similarity: the meshes need the same, non-zero vertex count");
  const Eigen::RowVector3d mx = original.V.colwise().mean(), my = suspect.V.colwise().mean();
  const Eigen::MatrixXd X = original.V.rowwise() - mx, Y = suspect.V.rowwise() - my;
  const double var_y = Y.squaredNorm() / static_cast<double>(n);
  if (!(var_y > 0)) throw InvalidInput("register_similarity: the suspect is a single point");
  // Umeyama: Sigma = X^T Y / n = U D V^T; R = U S V^T with S = diag(1, 1, det(U V^T)) to
  // exclude reflections; s = tr(D S) / var_y; t = mx - s R my.
  const Eigen::Matrix3d sigma = X.transpose() * Y / static_cast<double>(n);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d S = Eigen::Vector3d::Ones();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S[2] = -1;
  const Eigen::Matrix3d R = svd.matrixU() * S.asDiagonal() * svd.matrixV().transpose();
  const double s = svd.singularValues().dot(S) / var_y;
  Positions out(n, 3);
  for (Eigen::Index v = 0; v < n; ++v) out.row(v) = s * (Y.row(v) * R.transpose()) + mx;
  return out;
}

}  // namespace asperity
