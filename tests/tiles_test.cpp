#include "asperity/tiles/tiles.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "shapes.h"
#include "tiles/tiles_detail.h"

namespace asperity::tiles {
namespace {

// A long strip with a rough skin (bumps and jitter): long against the halo, so that the tiles
// really cut it.
TriMesh strip() {
  constexpr int nx = 700, ny = 21;
  constexpr double h = 1.0 / (nx - 1);
  TriMesh m;
  m.V.resize(nx * ny, 3);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x = i * h, y = j * h;
      m.V.row(i * ny + j) << x, y, 0.002 * std::sin(60 * x) * std::cos(90 * y);
    }
  m.F.resize(2 * (nx - 1) * (ny - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < nx; ++i)
    for (int j = 0; j + 1 < ny; ++j) {
      const int a = i * ny + j, b = a + ny, c = a + 1, d = b + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  shapes::jitter(m, 0.0002, 7);
  return m;
}

// The smoothing's largest move on the strip is 0.93 eps (next to the border), allowed for.
constexpr double kMove = 0.004;

RoughnessOptions options() {
  RoughnessOptions o;
  o.scale = 0.004;
  // The strip's border stays put: the smoothing's largest move, which the halo must allow
  // for, is then that of the skin (an open border would be pulled in by most of eps).
  o.smoothing.fix_boundary = true;
  return o;
}

// The bytes of every per-vertex field.
bool same_bytes(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

int64_t differing(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  int64_t n = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) n += std::memcmp(&a[i], &b[i], sizeof(double)) != 0;
  return n;
}

TEST(Tiles, TwoThreeAndSevenTilesGiveTheBytesOfOneRun) {
  const TriMesh m = strip();
  const Roughness one = compute_roughness(m, options());
  for (const int count : {2, 3, 7}) {
    TileOptions to;
    to.tiles = count;
    to.displacement = kMove;
    const TilePlan plan = plan_tiles(m, options(), to);
    ASSERT_EQ(plan.tiles(), count);
    // Seven tiles do cut the strip: the end tiles hold less than all of it (two or three hold
    // it all, a halo being about 0.6 L here, but in their own layout: corners and padding).
    if (count == 7) {
      EXPECT_LT(extract_tile(m, plan, 0).halo_vertices + plan.core_begin[1], m.V.rows());
    }
    const Roughness tiled = compute_roughness_tiled(m, options(), to);
    EXPECT_TRUE(same_bytes(tiled.roughness, one.roughness)) << count << " tiles";
    EXPECT_TRUE(same_bytes(tiled.k_max, one.k_max)) << count;
    EXPECT_TRUE(same_bytes(tiled.kav, one.kav)) << count;
    EXPECT_TRUE(same_bytes(tiled.k_max_smoothed, one.k_max_smoothed)) << count;
    EXPECT_TRUE(same_bytes(tiled.kav_smoothed, one.kav_smoothed)) << count;
    EXPECT_EQ(tiled.curvature_radius, one.curvature_radius);
    EXPECT_EQ(tiled.mean_edge, one.mean_edge);
    EXPECT_EQ(tiled.max_displacement, one.max_displacement);
  }
}

// The test above is not vacuous: a halo much narrower than the derived one changes bits
// (the dependence reaches that far), and so does a tile normalised by its own box.
TEST(Tiles, ANarrowHaloChangesTheCores) {
  const TriMesh m = strip();
  const Roughness one = compute_roughness(m, options());
  TileOptions to;
  to.tiles = 7;
  to.displacement = kMove;
  to.width = 3 * options().scale;
  const Roughness tiled = compute_roughness_tiled(m, options(), to);
  EXPECT_GT(differing(tiled.kav_smoothed, one.kav_smoothed), 0);
  EXPECT_GT(differing(tiled.roughness, one.roughness), 0);
}

// A tile's stages compute only the traversal groups their core reads (Tile::depth): the run
// with the depths gives the core the bytes of the run over the whole tile, and it does skip
// work: the windows' means outside the core's groups, the curvatures outside the groups of
// depth 1 and the moves of the groups no pass reads are placeholders (zero), where the run
// over the whole tile computes them. (Which stage may skip what is the halo rule's proof;
// the tests above compare the cores with one run of the whole mesh.)
TEST(Tiles, EachStageComputesOnlyTheGroupsTheCoreReads) {
  const TriMesh m = strip();
  TileOptions to;
  to.tiles = 7;
  to.displacement = kMove;
  const TilePlan plan = plan_tiles(m, options(), to);
  const Tile t = extract_tile(m, plan, 3);
  std::vector<double> moved_all, moved;
  const Roughness all = compute_roughness_with_displacement(t.mesh, plan.options, &moved_all);
  const Roughness part = compute_roughness_with_displacement(t.mesh, plan.options, &moved, t.depth);
  const int passes = 2 * plan.options.smoothing.iterations;
  constexpr auto kLanes = static_cast<size_t>(detail::kGroup);
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  int64_t core = 0, means_skipped = 0, curvatures_skipped = 0, moves_skipped = 0;
  for (size_t g = 0; g * kLanes < t.depth.size(); ++g) {
    const size_t end = std::min(t.depth.size(), (g + 1) * kLanes);
    uint8_t group_depth = kUnneeded;
    for (size_t i = g * kLanes; i < end; ++i) group_depth = std::min(group_depth, t.depth[i]);
    for (size_t i = g * kLanes; i < end; ++i) {
      const auto v = static_cast<Eigen::Index>(i);
      if (t.core(i)) {
        ++core;
        ASSERT_TRUE(
            same(part.roughness[v], all.roughness[v]) && same(part.kav[v], all.kav[v]) &&
            same(part.kav_smoothed[v], all.kav_smoothed[v]) && same(part.k_max[v], all.k_max[v]) &&
            same(part.k_max_smoothed[v], all.k_max_smoothed[v]) && same(moved[i], moved_all[i]))
            << "core row " << i;
      }
      if (group_depth > 0) {
        ASSERT_EQ(part.kav[v], 0.0);
        ASSERT_EQ(part.kav_smoothed[v], 0.0);
        means_skipped += all.kav_smoothed[v] != 0;
      }
      if (group_depth > 1) {
        ASSERT_EQ(part.k_max[v], 0.0);
        ASSERT_EQ(part.k_max_smoothed[v], 0.0);
        curvatures_skipped += all.k_max[v] != 0;
      }
      if (group_depth > passes + 1) {
        ASSERT_EQ(moved[i], 0.0);
        moves_skipped += moved_all[i] != 0;
      }
    }
  }
  EXPECT_EQ(core, plan.core_begin[4] - plan.core_begin[3]);
  // Each kind of placeholder replaced real work on a good part of the tile.
  const auto rows = static_cast<int64_t>(t.depth.size());
  EXPECT_GT(means_skipped, rows / 2);
  EXPECT_GT(curvatures_skipped, rows / 4);
  EXPECT_GT(moves_skipped, rows / 50);
}

// The strip and, 0.4 L beside it, a row of 50 small triangles 0.02 L apart: the row's few
// vertices fill traversal groups of their own whose windows link along the row (centres
// closer than 2 (2 eps + l + 2D) ≈ 0.036 L may share a window vertex), as groups that
// straddle a jump of the Morton curve do on scanned meshes.
TriMesh strip_and_row() {
  TriMesh s = strip();
  constexpr int kRow = 50;
  TriMesh m;
  m.V.resize(s.V.rows() + 3 * kRow, 3);
  m.V.topRows(s.V.rows()) = s.V;
  m.F.resize(s.F.rows() + kRow, 3);
  m.F.topRows(s.F.rows()) = s.F;
  for (int i = 0; i < kRow; ++i) {
    const auto v = static_cast<int>(s.V.rows()) + 3 * i;
    m.V.row(v) << 0.02 * i, 0.4, 0;
    m.V.row(v + 1) << 0.02 * i + 0.0015, 0.4, 0.0003;
    m.V.row(v + 2) << 0.02 * i, 0.4015, 0.0001;
    m.F.row(s.F.rows() + i) << v, v + 1, v + 2;
  }
  return m;
}

// Spread groups cost their own tiles, not every tile: the derived halo (no width given) still
// cuts the strip, and every field keeps the bytes of one run. (With the old bound, 12 times
// the widest cluster of the whole mesh, every tile held the whole mesh.)
TEST(Tiles, SpreadGroupsKeepTheDerivedHaloLocalAndTheBytesOfOneRun) {
  const TriMesh m = strip_and_row();
  const Roughness one = compute_roughness(m, options());
  TileOptions to;
  to.tiles = 7;
  to.displacement = kMove;
  const TilePlan plan = plan_tiles(m, options(), to);
  // The row's vertices link into one cluster wider than a third of the strip.
  EXPECT_GT(plan.halo.group_extent, 0.3);
  int64_t held_less = 0;
  for (int k = 0; k < plan.tiles(); ++k)
    held_less +=
        extract_tile(m, plan, k).halo_vertices + plan.core_begin[k + 1] - plan.core_begin[k] <
        m.V.rows();
  EXPECT_GE(held_less, 4);
  const Roughness tiled = compute_roughness_tiled(m, options(), to);
  EXPECT_TRUE(same_bytes(tiled.roughness, one.roughness));
  EXPECT_TRUE(same_bytes(tiled.k_max, one.k_max));
  EXPECT_TRUE(same_bytes(tiled.kav, one.kav));
  EXPECT_TRUE(same_bytes(tiled.k_max_smoothed, one.k_max_smoothed));
  EXPECT_TRUE(same_bytes(tiled.kav_smoothed, one.kav_smoothed));
}

TEST(Tiles, OptionsTheTilesCannotReproduceAreRefused) {
  const TriMesh m = strip();
  RoughnessOptions o = options();
  o.radius_rule = RoughnessRadiusRule::AtLeastMeanEdge;
  EXPECT_THROW(plan_tiles(m, o), InvalidInput);
  o = options();
  o.path = RoughnessPath::Proxy;
  EXPECT_THROW(plan_tiles(m, o), InvalidInput);
}

// A displacement bound below the smoothing's real moves fails clearly instead of returning
// cores that may differ.
TEST(Tiles, ASmoothingMoveBeyondTheHaloIsReported) {
  const TriMesh m = strip();
  TileOptions to;
  to.tiles = 2;
  to.displacement = 1e-12;
  EXPECT_THROW(compute_roughness_tiled(m, options(), to), InvalidInput);
}

// The bytes extract_tile()'s tile would have on disk, written here plainly: the file layout
// of the tiles (head, positions, faces, global ids, core flags).
std::string tile_bytes(const Tile& t) {
  std::string out;
  auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  const int64_t head[2] = {t.mesh.V.rows(), t.mesh.F.rows()};
  put(head, sizeof head);
  put(t.mesh.V.data(), sizeof(double) * static_cast<size_t>(t.mesh.V.size()));
  put(t.mesh.F.data(), sizeof(int32_t) * static_cast<size_t>(t.mesh.F.size()));
  put(t.global_id.data(), sizeof(int64_t) * t.global_id.size());
  put(t.depth.data(), t.depth.size());
  return out;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace fs = std::filesystem;

// An empty directory of this process's own: helpers and CI jobs run this suite side by side on
// one machine, and a shared path in /tmp would let one run remove another's files.
fs::path fresh_directory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The streaming splitter writes the tiles of the in-memory planner byte for byte, from a binary
// PLY (streamed) and from an OFF (read whole), leaving no temporary behind: with no width given,
// the per-group halo (the rule over the cell files against the rule over the whole mesh), with a
// width given, the distance halo at that width.
TEST(TileFiles, TheStreamingSplitWritesTheTilesOfTheInMemoryPlan) {
  const fs::path dir = fresh_directory("asperity_tile_split");
  for (const char* name : {"strip.ply", "strip.off"}) {
    const std::string path = (dir / name).string();
    write_mesh(path, strip());
    const TriMesh m = read_mesh(path);  // the positions as the file holds them
    for (const int count : {2, 3, 7, -3}) {
      TileOptions to;
      to.tiles = std::abs(count);
      to.displacement = kMove;
      if (count < 0) to.width = 5 * options().scale;
      const std::string d = (dir / ("d" + std::to_string(count))).string();
      fs::remove_all(d);
      ASSERT_EQ(split_to_directory(path, d, options(), to), std::abs(count));
      const TilePlan plan = plan_tiles(m, options(), to);
      ASSERT_EQ(plan.per_group, count > 0);
      int cut = 0;  // tiles holding less than the whole strip
      for (int k = 0; k < plan.tiles(); ++k) {
        const Tile t = extract_tile(m, plan, k);
        cut += t.halo_vertices + plan.core_begin[k + 1] - plan.core_begin[k] < m.V.rows();
        EXPECT_TRUE(file_bytes(d + "/tile_" + std::to_string(k) + ".bin") == tile_bytes(t))
            << name << ", " << count << " tiles, tile " << k;
      }
      // Seven per-group tiles do cut the strip: the two at its ends at least.
      if (count == 7) {
        EXPECT_GE(cut, 2);
      }
      EXPECT_EQ(file_bytes(d + "/faces.bin"),
                std::string(reinterpret_cast<const char*>(m.F.data()),
                            sizeof(int32_t) * static_cast<size_t>(m.F.size())));
      for (const auto& e : fs::directory_iterator(d))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    }
  }
  fs::remove_all(dir);
}

// The streamed per-group tiles of a mesh whose groups spread (the strip and the row beside it)
// are the planner's, byte for byte, and stitched they give the bytes of one run: the row's
// wide clusters reach cells far from the core, which the splitter reads only there.
TEST(TileFiles, StreamedPerGroupTilesOfSpreadGroupsStitchToTheBytesOfOneRun) {
  const fs::path dir = fresh_directory("asperity_tile_spread");
  const std::string path = (dir / "spread.ply").string(), d = (dir / "d").string();
  write_mesh(path, strip_and_row());
  const TriMesh m = read_mesh(path);
  const Roughness one = compute_roughness(m, options());
  TileOptions to;
  to.tiles = 7;
  to.displacement = kMove;
  ASSERT_EQ(split_to_directory(path, d, options(), to), 7);
  const TilePlan plan = plan_tiles(m, options(), to);
  for (int k = 0; k < plan.tiles(); ++k)
    EXPECT_TRUE(file_bytes(d + "/tile_" + std::to_string(k) + ".bin") ==
                tile_bytes(extract_tile(m, plan, k)))
        << "tile " << k;
  for (int k = 0; k < 7; ++k) run_tile_file(d, k);
  stitch_directory(d, (dir / "map.ply").string());
  const TriMesh back = read_mesh((dir / "map.ply").string());
  ASSERT_EQ(back.V.rows(), m.V.rows());
  // Each record of the stitched PLY (x, y, z and the five fields, doubles) against the fields
  // of the one run, bit for bit.
  const std::string bytes = file_bytes((dir / "map.ply").string());
  const size_t body = bytes.find("end_header\n") + 11;
  int64_t differ = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    double rec[8];
    std::memcpy(rec, bytes.data() + body + 64 * static_cast<size_t>(v), sizeof rec);
    const double want[5] = {one.roughness[v], one.k_max[v], one.kav[v], one.k_max_smoothed[v],
                            one.kav_smoothed[v]};
    differ += std::memcmp(rec + 3, want, sizeof want) != 0;
  }
  EXPECT_EQ(differ, 0);
  fs::remove_all(dir);
}

// A directory that holds a split is resumed for the same request only: another option,
// another tile count or a changed input file is refused (a stale split would stitch the map
// of something else), and the same request leaves every file as it was.
TEST(TileFiles, ADirectoryOfAnotherRequestIsRefusedAndTheSameOneResumed) {
  const fs::path dir = fresh_directory("asperity_tile_request");
  const std::string path = (dir / "strip.ply").string(), d = (dir / "tiles").string();
  write_mesh(path, strip());
  TileOptions to;
  to.tiles = 2;
  to.displacement = kMove;
  ASSERT_EQ(split_to_directory(path, d, options(), to), 2);
  const auto manifest = file_bytes(d + "/manifest.txt");
  const auto tile_time = fs::last_write_time(d + "/tile_0.bin");
  EXPECT_EQ(split_to_directory(path, d, options(), to), 2);
  EXPECT_EQ(file_bytes(d + "/manifest.txt"), manifest);
  EXPECT_EQ(fs::last_write_time(d + "/tile_0.bin"), tile_time);

  auto refused = [&](const RoughnessOptions& o, const TileOptions& t, const std::string& key) {
    try {
      split_to_directory(path, d, o, t);
      ADD_FAILURE() << "a split of another request (" << key << ") was resumed";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  RoughnessOptions other = options();
  other.scale *= 1.5;
  refused(other, to, "request_scale");
  TileOptions three = to;
  three.tiles = 3;
  refused(options(), three, "request_tiles");
  // The same path, another mesh of the same size (one vertex moved), written later.
  TriMesh moved = strip();
  moved.V(0, 2) += 1e-3;
  write_mesh(path, moved);
  fs::last_write_time(path, tile_time + std::chrono::seconds(5));
  refused(options(), to, "request_input_mtime_ns");
  EXPECT_EQ(file_bytes(d + "/manifest.txt"), manifest);  // nothing of the old split was touched
  fs::remove_all(dir);
}

// A PLY the streaming reader must read as read_mesh() does: float positions with an extra
// property, a vertex element after the faces, quads (fanned), an extra face property.
TEST(TileFiles, AnUnusualBinaryPlyIsStreamedAsReadMeshReadsIt) {
  const fs::path dir = fresh_directory("asperity_tile_ply");
  const TriMesh s = strip();
  constexpr int nx = 700, ny = 21;
  std::ofstream out(dir / "quads.ply", std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment quads\nelement face " << (nx - 1) * (ny - 1)
      << "\nproperty uchar flags\nproperty list uchar uint vertex_indices\nelement vertex "
      << nx * ny << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nend_header\n";
  for (int i = 0; i + 1 < nx; ++i)
    for (int j = 0; j + 1 < ny; ++j) {
      const uint8_t head[2] = {7, 4};
      const uint32_t q[4] = {
          static_cast<uint32_t>(i * ny + j), static_cast<uint32_t>((i + 1) * ny + j),
          static_cast<uint32_t>((i + 1) * ny + j + 1), static_cast<uint32_t>(i * ny + j + 1)};
      out.write(reinterpret_cast<const char*>(head), 2);
      out.write(reinterpret_cast<const char*>(q), sizeof q);
    }
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    const float p[3] = {static_cast<float>(s.V(v, 0)), static_cast<float>(s.V(v, 1)),
                        static_cast<float>(s.V(v, 2))};
    out.write(reinterpret_cast<const char*>(p), sizeof p);
    out.put('\x10');
  }
  out.close();
  const std::string path = (dir / "quads.ply").string();
  const TriMesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 2 * (nx - 1) * (ny - 1));
  TileOptions to;
  to.tiles = 3;
  to.displacement = kMove;
  ASSERT_EQ(split_to_directory(path, (dir / "d").string(), options(), to), 3);
  // The splitter's default halo, per group (see the test above).
  const TilePlan plan = plan_tiles(m, options(), to);
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(file_bytes((dir / "d" / ("tile_" + std::to_string(k) + ".bin")).string()) ==
                tile_bytes(extract_tile(m, plan, k)))
        << "tile " << k;
  // A face naming a vertex that is not there: the error read_mesh gives.
  {
    std::ofstream bad(dir / "bad.ply", std::ios::binary);
    bad << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
           "property double y\nproperty double z\nelement face 1\n"
           "property list uchar int vertex_indices\nend_header\n";
    const double p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    bad.write(reinterpret_cast<const char*>(p), sizeof p);
    const int32_t f[3] = {0, 1, 3};
    bad.put(3);
    bad.write(reinterpret_cast<const char*>(f), sizeof f);
  }
  const std::string bad = (dir / "bad.ply").string();
  std::string streamed, whole;
  try {
    split_to_directory(bad, (dir / "b").string(), options(), to);
  } catch (const FormatError& e) {
    streamed = e.what();
  }
  try {
    read_mesh(bad);
  } catch (const FormatError& e) {
    whole = e.what();
  }
  EXPECT_FALSE(whole.empty());
  EXPECT_EQ(streamed, whole);
  // Truncated: a one-line error, as read_mesh gives, not a crash or a short mesh.
  fs::resize_file(dir / "quads.ply", fs::file_size(dir / "quads.ply") - 100);
  EXPECT_THROW(split_to_directory(path, (dir / "e").string(), options(), to), FormatError);
  fs::remove_all(dir);
}

#ifdef ASPERITY_CLI
// Peak memory of a child `asperity ARGS` (ru_maxrss, bytes; it counts the memory of this
// process at the fork too, the same for every call).
int64_t peak_rss_of(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(ASPERITY_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stderr);
    ::execv(ASPERITY_CLI, argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << args[0] << " " << args[1];
  return static_cast<int64_t>(usage.ru_maxrss) * 1024;
}

// A flat grid strip of nx x 40 unit squares with a little relief.
TriMesh grid(int nx) {
  constexpr int ny = 40;
  TriMesh m;
  m.V.resize(nx * ny, 3);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) m.V.row(i * ny + j) << i, j, 0.1 * std::sin(0.3 * i + 0.2 * j);
  m.F.resize(2 * (nx - 1) * (ny - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < nx; ++i)
    for (int j = 0; j + 1 < ny; ++j) {
      const int a = i * ny + j, b = a + ny;
      m.F.row(f++) << a, b, b + 1;
      m.F.row(f++) << a, b + 1, a + 1;
    }
  return m;
}

// For a fixed tile size (cores of 16384 vertices and a halo of 20 grid steps, or the per-group
// halo with cores of 65536), the peak memory of the splitter and of the stitcher does not grow
// with the mesh: 4x the vertices (720K more) add less than 16 MB, where reading the mesh whole
// (`asperity info`) adds more than 40 MB (about 60 B per vertex).
TEST(TileFiles, SplitAndStitchMemoryDoesNotGrowWithTheMesh) {
#if defined(__SANITIZE_ADDRESS__)
  // Under ASan freed blocks wait in a quarantine (up to 256 MB) and every allocation gets
  // shadow memory, so the children's peak RSS grows with what they allocated over time, not
  // with what they hold: the bound measured here is the optimised build's (make test).
  GTEST_SKIP() << "peak memory is not measurable under AddressSanitizer";
#endif
  const fs::path dir = fresh_directory("asperity_tile_memory");
  int64_t split[2], derived[2], stitch[2], whole[2];
  int64_t vertices[2];
  for (const int size : {0, 1}) {
    const int nx = size == 0 ? 6000 : 24000;
    const std::string mesh = (dir / "grid.ply").string(), d = (dir / "d").string();
    fs::remove_all(d);
    fs::remove_all(d + "_derived");
    vertices[size] = static_cast<int64_t>(nx) * 40;
    // Written by a child: a child inherits the peak memory of the process it is forked from,
    // so this one never holds the mesh.
    if (const pid_t pid = ::fork(); pid == 0) {
      write_mesh(mesh, grid(nx));
      ::_exit(0);
    } else {
      ::waitpid(pid, nullptr, 0);
    }
    whole[size] = peak_rss_of({"info", mesh});
    const double L = nx - 1;
    split[size] =
        peak_rss_of({"tile", "split", mesh, "--dir", d, "--tile-vertices", "16384", "--scale",
                     std::to_string(2 / L), "--width", std::to_string(20 / L), "--quiet"});
    // The per-group halo (no width): the rule reads the cells it reaches from files (cores of
    // 65536 here: fewer tiles, the same test in less time).
    derived[size] = peak_rss_of({"tile", "split", mesh, "--dir", d + "_derived", "--tile-vertices",
                                 "65536", "--scale", std::to_string(2 / L), "--quiet"});
    // Results written here (fields made of the vertex id), one per tile, each tile taking
    // every n-th vertex: the stitcher merges any partition of the vertices.
    const int n = tile_count(d);
    for (int k = 0; k < n; ++k) {
      std::ofstream r(d + "/result_" + std::to_string(k) + ".bin", std::ios::binary);
      const int64_t count = (vertices[size] - k + n - 1) / n;
      const double moved = 0;
      r.write(reinterpret_cast<const char*>(&count), 8);
      r.write(reinterpret_cast<const char*>(&moved), 8);
      for (int64_t v = k; v < vertices[size]; v += n) {
        double rec[9] = {0, 0, 0, 0, 0.5 * static_cast<double>(v), 1, 2, 3, 0.25};
        std::memcpy(rec, &v, 8);
        r.write(reinterpret_cast<const char*>(rec), sizeof rec);
      }
    }
    stitch[size] = peak_rss_of({"tile", "stitch", d, "-o", (dir / "map.csv").string()});
    // The stitched CSV is in input order, vertex v holding the fields made of v.
    std::ifstream csv(dir / "map.csv");
    std::string line;
    std::getline(csv, line);
    int64_t rows = 0;
    bool ordered = true;
    while (std::getline(csv, line)) {
      char want[64];
      std::snprintf(want, sizeof want, "%lld,%.9g,1,2,0.25", static_cast<long long>(rows),
                    0.5 * static_cast<double>(rows));
      ordered &= line == want;
      ++rows;
    }
    EXPECT_TRUE(ordered);
    EXPECT_EQ(rows, vertices[size]);
  }
  constexpr int64_t MB = 1 << 20;
  EXPECT_GT(whole[1] - whole[0], 40 * MB) << "the whole-mesh reference";
  EXPECT_LT(split[1] - split[0], 16 * MB) << split[0] / MB << " MB, " << split[1] / MB << " MB";
  EXPECT_LT(derived[1] - derived[0], 16 * MB) << derived[0] / MB << " MB, " << derived[1] / MB;
  EXPECT_LT(stitch[1] - stitch[0], 16 * MB) << stitch[0] / MB << " MB, " << stitch[1] / MB;
  std::printf(
      "peak RSS (MB) at %lld / %lld vertices: split %lld / %lld, per group %lld / %lld, stitch "
      "%lld / %lld, info %lld / %lld\n",
      static_cast<long long>(vertices[0]), static_cast<long long>(vertices[1]),
      static_cast<long long>(split[0] / MB), static_cast<long long>(split[1] / MB),
      static_cast<long long>(derived[0] / MB), static_cast<long long>(derived[1] / MB),
      static_cast<long long>(stitch[0] / MB), static_cast<long long>(stitch[1] / MB),
      static_cast<long long>(whole[0] / MB), static_cast<long long>(whole[1] / MB));
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace asperity::tiles
