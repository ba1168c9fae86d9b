#include "asperity/applications/attacks.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "core/random.h"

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
    umbrella_step(adj, cur, next, gamma);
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

}  // namespace asperity
