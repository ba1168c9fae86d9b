#pragma once
// Connectivity coding of the mesh codec: an Edgebreaker-family cut-border coder (the
// "cut-border machine" of Gumhold & Strasser 1998, with split and merge offsets coded
// explicitly so that decoding runs forwards). Boundaries are closed with one dummy vertex per
// boundary loop (its fan of dummy faces is coded like any other face and dropped by the
// decoder), so the coder itself only sees closed oriented 2-manifolds. The operations and the
// gate conventions are specified in docs/bitstream.md.

#include <array>
#include <cstdint>
#include <vector>

#include "asperity/core/mesh.h"
#include "codec/range_coder.h"

namespace asperity::detail {

/// A closed oriented 2-manifold made from any triangle soup: faces with a repeated index
/// dropped, edges with other than one face on each side cut open, vertices with several fans
/// split, each boundary loop closed by a fan around a dummy vertex.
struct ClosedMesh {
  /// Real faces first (`real_faces` of them, in input order), then dummy faces. Real vertices
  /// are [0, real_vertices), dummies [real_vertices, real_vertices + dummy_vertices).
  std::vector<std::array<int32_t, 3>> faces;
  /// opposite[3 f + i] is the half-edge paired with f's half-edge i (from corner i to i + 1).
  std::vector<int32_t> opposite;
  int32_t real_faces = 0, real_vertices = 0, dummy_vertices = 0;
  std::vector<int32_t> source;  ///< per real vertex, the input vertex it copies
  int64_t dropped_faces = 0, cut_edges = 0, split_vertices = 0;
};

ClosedMesh close_mesh(const Triangles& F, int64_t input_vertices);

struct CodedConnectivity {
  Triangles faces;                 ///< real faces in decoding order and decoding indices
  std::vector<int32_t> vertex_of;  ///< decoding vertex -> real vertex of the ClosedMesh
  /// Per corner 3 f + k of `faces`: the third vertex of the real face across the edge joining
  /// the other two corners, -1 across a boundary. The decoder rebuilds the same table.
  std::vector<int32_t> opposite;
  int32_t components = 0;
};

/// Codes the operations into `enc`; returns what the decoder will reconstruct.
CodedConnectivity encode_connectivity(const ClosedMesh& mesh, RangeEncoder& enc);

/// Counts the decoder checks the stream against (from the header).
struct ConnectivityCounts {
  int32_t vertices = 0, faces = 0, dummy_vertices = 0, components = 0;
};

struct DecodedConnectivity {
  Triangles faces;
  std::vector<int32_t> opposite;  ///< as CodedConnectivity::opposite
};

/// Decodes the real faces and their opposite-vertex table. \throws FormatError on any
/// inconsistency.
DecodedConnectivity decode_connectivity(RangeDecoder& dec, const ConnectivityCounts& counts);

}  // namespace asperity::detail
