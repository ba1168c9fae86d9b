#include "asperity/tiles/tiles.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "core/spatial_order.h"
#include "tiles/halo_rule.h"
#include "tiles/tiles_detail.h"

namespace asperity::tiles {
namespace detail {

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return std::sqrt(x * x + y * y + z * z);
}

// The linked clusters of a traversal group: members linked when closer than `link` (two
// windows that far apart can share a vertex). The order in which a lane sums its window
// follows every lane its window touches, so a lane's bits depend on its cluster's windows,
// not on the rest of its group. Returns the widest cluster (largest distance within one).
double cluster_extent(const std::array<double, 3>* p, int m, double L, double link,
                      int32_t* first) {
  double widest = 0;
  std::array<int, kGroup> parent{};
  std::iota(parent.begin(), parent.begin() + m, 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      if (distance(p[i], p[j]) / L <= link) {
        const int a = find(i), b = find(j);
        parent[std::max(a, b)] = std::min(a, b);  // a root stays its cluster's first member
      }
  for (int i = 0; i < m; ++i) {
    if (first != nullptr) first[i] = find(i);
    for (int j = i + 1; j < m; ++j)
      if (find(i) == find(j)) widest = std::max(widest, distance(p[i], p[j]) / L);
  }
  return widest;
}

void check_tileable(const RoughnessOptions& options, const TileOptions& to) {
  validate(options);
  if (options.path != RoughnessPath::Exact)
    throw InvalidInput(
        "tiles: only the exact path can be tiled (the proxy is built on the whole mesh)");
  if (options.radius_rule == RoughnessRadiusRule::AtLeastMeanEdge)
    throw InvalidInput(
        "tiles: the radius rule 'auto' follows the whole mesh's mean edge; use 'scale' or 'fixed'");
  if (to.tiles < 0 || (to.tiles == 0 && to.core_vertices < 1))
    throw InvalidInput("tiles: the tile count or the core size must be positive");
}

Halo halo_terms(const RoughnessOptions& resolved, const TileOptions& to) {
  Halo h;
  h.eps = resolved.scale;
  h.rho = resolved.radius_rule == RoughnessRadiusRule::HalfScale ? h.eps / 2
                                                                 : resolved.curvature_radius;
  h.passes = 2 * resolved.smoothing.iterations;
  h.displacement = to.displacement >= 0 ? to.displacement : 0.25 * h.eps;
  return h;
}

std::vector<Stage> stages(const Halo& h) {
  std::vector<Stage> s = {{2 * h.eps + 2 * h.displacement, 1}, {h.rho + 2 * h.displacement, 2}};
  for (int i = 0; i < h.passes; ++i) s.push_back({h.eps + 2 * h.displacement, 1});
  return s;
}

double group_link(const Halo& h) {
  double reach = 0;
  for (const Stage& s : stages(h)) reach = std::max(reach, s.ball + s.rings * h.longest_edge);
  return 2 * reach;
}

std::vector<int64_t> core_begins(int64_t n, const TileOptions& to) {
  int64_t core = to.tiles > 0 ? (n + to.tiles - 1) / to.tiles : to.core_vertices;
  core = std::max<int64_t>(kGroup, (core + kGroup - 1) / kGroup * kGroup);
  std::vector<int64_t> begin;
  for (int64_t b = 0; b < n; b += core) begin.push_back(b);
  begin.push_back(n);
  return begin;
}

}  // namespace detail
namespace {

using detail::kGroup;

std::array<double, 3> at(const TriMesh& mesh, int32_t v) {
  return {mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)};
}

// The linked clusters of every traversal group: cluster[rank] = the rank of its cluster's
// first member. Returns the widest cluster, for the manifest.
double group_clusters(const TriMesh& mesh, const std::vector<int32_t>& order, double L, double link,
                      std::vector<int32_t>& cluster) {
  const auto n = static_cast<int64_t>(order.size());
  cluster.assign(static_cast<size_t>(n), 0);
  double widest = 0;
  std::array<std::array<double, 3>, kGroup> p{};
  std::array<int32_t, kGroup> first{};
  for (int64_t begin = 0; begin < n; begin += kGroup) {
    const int m = static_cast<int>(std::min(kGroup, n - begin));
    for (int i = 0; i < m; ++i) p[i] = at(mesh, order[static_cast<size_t>(begin + i)]);
    widest = std::max(widest, detail::cluster_extent(p.data(), m, L, link, first.data()));
    for (int i = 0; i < m; ++i)
      cluster[static_cast<size_t>(begin + i)] = static_cast<int32_t>(begin + first[i]);
  }
  return widest;
}

using detail::cell_key, detail::Stage, detail::stages;

// The per-group rule's view of a mesh in memory (halo_rule.h): positions, the cells of the
// rule and the faces of each vertex, by rank.
class MeshSource {
 public:
  MeshSource(const TriMesh& mesh, const TilePlan& plan, double side)
      : cluster_(plan.cluster), position_(static_cast<size_t>(plan.vertices)) {
    const auto n = static_cast<size_t>(plan.vertices);
    for (size_t r = 0; r < n; ++r) position_[r] = at(mesh, plan.order[r]);
    // Compressed rows: the ranks of each occupied cell, the faces of each rank.
    auto rows = [](size_t count, const std::vector<int32_t>& key, std::vector<int64_t>& first,
                   std::vector<int32_t>& items, auto item) {
      first.assign(count + 1, 0);
      for (const int32_t k : key) ++first[static_cast<size_t>(k) + 1];
      std::partial_sum(first.begin(), first.end(), first.begin());
      std::vector<int64_t> next(first.begin(), first.end() - 1);
      items.resize(key.size());
      for (size_t i = 0; i < key.size(); ++i)
        items[static_cast<size_t>(next[static_cast<size_t>(key[i])]++)] = item(i);
    };
    std::vector<int32_t> cell_of(n);
    for (size_t r = 0; r < n; ++r) {
      const auto c = detail::cell_of(position_[r].data(), plan.box, side);
      const auto it = id_.try_emplace(cell_key(c[0], c[1], c[2]), static_cast<int32_t>(id_.size()));
      cell_of[r] = it.first->second;
    }
    rows(id_.size(), cell_of, first_, members_, [](size_t i) { return static_cast<int32_t>(i); });
    std::vector<int32_t> rank(n);
    for (size_t r = 0; r < n; ++r)
      rank[static_cast<size_t>(plan.order[r])] = static_cast<int32_t>(r);
    corner_.resize(3 * static_cast<size_t>(mesh.F.rows()));
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int j = 0; j < 3; ++j)
        corner_[static_cast<size_t>(3 * f + j)] = rank[static_cast<size_t>(mesh.F(f, j))];
    rows(n, corner_, face_first_, faces_, [](size_t i) { return static_cast<int32_t>(i / 3); });
  }
  const detail::Point& position(int64_t r) const { return position_[static_cast<size_t>(r)]; }
  int64_t cluster(int64_t r) const { return cluster_[static_cast<size_t>(r)]; }
  template <class Fn>
  bool cell(const std::array<int64_t, 3>& c, Fn fn) const {
    const auto it = id_.find(cell_key(c[0], c[1], c[2]));
    if (it == id_.end()) return false;
    const auto y = static_cast<size_t>(it->second);
    for (int64_t i = first_[y]; i < first_[y + 1]; ++i) {
      const int32_t r = members_[static_cast<size_t>(i)];
      fn(int64_t{r}, position_[static_cast<size_t>(r)]);
    }
    return true;
  }
  template <class Fn>
  void faces(int64_t r, Fn fn) const {
    for (int64_t i = face_first_[static_cast<size_t>(r)];
         i < face_first_[static_cast<size_t>(r) + 1]; ++i)
      fn(&corner_[3 * static_cast<size_t>(faces_[static_cast<size_t>(i)])]);
  }

