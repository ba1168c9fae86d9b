#pragma once
/// \file watermark.h
/// \brief Ohbuchi's spectral mesh watermark (GI 2001) per roughness region, with the uniform
/// or the roughness-adaptive strength of Lavoue 2009 (eq. 12-13), and its non-blind extraction.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "asperity/applications/segmentation.h"
#include "asperity/core/fields.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/roughness/roughness.h"

namespace asperity {

/// The 64-bit mark, bit k = (bits >> k) & 1.
using Mark = uint64_t;
inline constexpr int kMarkBits = 64;

/// A reproducible mark drawn from a key (used when the user gives no bits).
Mark mark_from_key(uint64_t key);
/// The mark as 16 lowercase hex digits (bit k of the mark = bit k of the number).
std::string mark_hex(Mark mark);

/// Per-region Kirchhoff Laplacians K = D - A and their eigenvectors (ascending eigenvalues),
/// computed once from the original mesh and used by both embedding and extraction.
class SpectralBasis {
 public:
  /// Builds one dense eigen-decomposition per region (in parallel over regions). `report`,
  /// when given, is analyze(mesh) (a caller that has it saves the analysis; it is trusted).
  /// \throws InvalidInput for a non-manifold mesh or labels whose size is not #V.
  SpectralBasis(const TriMesh& mesh, const Segmentation& segmentation,
                const MeshReport* report = nullptr);
  /// The same basis from a mesh prepared once: its report, and its adjacency renumbered back
  /// to the input order (input_order_adjacency) instead of a second one.
  SpectralBasis(const PreparedMesh& mesh, const Segmentation& segmentation);

  int32_t regions() const { return static_cast<int32_t>(vertices_.size()); }
  /// Vertex indices of region j, ascending.
  const std::vector<int32_t>& vertices(int32_t j) const { return vertices_[j]; }
  /// Column i = eigenvector i of region j (n_j by n_j, orthonormal).
  const Eigen::MatrixXd& eigenvectors(int32_t j) const { return eigenvectors_[j]; }
  /// Chips per bit in region j: floor((n_j - 1) / 64), 0 for regions of 64 vertices or fewer.
  int32_t chip_rate(int32_t j) const;
  /// \throws InvalidInput unless `mesh` has the basis' vertex count and the same faces.
  void require_same_connectivity(const TriMesh& mesh) const;

 private:
  // `prepared`, when given, is `mesh` prepared: its adjacency is taken from it.
  SpectralBasis(const TriMesh& mesh, const Segmentation& segmentation, const MeshReport* report,
                const PreparedMesh* prepared);
  int64_t num_vertices_ = 0;
  Triangles faces_;
  std::vector<std::vector<int32_t>> vertices_;
  std::vector<Eigen::MatrixXd> eigenvectors_;
};

/// What embedding and extraction share for one original mesh: its roughness map, the
/// segmentation of that map into regions and the regions' spectral basis, with the seconds
/// of each step (`asperity watermark`, the watermark experiment).
struct WatermarkAnalysis {
  Roughness roughness;
  Segmentation segmentation;
  std::unique_ptr<SpectralBasis> basis;  ///< of `segmentation`; never null on return
  double seconds_roughness = 0, seconds_segmentation = 0, seconds_basis = 0;
};

/// compute_roughness(mesh, roughness), segment_by_roughness on its map, and the
/// SpectralBasis of the regions.
/// \throws InvalidInput as those three (a non-manifold mesh, invalid options).
WatermarkAnalysis analyse_for_watermark(const TriMesh& mesh, const RoughnessOptions& roughness = {},
                                        const SegmentationOptions& segmentation = {});
/// The same analysis of a mesh prepared once (compute_roughness, segment_by_roughness and
/// SpectralBasis of the PreparedMesh): no second box, adjacency or report of it.
WatermarkAnalysis analyse_for_watermark(const PreparedMesh& mesh,
                                        const RoughnessOptions& roughness = {},
                                        const SegmentationOptions& segmentation = {});

struct WatermarkOptions {
  /// Global strength alpha in units of L (coefficient offset per chip and axis on the mesh
  /// scaled to L = 1). Default 0.001 (the paper's Ohbuchi setting); range [0, 1].
  double strength = 0.001;
  /// Roughness-adaptive strengths alpha_j = alpha (R_j - R_min) / (R_mean - R_min) (eq. 13)
  /// instead of alpha_j = alpha. Default false.
  bool adaptive = false;
  /// Key seeding the pseudo-noise sequences (region j uses key XOR j). Default 1.
  uint64_t key = 1;
};

/// Per-region strengths: uniform, or eq. 13 with R_min and R_mean the minimum and mean of
/// the per-vertex roughness (R_mean = R_min gives alpha_j = alpha). Units of L.
/// \throws InvalidInput for sizes that do not match.
Eigen::VectorXd region_strengths(const Segmentation& segmentation,
                                 const Eigen::VectorXd& vertex_roughness,
                                 const WatermarkOptions& options);

/// Embeds the 64 bits in every region: r_{1+i} += b_k p_i alpha_j on the x, y and z spectra,
/// bit k = floor(i / c_j). `strengths` (one per region, units of L) usually come from
/// region_strengths. Returns the watermarked positions (same connectivity).
/// \throws InvalidInput for a mesh not matching the basis or a wrong strengths size.
Positions embed_watermark(const TriMesh& mesh, const SpectralBasis& basis, Mark bits,
                          const Eigen::VectorXd& strengths, uint64_t key);

struct Extraction {
  Mark bits = 0;                      ///< extracted mark
  std::array<double, kMarkBits> q{};  ///< correlator output per bit (units of L)
};

/// Non-blind extraction: d_i = sum over axes of the spectral coefficient differences (suspect
/// minus original, in L-units of the original), q_k = sum_j sum_{i: bit k} p_i d_{1+i}, bit
/// k = q_k > 0.
/// \throws InvalidInput when the suspect's connectivity differs from the basis.
Extraction extract_watermark(const TriMesh& original, const TriMesh& suspect,
                             const SpectralBasis& basis, uint64_t key);

/// Pearson correlation of two bit strings times 100 (0 when either has zero variance).
double mark_correlation(Mark a, Mark b);
/// Fraction of differing bits in [0, 1].
double bit_error_rate(Mark a, Mark b);

/// A key as the CLI takes it: decimal digits of an unsigned 64-bit integer. \throws InvalidInput.
uint64_t parse_key(const std::string& text);
/// A mark as mark_hex prints it: 1 to 16 hex digits, "0x" allowed. \throws InvalidInput.
Mark parse_mark(const std::string& text);

/// The field table of WatermarkOptions (core/fields.h; the key, a 64-bit integer, is parsed
/// by parse_key).
std::span<const Field<WatermarkOptions>> option_fields(std::type_identity<WatermarkOptions>);

}  // namespace asperity
