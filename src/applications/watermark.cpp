#include "asperity/applications/watermark.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "core/parallel.h"
#include "core/random.h"

namespace asperity {
namespace {

// PN chips p_i in {-1, +1} of region j: seed = key XOR j (spec 12.2).
Eigen::VectorXd pn_sequence(uint64_t key, int32_t region, int64_t length) {
  detail::SplitMix64 g{key ^ static_cast<uint64_t>(region)};
  Eigen::VectorXd p(length);
  for (int64_t i = 0; i < length; ++i) p[i] = (g.next() >> 63) ? 1.0 : -1.0;
  return p;
}

// Chip i of a region with chip rate c carries bit floor(i / c) as b = +-1.
Eigen::VectorXd spread_bits(Mark bits, int32_t c) {
  Eigen::VectorXd s(static_cast<Eigen::Index>(kMarkBits) * c);
  for (int k = 0; k < kMarkBits; ++k)
    s.segment(static_cast<Eigen::Index>(k) * c, c).setConstant(((bits >> k) & 1) ? 1.0 : -1.0);
  return s;
}

// One region per task (chunk 1): the regions' costs differ by orders of magnitude. Each task
// writes only its own slots, so results do not depend on the thread count.
template <class Body>
void for_each_region(int64_t n, Body&& body) {
  struct None {};
  detail::parallel_for(
      n, [] { return None{}; }, [&](int64_t j, None&) { body(j); }, 1);
}

}  // namespace

Mark mark_from_key(uint64_t key) {
  detail::SplitMix64 g{key ^ 0x6d61726b5f626974ULL};  // a different stream from the PN chips
  return g.next();
}

std::string mark_hex(Mark mark) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(mark));
  return buf;
}

SpectralBasis::SpectralBasis(const TriMesh& mesh, const Segmentation& seg,
                             const MeshReport* given_report)
    : SpectralBasis(mesh, seg, given_report, nullptr) {}

SpectralBasis::SpectralBasis(const PreparedMesh& p, const Segmentation& seg)
    : SpectralBasis(p.mesh, seg, &p.report, &p) {}

SpectralBasis::SpectralBasis(const TriMesh& mesh, const Segmentation& seg,
                             const MeshReport* given_report, const PreparedMesh* prepared)
    : num_vertices_(mesh.V.rows()), faces_(mesh.F) {
  const auto nv = mesh.V.rows();
  if (static_cast<Eigen::Index>(seg.vertex_region.size()) != nv)
    throw InvalidInput("SpectralBasis: segmentation has " +
                       std::to_string(seg.vertex_region.size()) + " vertex labels, mesh has " +
                       std::to_string(nv) + " vertices");
  require_manifold(given_report ? *given_report : analyze(mesh), "SpectralBasis",
                   "the spectral watermark needs a manifold");
  const int32_t nr = seg.regions();
  vertices_.assign(static_cast<size_t>(nr), {});
  for (Eigen::Index v = 0; v < nv; ++v) {
    const int32_t j = seg.vertex_region[static_cast<size_t>(v)];
    if (j < -1 || j >= nr) throw InvalidInput("SpectralBasis: vertex label out of range");
    if (j >= 0) vertices_[static_cast<size_t>(j)].push_back(static_cast<int32_t>(v));
  }
  const Adjacency adj = prepared ? input_order_adjacency(*prepared) : build_adjacency(mesh);
  eigenvectors_.assign(static_cast<size_t>(nr), {});
  for_each_region(nr, [&](int64_t jj) {
    const auto j = static_cast<size_t>(jj);
    const auto& verts = vertices_[j];
    const auto n = static_cast<Eigen::Index>(verts.size());
    if (n == 0) return;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index a = 0; a < n; ++a)
      for (const int32_t w : adj.neighbors_of(verts[static_cast<size_t>(a)])) {
        const auto it = std::lower_bound(verts.begin(), verts.end(), w);
        if (it == verts.end() || *it != w) continue;  // edge leaving the region
        const auto b = static_cast<Eigen::Index>(it - verts.begin());
        K(a, b) = -1.0;
        K(a, a) += 1.0;
      }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(K, Eigen::ComputeEigenvectors);
    eigenvectors_[j] = solver.eigenvectors();
  });
}

