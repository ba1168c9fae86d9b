#include "asperity/tiles/tiles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "asperity/core/errors.h"
#include "shapes.h"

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

}  // namespace
}  // namespace asperity::tiles