 private:
  const std::vector<int32_t>& cluster_;
  std::vector<detail::Point> position_;
  std::unordered_map<uint64_t, int32_t> id_;
  std::vector<int64_t> first_, face_first_;
  std::vector<int32_t> members_, corner_, faces_;
};

// By rank: the depth of each vertex tile [begin, end) must hold at its true position
// (halo_rule.h), kUnneeded for the others.
std::vector<uint8_t> needed_ranks(const TriMesh& mesh, const TilePlan& plan, int64_t begin,
                                  int64_t end) {
  double edges = 0;  // in face order, as the streaming splitter sums them
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int j = 0; j < 3; ++j)
      edges += detail::distance(at(mesh, mesh.F(f, j)), at(mesh, mesh.F(f, (j + 1) % 3)));
  const double side = detail::rule_cell_side(plan.halo, plan.box.max_side(), edges, mesh.F.rows());
  MeshSource src(mesh, plan, side);
  std::vector<uint8_t> need(static_cast<size_t>(plan.vertices), kUnneeded);
  for (const detail::Needed& r :
       detail::rule_needed(src, plan.halo, plan.box, side, plan.vertices, begin, end))
    need[static_cast<size_t>(r.rank())] = r.depth();
  return need;
}

}  // namespace

double halo_width(const Halo& h) {
  double H = 0;
  for (const Stage& s : stages(h)) H += s.ball + s.rings * h.longest_edge;
  return H;
}

