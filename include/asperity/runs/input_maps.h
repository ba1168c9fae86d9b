#pragma once
/// \file input_maps.h
/// \brief The maps of an input of `render` and `report`: the vertex properties of a PLY, or
/// the maps computed with the roughness options (the one rule of both commands).

#include <string>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"

namespace asperity::runs {

/// The mesh prepared once (mesh, report, box, adjacency: prepare_mesh) and its maps.
struct InputMaps : PreparedMesh {
  std::vector<VertexField> fields;  ///< the file's vertex properties, or the computed maps
  /// The maps computed (one per scale); empty when the fields were read.
  std::vector<Roughness> computed;
};

/// Reads `path` (read_mesh_with_fields, prepare_mesh); its vertex properties are
/// `fields`. With `wanted` (render) that the file lacks: when it is one of
/// roughness_field_names(), the maps computed at options.scale, `fields` holding that one
/// (with its unit and Roughness::scale); otherwise \throws InvalidInput naming the
/// properties the file has. IoError, FormatError.
InputMaps read_maps(const std::string& path, const RoughnessOptions& options,
                    const std::string& wanted = "");

/// Replaces `in.fields` by the maps computed at each of `scales` (report): one scale gives
/// roughness, kmax, kav, kmax_smoothed, kav_smoothed; several one roughness_EPS per scale
/// (no `quality`, a copy of the first roughness; scale NaN: the name carries it).
void compute_maps(InputMaps& in, const RoughnessOptions& options,
                  const std::vector<double>& scales);

/// The paths of a list file (`batch --list`): one per line, trailing blanks dropped, blank
/// lines and # comments skipped. \throws IoError.
std::vector<std::string> read_path_list(const std::string& path);

}  // namespace asperity::runs
