// Tiles on disk: a tile process reads one tile (tile_split.cpp writes them) and writes its
// cores' fields, the stitcher merges those in input order; `run_tiles` runs the tiles not done.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <queue>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/tiles/tiles.h"
#include "tiles/tile_io.h"

namespace asperity::tiles {
namespace {

using detail::exists, detail::get, detail::open_in, detail::put, detail::read_manifest,
    detail::result_path, detail::tile_path, detail::write_atomically;

double number(const std::map<std::string, std::string>& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end()) throw IoError("tiles: the manifest has no " + key);
  return std::stod(it->second);
}

// What a tile process needs of the plan: the options and the displacement allowance.
TilePlan plan_of_manifest(const std::map<std::string, std::string>& m) {
  TilePlan plan;
  plan.options.scale = number(m, "scale");
  plan.options.radius_rule =
      number(m, "radius_fixed") != 0 ? RoughnessRadiusRule::Fixed : RoughnessRadiusRule::HalfScale;
  plan.options.curvature_radius = number(m, "curvature_radius");
  plan.options.smoothing.iterations = static_cast<int>(number(m, "iterations"));
  plan.options.smoothing.fix_boundary = number(m, "fix_boundary") != 0;
  plan.halo.displacement = number(m, "displacement");
  plan.vertices = static_cast<int64_t>(number(m, "vertices"));
  return plan;
}

// One core vertex of a result file.
struct Record {
  int64_t id;
  double position[3];
  double fields[kTileFields];
};

}  // namespace

int tile_count(const std::string& dir) {
  return static_cast<int>(number(read_manifest(dir), "tiles"));
}

int tiles_done(const std::string& dir) {
  const int n = tile_count(dir);
  int done = 0;
  for (int k = 0; k < n; ++k) done += exists(result_path(dir, k));
  return done;
}

bool run_tile_file(const std::string& dir, int k) {
  const auto manifest = read_manifest(dir);
  const int n = static_cast<int>(number(manifest, "tiles"));
  if (k < 0 || k >= n)
    throw InvalidInput("tiles: no tile " + std::to_string(k) + " (" + std::to_string(n) + ")");
  if (exists(result_path(dir, k))) return false;
  const TilePlan plan = plan_of_manifest(manifest);
  Tile t;
  {
    const std::string path = tile_path(dir, k);
    std::ifstream in = open_in(path);
    int64_t head[2];
    get(in, head, 2, path);
    t.mesh.V.resize(head[0], 3);
    t.mesh.F.resize(head[1], 3);
    get(in, t.mesh.V.data(), static_cast<size_t>(t.mesh.V.size()), path);
    get(in, t.mesh.F.data(), static_cast<size_t>(t.mesh.F.size()), path);
    t.global_id.resize(static_cast<size_t>(head[0]));
    t.depth.resize(static_cast<size_t>(head[0]));
    get(in, t.global_id.data(), t.global_id.size(), path);
    get(in, t.depth.data(), t.depth.size(), path);
  }
  const TileResult r = compute_tile(t, plan);
  std::vector<int64_t> local(t.global_id.size());  // core vertex -> its row in the tile
  std::vector<std::pair<int64_t, int64_t>> ids;
  for (size_t i = 0; i < t.global_id.size(); ++i)
    if (t.core(i)) ids.emplace_back(t.global_id[i], static_cast<int64_t>(i));
  std::sort(ids.begin(), ids.end());
  write_atomically(result_path(dir, k), [&](std::ofstream& out) {
    const auto count = static_cast<int64_t>(r.global_id.size());
    put(out, &count, 1);
    put(out, &r.max_displacement, 1);
    for (size_t i = 0; i < ids.size(); ++i) {
      Record rec{};
      rec.id = ids[i].first;
      for (int j = 0; j < 3; ++j) rec.position[j] = t.mesh.V(ids[i].second, j);
      std::memcpy(rec.fields, &r.fields[kTileFields * i], sizeof rec.fields);
      put(out, &rec, 1);
    }
  });
  return true;
}

