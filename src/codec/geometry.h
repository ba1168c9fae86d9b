#pragma once
// Geometry coder of the mesh codec: per-vertex quantization on one global integer grid (each
// vertex on the grid of its own step, so no drift and no cracks), closed-loop prediction in
// decoding order (multi-parallelogram or previous vertex), residuals in step units coded with
// context-modelled IntModels, and the per-vertex level map as side information.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/core/mesh.h"
#include "codec/range_coder.h"

namespace asperity::detail {

using IntPositions = Eigen::Matrix<int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Largest |coordinate| of a quantized position, in grid units (2^25 - 1: a 24-bit grid with
/// any offset fits). Predictions are clamped to this box too, so that |Q - P| <= 2^26 - 2 and
/// every residual stays below IntModel's 2^26 limit.
inline constexpr int64_t kMaxGridCoordinate = (int64_t{1} << 25) - 1;

struct GeometryParams {
  Predictor predictor = Predictor::Parallelogram;
  /// Step of each level in grid units: strictly increasing, steps[0] >= 1, 1..16 levels,
  /// each below kMaxGridCoordinate.
  std::vector<int32_t> steps;
};

/// Encodes the positions U (#V x 3, grid units, real-valued) of the vertices 0..V-1, vertex v
/// being decoded at time v; F holds the faces in decoding order. `level` (V values) selects
/// each vertex's step. Writes the levels into `side` (nothing when there is one level) and the
/// residuals into `geom`. Returns the quantized positions exactly as decode_geometry rebuilds
/// them: Q = s * round_half_up(U / s) per coordinate, s the vertex's step.
/// \throws InvalidInput on inconsistent sizes, invalid params, an index of F out of range,
/// V > 3 #F, a level out of range, or a quantized coordinate beyond kMaxGridCoordinate.
/// `opposite` (3 #F, per corner 3 f + k: the third vertex of the face across the edge joining
/// the other two corners, or -1) is the connectivity coder's table; when empty it is found by
/// search (the first face in face order holding the reversed edge).
IntPositions encode_geometry(const Triangles& F, const Positions& U, std::span<const uint8_t> level,
                             const GeometryParams& params, RangeEncoder& geom, RangeEncoder& side,
                             std::span<const int32_t> opposite = {});

/// Decodes what encode_geometry wrote. `side` is not read when there is one level. The levels
/// are stored in `levels_out` when it is given.
/// \throws FormatError on truncation, a level or coordinate out of range, invalid params, an
/// index of F out of range, or num_vertices outside [0, 3 #F].
IntPositions decode_geometry(const Triangles& F, int32_t num_vertices, const GeometryParams& params,
                             RangeDecoder& geom, RangeDecoder& side,
                             std::vector<uint8_t>* levels_out = nullptr,
                             std::span<const int32_t> opposite = {});

}  // namespace asperity::detail
