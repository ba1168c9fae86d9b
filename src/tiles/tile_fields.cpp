// The field table of TileOptions (tiles/tiles.h): `asperity tile split` and its --help.

#include "asperity/tiles/tiles.h"

namespace asperity::tiles {

std::span<const Field<TileOptions>> option_fields(std::type_identity<TileOptions>) {
  using O = TileOptions;
  static const Field<O> table[] = {
      field<O, &O::core_vertices>(
          {"tile_vertices", "--tile-vertices", "N", "vertices", 64, 2e9,
           "core vertices per tile, rounded up to a multiple of 64; a tile process holds its core "
           "and its halo (about 295 B/vertex), the splitter about 100 B per vertex of the largest "
           "tile"}),
      field<O, &O::tiles>({"tiles", "--tiles", "K", "", 0, 1e6,
                           "the number of tiles instead (0: --tile-vertices)"}),
      field<O, &O::displacement>(
          {"displacement", "--displacement", "D", "L", -1, 1,
           "the smoothing move the halo allows for, negative: eps/4; a tile whose smoothing "
           "moves farther fails and says so"}),
      field<O, &O::width>(
          {"width", "--width", "H", "L", 0, 10,
           "the halo width itself; 0: the halo derived per traversal group (exact); a "
           "narrower halo is only as exact as measured"}),
  };
  return table;
}

}  // namespace asperity::tiles