TilePlan plan_tiles(const TriMesh& mesh, const RoughnessOptions& options, const TileOptions& to) {
  detail::check_tileable(options, to);
  TilePlan plan;
  plan.options = options;
  if (options.auto_scale) {
    plan.options.scale = suggest_scale(mesh).scale;
    plan.options.auto_scale = false;
  }
  plan.vertices = mesh.V.rows();
  plan.faces = mesh.F.rows();
  plan.box = bounding_box(mesh);
  plan.order = asperity::detail::spatial_order(mesh.V, plan.box);
  const double L = plan.box.max_side();
  if (!(L > 0)) throw InvalidInput("tiles: the mesh has a zero bounding box");

  Halo& h = plan.halo;
  h = detail::halo_terms(plan.options, to);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      h.longest_edge =
          std::max(h.longest_edge,
                   detail::distance(at(mesh, mesh.F(f, k)), at(mesh, mesh.F(f, (k + 1) % 3))) / L);
  h.group_extent = group_clusters(mesh, plan.order, L, detail::group_link(h), plan.cluster);
  h.width = to.width > 0 ? to.width : halo_width(h);
  plan.per_group = to.width <= 0;
  plan.core_begin = detail::core_begins(plan.vertices, to);
  return plan;
}

Tile extract_tile(const TriMesh& mesh, const TilePlan& plan, int k) {
  if (k < 0 || k >= plan.tiles()) throw InvalidInput("tiles: no tile " + std::to_string(k));
  const int64_t begin = plan.core_begin[static_cast<size_t>(k)];
  const int64_t end = plan.core_begin[static_cast<size_t>(k) + 1];
  const int64_t n = plan.vertices;
  const double L = plan.box.max_side();
  std::vector<uint8_t> in;  // by rank: the depth, kUnneeded outside the tile
  if (plan.per_group) {
    in = needed_ranks(mesh, plan, begin, end);
  } else {
    // A given width: every vertex within H of a core vertex. Cells of side H/4: such a
    // vertex lies in a cell at most 5 cells away from the core vertex's cell along each axis.
    const double side = plan.halo.width * L / 4;
    auto cell = [&](int32_t v) { return detail::cell_of(mesh.V.row(v).data(), plan.box, side); };
    std::unordered_set<uint64_t> core_cells, near;
    using detail::kReach;
    for (int64_t r = begin; r < end; ++r) {
      const auto c = cell(plan.order[static_cast<size_t>(r)]);
      if (!core_cells.insert(cell_key(c[0], c[1], c[2])).second) continue;
      for (int64_t dx = -kReach; dx <= kReach; ++dx)
        for (int64_t dy = -kReach; dy <= kReach; ++dy)
          for (int64_t dz = -kReach; dz <= kReach; ++dz)
            near.insert(cell_key(c[0] + dx, c[1] + dy, c[2] + dz));
    }
    in.assign(static_cast<size_t>(n), kUnneeded);
    for (int64_t r = 0; r < n; ++r) {
      const auto c = cell(plan.order[static_cast<size_t>(r)]);
      if (near.count(cell_key(c[0], c[1], c[2])) != 0)
        in[static_cast<size_t>(r)] = r >= begin && r < end ? 0 : 1;
    }
  }
  std::vector<int64_t> groups;
  for (int64_t r = 0; r < n; ++r)
    if (in[static_cast<size_t>(r)] != kUnneeded && (groups.empty() || groups.back() != r / kGroup))
      groups.push_back(r / kGroup);

  // The layout: 64 vertices at the box's min corner (a group of their own, first in the
  // tile's Morton order), every group present whole, one vertex at the max corner (last).
  // bounding_box() counts only the vertices of faces: one thin face joins the max corner to
  // the first two (the second 1e-9 L from the min, still Morton code 0).
  Tile t;
  std::vector<int32_t> local(static_cast<size_t>(n), -1);  // input vertex -> tile vertex
  std::vector<Eigen::RowVector3d> pos;
  for (int64_t i = 0; i < kGroup; ++i) {
    pos.push_back(plan.box.min.transpose());
    if (i == 1) pos.back()[0] += 1e-9 * L;
    t.global_id.push_back(-1);
    t.depth.push_back(kUnneeded);
  }
  for (const int64_t g : groups)
    for (int64_t r = g * kGroup; r < std::min(n, (g + 1) * kGroup); ++r) {
      const int32_t v = plan.order[static_cast<size_t>(r)];
      pos.push_back(mesh.V.row(v));
      const uint8_t depth = in[static_cast<size_t>(r)];
      const bool real = depth != kUnneeded;
      if (real) local[static_cast<size_t>(v)] = static_cast<int32_t>(t.global_id.size());
      t.global_id.push_back(real ? v : -1);
      t.depth.push_back(depth);
      t.halo_vertices += real && depth != 0;
    }
  pos.push_back(plan.box.max.transpose());
  t.global_id.push_back(-1);
  t.depth.push_back(kUnneeded);
  t.mesh.V.resize(static_cast<Eigen::Index>(pos.size()), 3);
  for (size_t i = 0; i < pos.size(); ++i) t.mesh.V.row(static_cast<Eigen::Index>(i)) = pos[i];
  std::vector<std::array<int32_t, 3>> faces;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int32_t a = local[static_cast<size_t>(mesh.F(f, 0))];
    const int32_t b = local[static_cast<size_t>(mesh.F(f, 1))];
    const int32_t c = local[static_cast<size_t>(mesh.F(f, 2))];
    if (a >= 0 && b >= 0 && c >= 0) faces.push_back({a, b, c});
  }
  faces.push_back({0, 1, static_cast<int32_t>(pos.size() - 1)});
  t.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int j = 0; j < 3; ++j) t.mesh.F(static_cast<Eigen::Index>(f), j) = faces[f][j];
  return t;
}

