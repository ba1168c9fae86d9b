#include "asperity/core/toolkit.h"

#include <atomic>
#include <cmath>

#include "core/huge_pages.h"
#include "core/parallel.h"

namespace asperity {

Positions unit_box_positions(const Positions& V, const BoundingBox& box,
                             std::span<const int32_t> order) {
  const double L = box.max_side();
  const Eigen::RowVector3d centre = box.center().transpose();
  Positions unit(V.rows(), 3);
  detail::advise_huge_pages(unit.data(), static_cast<size_t>(unit.size()) * sizeof(double));
  // Each row on its own: on the process's threads.
  detail::parallel_for(detail::Threads{}, V.rows(), [&](int64_t i) {
    const Eigen::Index from = order.empty() ? i : order[static_cast<size_t>(i)];
    unit.row(i) = (V.row(from) - centre) / L;
  });
  return unit;
}

TriMesh unit_box_mesh(const TriMesh& mesh) {
  return {unit_box_positions(mesh.V, bounding_box(mesh)), mesh.F};
}

double mean_edge_length(const Positions& V, const Adjacency& adjacency) {
  if (adjacency.num_edges() == 0) return 0.0;
  double sum = 0;
  for (const auto& [a, b] : adjacency.edge_vertices) sum += (V.row(a) - V.row(b)).norm();
  return sum / adjacency.num_edges();
}

double mean_face_side_length(const TriMesh& m) {
  double sum = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
  return m.F.rows() ? sum / static_cast<double>(3 * m.F.rows()) : 0.0;
}

std::vector<uint8_t> index_mask(std::span<const int32_t> indices, size_t n) {
  std::vector<uint8_t> mask(n, 0);
  // On the threads: every writer of a slot stores the same 1.
  detail::parallel_for(detail::Threads{}, static_cast<int64_t>(indices.size()), [&](int64_t k) {
    const int32_t i = indices[static_cast<size_t>(k)];
    if (i >= 0 && static_cast<size_t>(i) < n)
      std::atomic_ref<uint8_t>(mask[static_cast<size_t>(i)]).store(1, std::memory_order_relaxed);
  });
  return mask;
}

double rms_displacement(const Positions& a, const Positions& b) {
  const double plain = std::sqrt((b - a).squaredNorm() / static_cast<double>(a.rows()));
  if (std::isfinite(plain) && plain > 1e-140) return plain;
  // Squares beyond the double range (coordinates near 1e300 or 1e-300): divide by the
  // largest displacement first.
  const double m = (b - a).cwiseAbs().maxCoeff();
  if (!(m > 0) || !std::isfinite(m)) return plain;
  return m * std::sqrt(((b - a) / m).squaredNorm() / static_cast<double>(a.rows()));
}

std::vector<uint8_t> referenced_mask(const TriMesh& mesh) {
  return index_mask({mesh.F.data(), static_cast<size_t>(mesh.F.size())},
                    static_cast<size_t>(mesh.V.rows()));
}

TriMesh compact(const TriMesh& mesh) {
  const std::vector<uint8_t> used = referenced_mask(mesh);
  std::vector<int32_t> remap(used.size(), -1);
  int32_t n = 0;
  for (size_t v = 0; v < used.size(); ++v)
    if (used[v]) remap[v] = n++;
  TriMesh out;
  out.V.resize(n, 3);
  for (size_t v = 0; v < remap.size(); ++v)
    if (remap[v] >= 0) out.V.row(remap[v]) = mesh.V.row(static_cast<Eigen::Index>(v));
  out.F.resize(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out.F(f, k) = remap[static_cast<size_t>(mesh.F(f, k))];
  return out;
}

void umbrella_step(const Adjacency& adj, const Positions& from, Positions& to, double gamma) {
  detail::parallel_for(from.rows(), [&](int64_t i) {
    const auto v = static_cast<int32_t>(i);
    const auto nb = adj.neighbors_of(v);
    if (nb.empty()) {
      to.row(v) = from.row(v);
      return;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int32_t n : nb) mean += from.row(n).transpose();
    mean /= static_cast<double>(nb.size());
    const Eigen::Vector3d p = from.row(v).transpose();
    to.row(v) = (p + gamma * (mean - p)).transpose();
  });
}

}  // namespace asperity
