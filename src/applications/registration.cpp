#include "asperity/applications/registration.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <string>

#include "asperity/core/errors.h"

namespace asperity {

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