TileResult compute_tile(const Tile& tile, const TilePlan& plan) {
  RoughnessOptions o = plan.options;
  o.progress = {};
  std::vector<double> moved;
  const Roughness r = compute_roughness_with_displacement(tile.mesh, o, &moved, tile.depth);
  // The cores' moves are exact (one run's bits), and the cores cover the mesh: together the
  // tiles check the largest move of the whole mesh against the allowance.
  TileResult out;
  for (size_t i = 0; i < tile.depth.size(); ++i)
    if (tile.core(i) && i < moved.size())
      out.max_displacement = std::max(out.max_displacement, moved[i]);
  if (out.max_displacement > plan.halo.displacement)
    throw InvalidInput("tiles: the smoothing moved a vertex by " +
                       std::to_string(out.max_displacement) + " L, more than the " +
                       std::to_string(plan.halo.displacement) +
                       " L the halo allows for; split again with a larger displacement");
  out.flipped_faces_fraction = r.flipped_faces_fraction;
  out.curvature_radius = r.curvature_radius;
  std::vector<std::pair<int64_t, int64_t>> ids;  // (input vertex, tile vertex)
  for (size_t i = 0; i < tile.global_id.size(); ++i)
    if (tile.core(i)) ids.emplace_back(tile.global_id[i], static_cast<int64_t>(i));
  std::sort(ids.begin(), ids.end());
  for (const auto& [g, i] : ids) {
    out.global_id.push_back(g);
    for (const Eigen::VectorXd* f :
         {&r.roughness, &r.k_max, &r.kav, &r.k_max_smoothed, &r.kav_smoothed})
      out.fields.push_back((*f)[i]);
  }
  return out;
}