void stitch_directory(const std::string& dir, const std::string& output) {
  const auto manifest = read_manifest(dir);
  const int n = static_cast<int>(number(manifest, "tiles"));
  const auto vertices = static_cast<int64_t>(number(manifest, "vertices"));
  const auto faces = static_cast<int64_t>(number(manifest, "faces"));
  const bool ply = output.size() > 4 && output.compare(output.size() - 4, 4, ".ply") == 0;
  const bool csv = output.size() > 4 && output.compare(output.size() - 4, 4, ".csv") == 0;
  if (!ply && !csv)
    throw InvalidInput("tiles: the stitched output must be .csv or .ply: " + output);
  std::vector<std::ifstream> in;
  std::vector<int64_t> left(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const std::string path = result_path(dir, k);
    if (!exists(path))
      throw InvalidInput("tiles: tile " + std::to_string(k) + " has no result yet (run it first)");
    in.push_back(open_in(path));
    double moved = 0;
    get(in.back(), &left[static_cast<size_t>(k)], 1, path);
    get(in.back(), &moved, 1, path);
  }
  // A k-way merge by input vertex: one record per tile in memory.
  using Head = std::pair<int64_t, int>;  // (id, tile)
  std::priority_queue<Head, std::vector<Head>, std::greater<>> heap;
  std::vector<Record> head(static_cast<size_t>(n));
  auto next = [&](int k) {
    if (left[static_cast<size_t>(k)]-- <= 0) return;
    get(in[static_cast<size_t>(k)], &head[static_cast<size_t>(k)], 1, result_path(dir, k));
    heap.emplace(head[static_cast<size_t>(k)].id, k);
  };
  for (int k = 0; k < n; ++k) next(k);
  write_atomically(output, [&](std::ofstream& out) {
    if (csv) {
      out << "vertex,roughness,kmax,kav,kav_smoothed\n";
    } else {
      out << "ply\nformat binary_little_endian 1.0\nelement vertex " << vertices
          << "\nproperty double x\nproperty double y\nproperty double z\n"
             "property double roughness\nproperty double kmax\nproperty double kav\n"
             "property double kmax_smoothed\nproperty double kav_smoothed\nelement face "
          << faces << "\nproperty list uchar int vertex_indices\nend_header\n";
    }
    char line[24 + 32 * 4];
    for (int64_t v = 0; v < vertices; ++v) {
      if (heap.empty() || heap.top().first != v)
        throw InvalidInput("tiles: no tile holds vertex " + std::to_string(v) + " in its core");
      const int k = heap.top().second;
      heap.pop();
      const Record& r = head[static_cast<size_t>(k)];
      if (csv) {
        // The bytes of write_csv: 9 significant digits, the columns of `roughness --csv`.
        char* p = std::to_chars(line, line + 20, v).ptr;
        for (const int f : {0, 1, 2, 4}) {
          *p++ = ',';
          p = std::to_chars(p, p + 31, r.fields[f], std::chars_format::general, 9).ptr;
        }
        *p++ = '\n';
        out.write(line, p - line);
      } else {
        put(out, r.position, 3);
        put(out, r.fields, kTileFields);
      }
      next(k);
    }
    if (ply) {
      std::ifstream f = open_in(dir + "/faces.bin");
      int32_t tri[3];
      const unsigned char three = 3;
      for (int64_t i = 0; i < faces; ++i) {
        get(f, tri, 3, dir + "/faces.bin");
        put(out, &three, 1);
        put(out, tri, 3);
      }
    }
  });
}

void run_tiles(const std::string& dir, int jobs, const std::string& program) {
  const int n = tile_count(dir);
  if (jobs <= 1) {
    for (int k = 0; k < n; ++k) run_tile_file(dir, k);
    return;
  }
  int running = 0, failed = 0;
  auto reap = [&] {
    int status = 0;
    if (::wait(&status) > 0) {
      --running;
      failed += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
  };
  for (int k = 0; k < n; ++k) {
    if (exists(result_path(dir, k))) continue;
    if (running == jobs) reap();
    const std::string index = std::to_string(k);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl(program.c_str(), "asperity", "tile", "run", dir.c_str(), "--tile", index.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    if (pid < 0) throw IoError("tile: cannot start a process");
    ++running;
  }
  while (running > 0) reap();
  if (failed) throw InvalidInput("tile: " + std::to_string(failed) + " tile processes failed");
}

std::string split_summary(const std::string& dir) {
  const auto m = read_manifest(dir);
  char line[256];
  std::snprintf(line, sizeof line,
                "%.0f tiles in %s, halo %.3g L (%.1f eps), largest tile %.0f vertices, tiles hold "
                "%.2fx the mesh",
                number(m, "tiles"), dir.c_str(), number(m, "halo"),
                number(m, "halo") / number(m, "scale"), number(m, "tile_vertices_largest"),
                number(m, "tile_vertices_total") / number(m, "vertices"));
  return line;
}

}  // namespace asperity::tiles
