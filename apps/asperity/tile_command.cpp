// `asperity tile`: one mesh in exact tiles on disk, split, run, stitch (asperity/tiles/tiles.h).

#include <cstdio>
#include <filesystem>
#include <string>

#include "asperity/tiles/tiles.h"
#include "cli.h"

namespace asperity::cli {
namespace {

const Names kTileRadius = {"scale", "radius_rule", "curvature_radius", "fix_boundary"};
const Options kDir = {
    {"--dir", "DIR", "the tile directory, on a path every worker reads (required)"}};
const Options kJobs = {{"--jobs", "J", "tile processes at a time [default: 1, in this process]"}};
const Options kOut = {{"-o, --output", "FILE", "the map in input order, .csv or .ply (required)"}};

std::string dir_of(const Context& c) {
  if (const auto d = c.args.value("--dir")) return *d;
  throw UsageError("missing --dir DIR");
}
void split(const Context& c, const std::string& input) {
  tiles::split_to_directory(input, dir_of(c), roughness(c.args, kTileRadius),
                            read_fields<tiles::TileOptions>(c.args));
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: %s\n", input.c_str(),
                 tiles::split_summary(dir_of(c)).c_str());
}
Help help(const char* usage, const char* name, const Options& options) {
  return {usage, about(name), {{"options", options}}};
}
Options split_options() {
  return kDir + options_of<RoughnessOptions>(kTileRadius) + options_of<tiles::TileOptions>() +
         Options{{"--quiet", "", "no summary of the split on stderr"}};
}
int jobs(const Context& c) {
  return c.args.integer("--jobs", 1, 1, 256);
}

}  // namespace

const Command kTile{"tile",
                    [] {
                      return help("asperity tile INPUT -o OUT.csv|OUT.ply --dir DIR [options]",
                                  "tile", kOut + split_options() + kJobs);
                    },
                    [](Context& c) {
                      const std::string input = c.args.input(), out = c.args.output(),
                                        dir = dir_of(c);
                      if (!std::filesystem::exists(dir + "/manifest.txt")) split(c, input);
                      tiles::run_tiles(dir, jobs(c), "/proc/self/exe");
                      tiles::stitch_directory(dir, out);
                      return 0;
                    }};
const Command kTileSplit{"tile split",
                         [] {
                           return help("asperity tile split INPUT --dir DIR [options]",
                                       "tile split", split_options());
                         },
                         [](Context& c) { return split(c, c.args.input()), 0; }};
const Command kTileRun{"tile run",
                       [] {
                         return help("asperity tile run DIR [--tile K | --jobs J]", "tile run",
                                     Options{{"--tile", "K", "this tile only"}} + kJobs);
                       },
                       [](Context& c) {
                         if (c.args.given("--tile"))
                           tiles::run_tile_file(c.args.input(),
                                                c.args.integer("--tile", 0, 0, 1 << 30));
                         else
                           tiles::run_tiles(c.args.input(), jobs(c), "/proc/self/exe");
                         return 0;
                       }};
const Command kTileStitch{
    "tile stitch",
    [] { return help("asperity tile stitch DIR -o OUT.csv|OUT.ply", "tile stitch", kOut); },
    [](Context& c) { return tiles::stitch_directory(c.args.input(), c.args.output()), 0; }};

}  // namespace asperity::cli
