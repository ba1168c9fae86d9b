#pragma once
/// \file segmentation.h
/// \brief Variational shape approximation (Cohen-Steiner et al. 2004) driven by roughness
/// (Lavoue 2009 section 5.2): scalar proxies, connected regions, a cap on region size.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "asperity/core/fields.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"

namespace asperity {

struct SegmentationOptions {
  /// Number of VSA proxies K (seeds). Default 15 (the MEPP dialog); range [1, #F].
  int regions = 15;
  /// Lloyd iterations (flooding + fitting). Default 20 (MEPP); range [0, 1000].
  int iterations = 20;
  /// Largest number of vertices a region may hold; larger VSA regions are split. It bounds
  /// the cost of the watermark's dense eigen-decompositions (O(n^3) time, O(n^2) memory per
  /// region). Default 300 (a 50K-vertex mesh then embeds in under 2 s on two cores); range [100,
  /// 100000].
  int max_region_vertices = 300;
};

struct Segmentation {
  std::vector<int32_t> face_region;  ///< #F region ids in [0, regions)
  std::vector<int32_t>
      vertex_region;  ///< #V: majority of incident faces, ties smallest; -1 if unused
  Eigen::VectorXd region_roughness;      ///< R_j: area-weighted mean face roughness, 1/L
  std::vector<int32_t> region_vertices;  ///< vertices labelled j, per region
  int32_t vsa_regions = 0;  ///< regions before the size cap (K plus unreached components)
  int32_t regions() const { return static_cast<int32_t>(region_roughness.size()); }
};

/// Segments the mesh into connected regions of similar roughness.
///
/// Face roughness R(f) = mean of its three vertex values; proxy of region k = area-weighted
/// mean r_k; error E(f, k) = A(f) (R(f) - r_k)^2. Seeds are faces i floor(F/K), i < K. Flooding
/// pops a priority queue keyed by (error, face, region), so ties are broken by index and the
/// result is deterministic; regions grow only through shared edges and are therefore connected
/// (faces of components holding no seed start new regions). Fitting recomputes r_k and reseeds
/// at the face of least error. After the iterations, each region with more than
/// `max_region_vertices` distinct vertices is cut at the median face centroid along the longest
/// side of its bounding box, and each half split into its connected components; this repeats
/// until every region is under the cap (a median cut halves the faces, so it terminates).
/// \pre require_valid(mesh). \throws InvalidInput for invalid options or a roughness array
/// whose size is not #V.
Segmentation segment_by_roughness(const TriMesh& mesh, std::span<const double> roughness,
                                  const SegmentationOptions& options = {});
/// The same from a prepared mesh's adjacency (input_order_adjacency): none built again.
Segmentation segment_by_roughness(const PreparedMesh& p, std::span<const double> roughness,
                                  const SegmentationOptions& options = {});

/// The field table of SegmentationOptions (core/fields.h).
std::span<const Field<SegmentationOptions>> option_fields(std::type_identity<SegmentationOptions>);

}  // namespace asperity