Roughness compute_roughness_tiled(const TriMesh& mesh, const RoughnessOptions& options,
                                  const TileOptions& tile_options) {
  const TilePlan plan = plan_tiles(mesh, options, tile_options);
  Roughness r;
  const auto n = static_cast<Eigen::Index>(plan.vertices);
  for (Eigen::VectorXd* f : {&r.roughness, &r.k_max, &r.kav, &r.k_max_smoothed, &r.kav_smoothed})
    f->setZero(n);
  r.scale = plan.options.scale;
  // The scale suggestion as one run forms it: on the unit-box positions in spatial order.
  ScaleSuggestion s;
  {
    TriMesh unit;
    unit.V = unit_box_positions(mesh.V, plan.box, plan.order);
    std::vector<int32_t> rank(plan.order.size());
    for (size_t i = 0; i < rank.size(); ++i)
      rank[static_cast<size_t>(plan.order[i])] = static_cast<int32_t>(i);
    unit.F.resize(mesh.F.rows(), 3);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int j = 0; j < 3; ++j) unit.F(f, j) = rank[static_cast<size_t>(mesh.F(f, j))];
    s = suggest_scale(unit.V, build_adjacency(unit));
  }
  r.mean_edge = s.mean_edge;
  r.suggested_scale = s.scale;
  r.scale_auto = options.auto_scale;
  r.windows_below_ring =
      options.radius_rule == RoughnessRadiusRule::HalfScale && r.mean_edge > 2 * r.scale;
  double flipped = 0;
  for (int k = 0; k < plan.tiles(); ++k) {
    const TileResult t = compute_tile(extract_tile(mesh, plan, k), plan);
    for (size_t i = 0; i < t.global_id.size(); ++i) {
      const auto v = static_cast<Eigen::Index>(t.global_id[i]);
      r.roughness[v] = t.fields[kTileFields * i];
      r.k_max[v] = t.fields[kTileFields * i + 1];
      r.kav[v] = t.fields[kTileFields * i + 2];
      r.k_max_smoothed[v] = t.fields[kTileFields * i + 3];
      r.kav_smoothed[v] = t.fields[kTileFields * i + 4];
    }
    r.max_displacement = std::max(r.max_displacement, t.max_displacement);
    r.curvature_radius = t.curvature_radius;
    flipped += t.flipped_faces_fraction * static_cast<double>(t.global_id.size());
  }
  r.flipped_faces_fraction = flipped / static_cast<double>(std::max<int64_t>(1, plan.vertices));
  return r;
}

}  // namespace asperity::tiles