int32_t SpectralBasis::chip_rate(int32_t j) const {
  const auto n = static_cast<int32_t>(vertices_[static_cast<size_t>(j)].size());
  return n > kMarkBits ? (n - 1) / kMarkBits : 0;
}

void SpectralBasis::require_same_connectivity(const TriMesh& mesh) const {
  if (mesh.V.rows() != num_vertices_ || mesh.F.rows() != faces_.rows() || mesh.F != faces_)
    throw InvalidInput("watermark: the suspect's connectivity differs from the original (" +
                       std::to_string(mesh.V.rows()) + " vertices, " +
                       std::to_string(mesh.F.rows()) + " faces vs " +
                       std::to_string(num_vertices_) + ", " + std::to_string(faces_.rows()) +
                       "); extraction is non-blind and needs the same vertices and faces");
}

Eigen::VectorXd region_strengths(const Segmentation& seg, const Eigen::VectorXd& roughness,
                                 const WatermarkOptions& o) {
  check_fields(o, "region_strengths");  // the range of the field table
  if (static_cast<size_t>(roughness.size()) != seg.vertex_region.size())
    throw InvalidInput("region_strengths: need one roughness value per vertex");
  Eigen::VectorXd a = Eigen::VectorXd::Constant(seg.regions(), o.strength);
  if (!o.adaptive || roughness.size() == 0) return a;
  const double r_min = roughness.minCoeff(), r_mean = roughness.mean();
  if (!(r_mean > r_min)) return a;  // flat roughness: eq. 13 is 0/0, keep the uniform mark
  for (int32_t j = 0; j < seg.regions(); ++j)
    a[j] = o.strength * (seg.region_roughness[j] - r_min) / (r_mean - r_min);
  return a;
}

Positions embed_watermark(const TriMesh& mesh, const SpectralBasis& basis, Mark bits,
                          const Eigen::VectorXd& strengths, uint64_t key) {
  basis.require_same_connectivity(mesh);
  if (strengths.size() != basis.regions())
    throw InvalidInput("embed_watermark: need one strength per region (" +
                       std::to_string(basis.regions()) + ")");
  const double L = bounding_box(mesh).max_side();
  Positions out = mesh.V;
  // Regions own disjoint vertex sets, so each task writes only its own rows.
  for_each_region(basis.regions(), [&](int64_t jj) {
    const auto j = static_cast<int32_t>(jj);
    const int32_t c = basis.chip_rate(j);
    if (c == 0 || strengths[j] == 0) return;
    const Eigen::Index m = static_cast<Eigen::Index>(kMarkBits) * c;
    const Eigen::VectorXd chips = spread_bits(bits, c).cwiseProduct(pn_sequence(key, j, m));
    // x-hat = x + alpha_j sum_i b p_i e_{1+i}; the same offset on y and z (eq. 12).
    const Eigen::VectorXd w = (L * strengths[j]) * (basis.eigenvectors(j).middleCols(1, m) * chips);
    const auto& verts = basis.vertices(j);
    for (size_t a = 0; a < verts.size(); ++a)
      out.row(verts[a]).array() += w[static_cast<Eigen::Index>(a)];
  });
  return out;
}

