#pragma once
// compute_curvature with the grouping of its shared windows given (roughness.cpp).

#include <cstdint>
#include <span>

#include "asperity/roughness/curvature.h"
#include "roughness/shared_window.h"

namespace asperity::detail {

/// compute_curvature, with the windows of order[64 g], ..., order[64 g + 63] sharing one
/// traversal (SharedWindowBuilder); an empty order means the vertex order itself, for a mesh
/// already in spatial order (compute_roughness), which saves the 20 bytes per vertex of
/// computing one at the pipeline's memory peak. Any order gives the same result up to the
/// order of summation, and the same bits for any thread count. max_side: the largest side of
/// the mesh's bounding box when the caller has it (a PreparedMesh's), 0 to compute it. The
/// groups `mask` leaves out (shared_window.h) get zero curvatures.
Curvature compute_curvature_in_order(const TriMesh& mesh, const Adjacency& adjacency,
                                     const CurvatureOptions& options,
                                     std::span<const int32_t> order, double max_side = 0,
                                     GroupMask mask = {});

}  // namespace asperity::detail
