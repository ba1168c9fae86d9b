#pragma once
/// \file tiles.h
/// \brief Exact tiles with halos (docs/algorithms.md, "Tiles"): a mesh cut into tiles whose
/// cores, computed each on its own sub-mesh (core + halo), give bit for bit the per-vertex
/// fields of one compute_roughness() run on the whole mesh.
///
/// What makes a tile's core exact: R(v) depends only on the surface within the windows of
/// its pipeline's stages and of the linked clusters of their traversal groups (extract_tile()),
/// and on three things of the whole mesh that a sub-mesh would
/// otherwise change, which extract_tile() keeps: the normalisation (centre and L of the whole
/// mesh's box: two isolated vertices at its corners), the spatial order (the tile's vertices
/// in the global Morton order, which the tile's own sort then leaves alone), and the groups of
/// 64 consecutive vertices that share one window traversal (every group that has a vertex in
/// the tile is present whole, its members outside the tile as isolated vertices, so that each
/// of the tile's groups of 64 is one global group). compute_roughness() itself is not changed.

#include <cstdint>
#include <string>
#include <vector>

#include "asperity/core/fields.h"
#include "asperity/core/mesh.h"
#include "asperity/roughness/roughness.h"

namespace asperity::tiles {

struct TileOptions {
  /// Core vertices per tile (rounded up to a multiple of 64, the traversal groups). Default
  /// 1,000,000. Ignored when `tiles` > 0.
  int64_t core_vertices = 1000000;
  /// Number of tiles instead (cores of equal size, up to the rounding to 64). Default 0.
  int tiles = 0;
  /// The largest smoothing displacement D the halo allows for, fraction of L; negative
  /// (default): 0.25 eps. Only known after the smoothing: compute_tile() checks it.
  double displacement = -1;
  /// A halo width H itself (fraction of L: every vertex within H of a core vertex) instead of
  /// the derived per-group halo, for measuring how wide the dependence really reaches; 0
  /// (default): derived. A narrower halo than the derived one gives cores that may differ.
  double width = 0;
};

/// The field table of TileOptions (tile_fields.cpp): the options of `asperity tile split`.
std::span<const Field<TileOptions>> option_fields(std::type_identity<TileOptions>);

/// The halo width H and what it derives from (lengths: fractions of L). docs/algorithms.md.
struct Halo {
  double eps = 0, rho = 0;
  int passes = 0;           ///< smoothing passes (2 x iterations)
  double longest_edge = 0;  ///< l_max of the mesh
  double group_extent = 0;  ///< the widest linked cluster of a traversal group (reported)
  double displacement = 0;  ///< D allowed for
  double width = 0;         ///< H: halo_width() or the width given
};

/// The sum of the stages' reaches, (n + 2) eps + rho + (n + 3) l + 2 (n + 2) D for n smoothing
/// passes: the halo around compact groups (docs/algorithms.md, "Tiles", derives each term).
/// The derived tile adds, stage by stage, the linked clusters of the groups it reaches.
double halo_width(const Halo& terms);

/// The cut of a mesh: the global box and spatial order, the halo, and each tile's core as a
/// range of global ranks (positions in the spatial order), each a multiple of 64 apart.
struct TilePlan {
  int64_t vertices = 0, faces = 0;
  BoundingBox box;
  std::vector<int32_t> order;       ///< order[rank] = input vertex
  std::vector<int64_t> core_begin;  ///< tile k's core: ranks [core_begin[k], core_begin[k+1])
  Halo halo;
  RoughnessOptions options;  ///< resolved: the scale eps of the whole mesh
  /// By rank: the rank of the first member of its linked cluster within its group of 64.
  std::vector<int32_t> cluster;
  bool per_group = true;  ///< the derived halo (false: TileOptions::width)
  int tiles() const { return static_cast<int>(core_begin.size()) - 1; }
};

/// \pre require_valid(mesh). \throws InvalidInput for options the tiles cannot reproduce
/// (the proxy path, the radius rule AtLeastMeanEdge, whose rho follows the whole mesh's
/// mean edge; auto_scale is resolved here on the whole mesh).
TilePlan plan_tiles(const TriMesh& mesh, const RoughnessOptions& options,
                    const TileOptions& tile_options = {});

/// Tile::depth of a row that no stage reads: the corner vertices and the padding.
inline constexpr uint8_t kUnneeded = 255;

/// One tile: its sub-mesh (original coordinates) and, per vertex of it, the input vertex it
/// is (-1 for the corner vertices and the padding) and its depth: 0 in the core, else the
/// first stage of the pipeline (counted from the outputs) whose value there the core reads
/// (compute_roughness_with_displacement(); docs/algorithms.md §10), kUnneeded for none. With a
/// given width (TileOptions::width) every real vertex outside the core has depth 1: every
/// stage but the kav windows computes it.
struct Tile {
  TriMesh mesh;
  std::vector<int64_t> global_id;
  std::vector<uint8_t> depth;
  int64_t halo_vertices = 0;  ///< real vertices outside the core
  bool core(size_t row) const { return depth[row] == 0; }
};

/// Tile k of `plan`: every vertex the core's fields read (stage by stage, the reach of each
/// stage around every centre of the linked clusters it touches; or, with a given width, every
/// vertex within it of a core vertex, in whole grid cells of side H/4), the faces of the mesh whose
/// three vertices it holds, in the mesh's order, and the padding described in the file comment.
Tile extract_tile(const TriMesh& mesh, const TilePlan& plan, int k);

/// The fields of a tile's core vertices, by increasing input vertex.
struct TileResult {
  std::vector<int64_t> global_id;
  /// roughness, k_max, kav, k_max_smoothed, kav_smoothed of global_id[i]: fields[5 i + f].
  std::vector<double> fields;
  double max_displacement = 0;  ///< of the tile's smoothing, fraction of L
  double flipped_faces_fraction = 0;
  double curvature_radius = 0;
};
inline constexpr int kTileFields = 5;

/// Runs compute_roughness() on the tile. \throws InvalidInput when the smoothing moved a
/// vertex farther than the halo allows (re-plan with TileOptions::displacement larger).
TileResult compute_tile(const Tile& tile, const TilePlan& plan);

/// The whole map through tiles, in memory: the per-vertex fields are bit-identical to
/// compute_roughness(mesh, options). The scalars: scale, curvature_radius and mean_edge as
/// one run; max_displacement the largest of the tiles'; flipped_faces_fraction the tiles'
/// mean weighted by core size (the tiles' halos count too, so it is close, not equal).
Roughness compute_roughness_tiled(const TriMesh& mesh, const RoughnessOptions& options,
                                  const TileOptions& tile_options = {});

// ---- Streaming: tiles on disk (tile_files.cpp) ----

/// Writes the tiles of `input` and a manifest into `directory` (created): manifest.txt,
/// tile_K.bin, faces.bin (the faces in input order, for the stitched PLY); the tiles are those
/// of plan_tiles() and extract_tile(), byte for byte: the per-group halo, or the distance halo
/// of TileOptions::width when given. Returns the plan's tile count. Streams:
/// a binary little-endian PLY is never held whole (any other file is read whole once, then
/// released); the splitter's memory is bounded by the tile size (the per-group rule reads the
/// cells it reaches from files), the grid cells of side about H/4 the mesh occupies and a fixed
/// 6 MB cache, not by the vertex count (docs/algorithms.md, section 10). \throws InvalidInput
/// for `scale` auto (it needs the whole mesh).
int split_to_directory(const std::string& input, const std::string& directory,
                       const RoughnessOptions& options, const TileOptions& tile_options);

/// Computes tile k of `directory` unless its result is already there (result_K.bin, written
/// under another name and renamed, so that a killed run leaves either nothing or the whole
/// file). Returns true when it computed.
bool run_tile_file(const std::string& directory, int k);

/// Number of tiles of the manifest in `directory`, and how many have results.
int tile_count(const std::string& directory);
int tiles_done(const std::string& directory);

/// Writes the map in input vertex order from the tiles' results, merging them a record at a
/// time: OUT.csv (the columns of `roughness --csv`, the same bytes) or OUT.ply (binary,
/// the positions, the faces and the fields roughness, kmax, kav, kmax_smoothed, kav_smoothed).
void stitch_directory(const std::string& directory, const std::string& output);

/// Every tile of `directory` without a result: in this process when `jobs` is 1, else `jobs`
/// processes at a time of `program` (the asperity executable: `tile run DIR --tile K`).
void run_tiles(const std::string& directory, int jobs, const std::string& program);

/// One line on the split in `directory`: tiles, halo, the largest tile, the tiles' total.
std::string split_summary(const std::string& directory);

}  // namespace asperity::tiles
