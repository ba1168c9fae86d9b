#pragma once
/// \file io.h
/// \brief Mesh readers (OFF, PLY, OBJ, STL) and writers (PLY with per-vertex fields, CSV).
///
/// Every writer is atomic: it writes a temporary file beside the target and renames it
/// into place only when everything was written, so a failed run leaves nothing behind.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "asperity/mesh.h"

namespace asperity {

enum class MeshFormat { Off, Ply, Obj, Stl };

/// Format from the file extension (case-insensitive: .off .ply .obj .stl), else from the
/// first bytes ("ply", "OFF", "solid" / 84-byte binary STL header).
/// \throws IoError when the file cannot be opened, FormatError when nothing matches.
MeshFormat detect_format(const std::string& path);

/// Reads a triangle mesh. Polygons are fan-triangulated; OBJ face forms a, a/b, a//c, a/b/c
/// and negative (relative) indices are accepted; PLY ASCII and binary (both endiannesses),
/// with any extra vertex/face properties skipped; STL ASCII and binary with exactly equal
/// corner positions merged into one vertex. Coordinates are read as written (no repair).
/// \throws IoError (cannot open/read), FormatError (malformed or truncated, out-of-range
///         index; the message names the path and, for text formats, the line).
TriMesh read_mesh(const std::string& path);

/// Writes the mesh in the format of the path's extension (.off .ply .obj .stl). PLY is
/// binary little-endian with float coordinates unless `ascii_ply`; other formats are written
/// with 17 significant digits so that a text round trip is exact.
/// \throws IoError, InvalidInput (unknown extension).
void write_mesh(const std::string& path, const TriMesh& mesh, bool ascii_ply = false);

/// A named per-vertex value, written as a float property (PLY) or a column (CSV).
struct ScalarField {
  std::string name;
  std::span<const double> values;  ///< one per vertex
};

using Rgb = std::array<uint8_t, 3>;

/// Binary little-endian PLY: float x y z, then each field as a float vertex property, then
/// uchar red green blue when `colors` is not empty; faces as `list uchar int vertex_indices`.
/// \throws IoError, InvalidInput (a field or colour array whose size is not #V).
void write_ply(const std::string& path, const TriMesh& mesh, std::span<const ScalarField> fields,
               std::span<const Rgb> colors = {});

/// CSV: header `vertex,<name>,...` then one row per vertex (index, then the fields with
/// 9 significant digits).
/// \throws IoError, InvalidInput (sizes differ).
void write_csv(const std::string& path, std::span<const ScalarField> fields);

/// Writes `text` to `path` atomically (JSON reports and the like). \throws IoError.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace asperity
