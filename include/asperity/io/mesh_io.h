#pragma once
/// \file mesh_io.h
/// \brief Mesh readers (OFF, PLY, OBJ, STL) and writers (PLY with per-vertex fields, CSV).
///
/// Every writer is atomic: it writes a temporary file beside the target and renames it
/// into place only when everything was written, so a failed run leaves nothing behind.

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"

namespace asperity {

enum class MeshFormat { Off, Ply, Obj, Stl };

/// Format from the file extension (case-insensitive: .off .ply .obj .stl), else from the
/// first bytes ("ply", "OFF"/"COFF"/..., "solid" / 84-byte binary STL header whose triangle
/// count matches the file size, an OBJ directive). A known extension decides without opening
/// the file.
/// \throws IoError when the file cannot be opened, FormatError when nothing matches.
MeshFormat detect_format(const std::string& path);

/// Reads a triangle mesh. Polygons are fan-triangulated; OBJ face forms a, a/b, a//c, a/b/c
/// and negative (relative) indices are accepted; PLY ASCII and binary (both endiannesses),
/// with any extra vertex/face properties skipped; STL ASCII and binary with exactly equal
/// corner positions merged into one vertex (numbered in order of first appearance; +0 and -0
/// are equal). Coordinates are read as written (no repair: inf and nan are kept for
/// require_valid to refuse) and TriMesh::precision says whether they were floats (binary
/// STL, PLY with float or 8/16-bit integer coordinates) or not; unreferenced vertices are kept; a
/// file without faces gives a mesh with 0 faces. Faces with fewer than 3 corners are malformed.
/// \throws IoError (cannot open/read), FormatError (malformed or truncated, out-of-range
///         index; the message names the path and, for text formats, the line).
TriMesh read_mesh(const std::string& path);

/// read_mesh() then prepare_mesh() (checked, analysed, box and adjacency derived once), with
/// `path` and `read_seconds` (the read alone) filled in: what a command loads.
/// \throws as read_mesh() and prepare_mesh().
PreparedMesh read_prepared_mesh(const std::string& path);

/// A named per-vertex value read from a file (one value per vertex).
struct VertexField {
  std::string name;
  std::vector<double> values;
  std::string unit = {};  ///< from the header line `comment unit NAME UNIT` ("" when absent)
  /// From the header line `comment scale NAME E`: the scale eps (fraction of L) the map was
  /// computed at; NaN when absent.
  double scale = std::numeric_limits<double>::quiet_NaN();
};

struct MeshWithFields {
  TriMesh mesh;
  std::vector<VertexField> fields;  ///< in the file's order
};

/// read_mesh() plus, for PLY, every scalar vertex property other than x, y, z (for example
/// the `roughness`, `quality` and `red` of asperity's outputs), as doubles. Other formats
/// have no fields. \throws as read_mesh().
MeshWithFields read_mesh_with_fields(const std::string& path);

/// Writes the mesh in the format of the path's extension (.off .ply .obj .stl). PLY is
/// binary little-endian unless `ascii_ply`, its coordinates in the mesh's precision (float
/// when mesh.precision is Float and every coordinate is a float, double otherwise: nothing
/// lost); other formats are written with 17 significant digits so that a text round trip is
/// exact. STL is binary (float coordinates, the format's only type; one record per face:
/// shared vertices are recovered by read_mesh's merging).
/// \throws IoError, InvalidInput (unknown extension, a face index outside [0, #V), a
///         coordinate that is inf or NaN: nothing is written).
void write_mesh(const std::string& path, const TriMesh& mesh, bool ascii_ply = false);

/// A named per-vertex value, written as a float property (PLY) or a column (CSV).
struct ScalarField {
  std::string name;
  std::span<const double> values;  ///< one per vertex
  /// "1/L", "L", ... written as a header line `comment unit NAME UNIT`, which
  /// read_mesh_with_fields reads back into VertexField::unit; "" writes none.
  std::string unit = {};
  /// The scale eps (fraction of L) of a roughness map, written as a header line
  /// `comment scale NAME E` that is read back into VertexField::scale, so that `render` and
  /// `report` caption a map with its own eps; NaN (or any non-finite value) writes none.
  double scale = std::numeric_limits<double>::quiet_NaN();
};

using Rgb = std::array<uint8_t, 3>;

/// Binary little-endian PLY: x y z in the mesh's precision (as write_mesh), then each field as
/// a float vertex property (double when a value is beyond the float range), then
/// uchar red green blue when `colors` is not empty; faces as `list uchar int vertex_indices`.
/// \throws IoError, InvalidInput (a field or colour array whose size is not #V, a field name
///         that is empty, holds blanks or non-ASCII, repeats or is x/y/z/red/green/blue, a
///         unit that is not one line of printable ASCII, a coordinate or field value that is
///         inf or NaN).
void write_ply(const std::string& path, const TriMesh& mesh, std::span<const ScalarField> fields,
               std::span<const Rgb> colors = {});

/// Legacy VTK (format 4.2, binary), for ParaView and VisIt, whose PLY readers drop every
/// scalar property: an unstructured grid of triangles, positions in the mesh's precision (as
/// write_ply), each field as point-data SCALARS (float, double beyond the float range), the
/// colours as COLOR_SCALARS `RGB`. Units and scales are not carried (the PLY keeps them).
/// \throws IoError, InvalidInput (as write_ply; a field named `RGB`; more than 536,870,911
///         triangles, the format's 32-bit cell list).
void write_vtk(const std::string& path, const TriMesh& mesh, std::span<const ScalarField> fields,
               std::span<const Rgb> colors = {});

/// CSV: header `vertex,<name>,...` then one row per vertex (index, then the fields with
/// 9 significant digits).
/// \throws IoError, InvalidInput (sizes differ, a value that is inf or NaN).
void write_csv(const std::string& path, std::span<const ScalarField> fields);

/// The bytes of the file at `path` (an .asp stream, a JSON report). \throws IoError (missing,
/// a folder, unreadable).
std::string read_file(const std::string& path);

/// Writes `text` to `path` atomically (JSON reports and the like). \throws IoError.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace asperity