Extraction extract_watermark(const TriMesh& original, const TriMesh& suspect,
                             const SpectralBasis& basis, uint64_t key) {
  basis.require_same_connectivity(original);
  basis.require_same_connectivity(suspect);
  const double L = bounding_box(original).max_side();
  std::vector<std::array<double, kMarkBits>> per_region(static_cast<size_t>(basis.regions()));
  for_each_region(basis.regions(), [&](int64_t jj) {
    const auto j = static_cast<int32_t>(jj);
    auto& q = per_region[static_cast<size_t>(j)];
    q.fill(0);
    const int32_t c = basis.chip_rate(j);
    if (c == 0) return;
    const auto& verts = basis.vertices(j);
    Eigen::VectorXd diff(static_cast<Eigen::Index>(verts.size()));
    for (size_t a = 0; a < verts.size(); ++a)
      diff[static_cast<Eigen::Index>(a)] =
          (suspect.V.row(verts[a]) - original.V.row(verts[a])).sum() / L;
    const Eigen::Index m = static_cast<Eigen::Index>(kMarkBits) * c;
    const Eigen::VectorXd d = basis.eigenvectors(j).middleCols(1, m).transpose() * diff;
    const Eigen::VectorXd pd = d.cwiseProduct(pn_sequence(key, j, m));
    for (int k = 0; k < kMarkBits; ++k)
      q[static_cast<size_t>(k)] = pd.segment(static_cast<Eigen::Index>(k) * c, c).sum();
  });
  Extraction e;
  for (const auto& q : per_region)  // reduced in region order: thread-count independent
    for (int k = 0; k < kMarkBits; ++k) e.q[static_cast<size_t>(k)] += q[static_cast<size_t>(k)];
  for (int k = 0; k < kMarkBits; ++k)
    if (e.q[static_cast<size_t>(k)] > 0) e.bits |= Mark{1} << k;
  return e;
}

double mark_correlation(Mark a, Mark b) {
  const double n = kMarkBits;
  const double na = std::popcount(a), nb = std::popcount(b), nab = std::popcount(a & b);
  // For 0/1 strings: cov = nab/n - (na/n)(nb/n), var = p (1 - p).
  const double cov = nab / n - (na / n) * (nb / n);
  const double va = (na / n) * (1 - na / n), vb = (nb / n) * (1 - nb / n);
  if (va <= 0 || vb <= 0) return 0;
  return 100.0 * cov / std::sqrt(va * vb);
}

double bit_error_rate(Mark a, Mark b) {
  return static_cast<double>(std::popcount(a ^ b)) / kMarkBits;
}

namespace {
// The roughness, its segmentation and their basis, timed: of a TriMesh or a PreparedMesh
// (whose overloads reuse its box, adjacency and report).
template <class Mesh, class MakeBasis>
WatermarkAnalysis analysis_of(const Mesh& mesh, const RoughnessOptions& roughness,
                              const SegmentationOptions& segmentation, MakeBasis make_basis) {
  using Clock = std::chrono::steady_clock;
  WatermarkAnalysis a;
  auto t = Clock::now();
  a.roughness = compute_roughness(mesh, roughness);
  a.seconds_roughness = seconds_since(t);
  t = Clock::now();
  const Eigen::VectorXd& r = a.roughness.roughness;
  a.segmentation = segment_by_roughness(mesh, span_of(r), segmentation);
  a.seconds_segmentation = seconds_since(t);
  t = Clock::now();
  a.basis = make_basis(a.segmentation);
  a.seconds_basis = seconds_since(t);
  return a;
}
}  // namespace

WatermarkAnalysis analyse_for_watermark(const TriMesh& mesh, const RoughnessOptions& roughness,
                                        const SegmentationOptions& segmentation) {
  return analysis_of(mesh, roughness, segmentation, [&](const Segmentation& seg) {
    return std::make_unique<SpectralBasis>(mesh, seg);
  });
}

WatermarkAnalysis analyse_for_watermark(const PreparedMesh& mesh, const RoughnessOptions& roughness,
                                        const SegmentationOptions& segmentation) {
  return analysis_of(mesh, roughness, segmentation, [&](const Segmentation& seg) {
    return std::make_unique<SpectralBasis>(mesh, seg);
  });
}

}  // namespace asperity
