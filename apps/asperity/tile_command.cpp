// `asperity tile`: one mesh in exact tiles on disk, split, run, stitch (asperity/tiles/tiles.h).

#include <cstdio>

#include "asperity/tiles/tiles.h"
#include "cli.h"

namespace asperity::cli {
namespace {

const Names kTileRadius = {"scale", "radius_rule", "curvature_radius", "fix_boundary"};
const Options kJobs = {{"--jobs", "J", "tile processes at a time [default: 1, in this process]"}};
const Options kOut = {{"-o, --output", "FILE", "the map in input order, .csv or .ply (required)"}};
const Options kSplit = Options{{"--dir", "DIR", "the tile directory, that every worker reads"}} +
                       options_of<RoughnessOptions>(kTileRadius) +
                       options_of<tiles::TileOptions>() +
                       Options{{"--quiet", "", "no summary of the split on stderr"}};

std::string dir(const Context& c) {
  return c.args.value("--dir") ? *c.args.value("--dir") : throw UsageError("missing --dir DIR");
}
void split(const Context& c, const std::string& input) {
  tiles::split_to_directory(input, dir(c), roughness(c.args, kTileRadius),
                            read_fields<tiles::TileOptions>(c.args));
  if (!c.quiet) std::fprintf(stderr, "asperity: %s\n", tiles::split_summary(dir(c)).c_str());
}
void run(const Context& c, const std::string& directory) {
  tiles::run_tiles(directory, c.args.integer("--jobs", 1, 1, 256), "/proc/self/exe");
}
int all(Context& c) {
  const std::string input = c.args.input(), out = c.args.output();
  split(c, input);  // resumes a split of the same request, refuses another one
  run(c, dir(c));
  return tiles::stitch_directory(dir(c), out), 0;
}
int run_one(Context& c) {
  if (!c.args.given("--tile")) return run(c, c.args.input()), 0;
  return tiles::run_tile_file(c.args.input(), c.args.integer("--tile", 0, 0, 1 << 30)), 0;
}
Help help(const char* usage, const char* name, const Options& options) {
  return {std::string("asperity tile ") + usage, about(name), {{"options", options}}};
}

}  // namespace

const Command kTile{
    "tile", [] { return help("INPUT -o OUT --dir DIR", "tile", kOut + kSplit + kJobs); }, all};
const Command kTileSplit{"tile split",
                         [] { return help("split INPUT --dir DIR", "tile split", kSplit); },
                         [](Context& c) { return split(c, c.args.input()), 0; }};
const Command kTileRun{"tile run",
                       [] {
                         return help("run DIR [--tile K]", "tile run",
                                     Options{{"--tile", "K", "this tile only"}} + kJobs);
                       },
                       run_one};
const Command kTileStitch{
    "tile stitch", [] { return help("stitch DIR -o OUT", "tile stitch", kOut); },
    [](Context& c) { return tiles::stitch_directory(c.args.input(), c.args.output()), 0; }};

}  // namespace asperity::cli
