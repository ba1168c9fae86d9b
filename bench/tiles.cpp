// How far the bit-level dependence of a map reaches, and what the halo costs: one run against
// tiled runs at several halo widths (docs/benchmarks.md, "Exact tiles"). For each width: the
// vertices whose fields differ in any bit from the one run, and the tiles' vertices against
// the mesh's (the halo overhead).
//
//   asperity_bench_tiles MESH SCALE TILES WIDTH...   (widths: fractions of L; 0 = derived)
//   asperity_bench_tiles --overhead MESH SCALE DISPLACEMENT TILES[:K,K...]...
//
// The second form only plans and cuts (no map): for each tile count (or only tiles K...), the
// derived per-group halo's tile vertices against the core's, the largest tile, and the
// seconds the plan and the cut took.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "asperity/io/mesh_io.h"
#include "asperity/tiles/tiles.h"

namespace {

int overhead(int argc, char** argv) {
  using namespace asperity;
  const TriMesh mesh = read_mesh(argv[2]);
  RoughnessOptions o;
  o.scale = std::stod(argv[3]);
  for (int a = 5; a < argc; ++a) {
    // TILES or TILES:K,K,...: cut only those tiles (a sample, on meshes where cutting them
    // all takes too long).
    const std::string arg = argv[a];
    std::vector<int> only;
    if (const auto colon = arg.find(':'); colon != std::string::npos)
      for (size_t at = colon + 1; at <= arg.size();) {
        const size_t comma = std::min(arg.find(',', at), arg.size());
        only.push_back(std::stoi(arg.substr(at, comma - at)));
        at = comma + 1;
      }
    tiles::TileOptions to;
    to.tiles = std::stoi(arg);
    to.displacement = std::stod(argv[4]);
    const auto start = std::chrono::steady_clock::now();
    const tiles::TilePlan plan = tiles::plan_tiles(mesh, o, to);
    if (only.empty())
      for (int k = 0; k < plan.tiles(); ++k) only.push_back(k);
    int64_t held = 0, largest = 0, cores = 0;
    for (const int k : only) {
      const tiles::Tile t = tiles::extract_tile(mesh, plan, k);
      held += t.halo_vertices + plan.core_begin[k + 1] - plan.core_begin[k];
      cores += plan.core_begin[k + 1] - plan.core_begin[k];
      largest = std::max<int64_t>(largest, t.mesh.V.rows());
      std::printf("  tile %d: %lld core, %lld halo vertices\n", k,
                  static_cast<long long>(plan.core_begin[k + 1] - plan.core_begin[k]),
                  static_cast<long long>(t.halo_vertices));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "%d tiles of %lld core vertices (%zu cut): tile vertices / core vertices %.3f (halo "
        "%.4g L = %.2f eps around compact groups, widest cluster %.4g L), largest tile %lld "
        "vertices with padding, planned and cut in %.1f s\n",
        plan.tiles(), static_cast<long long>(plan.core_begin[1]), only.size(),
        static_cast<double>(held) / static_cast<double>(cores), plan.halo.width,
        plan.halo.width / o.scale, plan.halo.group_extent, static_cast<long long>(largest),
        seconds);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace asperity;
  if (argc >= 6 && std::string(argv[1]) == "--overhead") return overhead(argc, argv);
  if (argc < 5) {
    std::fprintf(
        stderr,
        "usage: asperity_bench_tiles MESH SCALE TILES WIDTH...\n"
        "       asperity_bench_tiles --overhead MESH SCALE DISPLACEMENT TILES[:K,K...]...\n");
    return 2;
  }
  const TriMesh mesh = read_mesh(argv[1]);
  RoughnessOptions o;
  o.scale = std::stod(argv[2]);
  const Roughness one = compute_roughness(mesh, o);
  for (int a = 4; a < argc; ++a) {
    tiles::TileOptions to;
    to.tiles = std::stoi(argv[3]);
    to.width = std::stod(argv[a]);
    to.displacement = one.max_displacement;  // the measured move, so the check passes
    const tiles::TilePlan plan = tiles::plan_tiles(mesh, o, to);
    int64_t held = 0;
    for (int k = 0; k < plan.tiles(); ++k)
      held += tiles::extract_tile(mesh, plan, k).halo_vertices + plan.core_begin[k + 1] -
              plan.core_begin[k];
    const Roughness t = tiles::compute_roughness_tiled(mesh, o, to);
    int64_t differ = 0;
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      bool d = false;
      for (const auto& [x, y] : {std::pair{&t.roughness, &one.roughness},
                                 {&t.k_max, &one.k_max},
                                 {&t.kav, &one.kav},
                                 {&t.k_max_smoothed, &one.k_max_smoothed},
                                 {&t.kav_smoothed, &one.kav_smoothed}})
        d |= std::memcmp(&(*x)[v], &(*y)[v], sizeof(double)) != 0;
      differ += d;
    }
    std::printf(
        "width %.4g (%.2f eps%s): %lld of %lld vertices differ, tiles hold %.3f x the mesh\n",
        plan.halo.width, plan.halo.width / o.scale,
        plan.per_group ? ", derived per group: the width around compact groups" : "",
        static_cast<long long>(differ), static_cast<long long>(mesh.V.rows()),
        static_cast<double>(held) / static_cast<double>(mesh.V.rows()));
    std::fflush(stdout);
  }
  return 0;
}
