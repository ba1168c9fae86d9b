#include "asperity/core/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/toolkit.h"
#include "core/huge_pages.h"
#include "core/parallel.h"
#include "core/union_find.h"

namespace asperity {

BoundingBox bounding_box(const TriMesh& mesh) {
  detail::count_bounding_box();
  BoundingBox box;
  const auto nv = mesh.V.rows();
  if (nv == 0) return box;
  const std::vector<uint8_t> used =
      mesh.F.rows() == 0 ? std::vector<uint8_t>(static_cast<size_t>(nv), 1) : referenced_mask(mesh);
  box.min.setConstant(std::numeric_limits<double>::infinity());
  box.max.setConstant(-std::numeric_limits<double>::infinity());
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    box.min = box.min.cwiseMin(mesh.V.row(v).transpose());
    box.max = box.max.cwiseMax(mesh.V.row(v).transpose());
  }
  return box;
}

BoundingBox require_valid(const TriMesh& mesh) {
  const auto nv = mesh.V.rows();
  if (mesh.F.rows() == 0) throw InvalidInput("empty mesh: no faces");
  // On the threads: parallel_for rethrows the error of the lowest vertex, then face.
  detail::parallel_for(detail::Threads{}, nv, [&](int64_t v) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(mesh.V(v, k))) {
        std::ostringstream msg;
        msg << "non-finite coordinate at vertex " << v << " (" << mesh.V(v, 0) << ' '
            << mesh.V(v, 1) << ' ' << mesh.V(v, 2) << ')';
        throw InvalidInput(msg.str());
      }
  });
  detail::parallel_for(detail::Threads{}, mesh.F.rows(), [&](int64_t f) {
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= nv) {
        std::ostringstream msg;
        msg << "face " << f << " has vertex index " << mesh.F(f, k) << " out of range [0, " << nv
            << ')';
        throw InvalidInput(msg.str());
      }
  });
  const BoundingBox box = bounding_box(mesh);
  for (int k = 0; k < 3; ++k) {
    if (std::isfinite(box.max[k] - box.min[k])) continue;
    // The side overflows: name the vertices at both ends of it.
    Eigen::Index lo = -1, hi = -1;
    const std::vector<uint8_t> used = referenced_mask(mesh);
    for (Eigen::Index v = 0; v < nv; ++v) {
      if (!used[static_cast<size_t>(v)]) continue;
      if (lo < 0 && mesh.V(v, k) == box.min[k]) lo = v;
      if (hi < 0 && mesh.V(v, k) == box.max[k]) hi = v;
    }
    std::ostringstream msg;
    msg.precision(17);
    msg << "coordinates out of range: the bounding box side along "
        << "xyz"[k] << " from vertex " << lo << " (" << box.min[k] << ") to vertex " << hi << " ("
        << box.max[k] << ") exceeds the double range";
    throw InvalidInput(msg.str());
  }
  const double L = box.max_side();
  if (!(L > 0)) throw InvalidInput("degenerate mesh: all referenced vertices coincide (L = 0)");
  if (L < std::numeric_limits<double>::min()) {
    std::ostringstream msg;
    msg << "mesh too small: L = " << L
        << " is below the smallest normal double (2.2e-308), lengths relative to it are lost";
    throw InvalidInput(msg.str());
  }
  return box;
}

void require_manifold(const MeshReport& r, const std::string& what, const std::string& why) {
  if (r.non_manifold_edges || r.non_manifold_vertices)
    throw InvalidInput(what + ": non-manifold mesh (" + std::to_string(r.non_manifold_edges) +
                       " edges, " + std::to_string(r.non_manifold_vertices) + " vertices); " + why);
}

MeshReport analyze(const TriMesh& mesh) {
  return analyze(mesh, bounding_box(mesh), build_adjacency(mesh), {});
}

MeshReport analyze(const TriMesh& mesh, const BoundingBox& box, const Adjacency& adj,
                   std::span<const int32_t> rank) {
  MeshReport r;
  const auto nv = static_cast<int32_t>(mesh.V.rows());
  const auto nf = static_cast<int32_t>(mesh.F.rows());
  r.vertices = nv;
  r.faces = nf;
  r.bbox = box;
  const double L = r.bbox.max_side();

  const std::vector<uint8_t> used = referenced_mask(mesh);
  const int64_t used_count =
      detail::parallel_count(detail::Threads{}, nv, [&](int64_t v) { return used[v] != 0; });
  r.unreferenced_vertices = nv - used_count;

  // The sorts, loops and counts below run on the process's threads: every count is an
  // integer sum, and every sort has unique keys or compares whole values (parallel_sort).
  const detail::Threads threads{};
  {  // Exactly repeated positions: sort indices lexicographically by coordinates.
    const auto order = std::make_unique_for_overwrite<int32_t[]>(static_cast<size_t>(nv));
    detail::advise_huge_pages(order.get(), static_cast<size_t>(nv) * sizeof(int32_t));
    detail::parallel_for(threads, nv, [&](int64_t v) { order[v] = static_cast<int32_t>(v); });
    auto less = [&](int32_t a, int32_t b) {
      for (int k = 0; k < 3; ++k)
        if (mesh.V(a, k) != mesh.V(b, k)) return mesh.V(a, k) < mesh.V(b, k);
      return a < b;
    };
    detail::parallel_sort(threads, order.get(), order.get() + nv, less);
    r.duplicate_vertices = detail::parallel_count(threads, nv - 1, [&](int64_t i) {
      return mesh.V.row(order[i + 1]) == mesh.V.row(order[i]);
    });
  }

  {  // Degenerate faces (repeated index, or area below a tiny fraction of L^2) and duplicates.
    // The sides are divided by L first, so the test is the same at every scale (a sphere of
    // radius 1e300 or 1e-300 neither overflows nor underflows).
    // Every row is written by the count below: no zero fill.
    const auto sorted =
        std::make_unique_for_overwrite<std::array<int32_t, 3>[]>(static_cast<size_t>(nf));
    detail::advise_huge_pages(sorted.get(), static_cast<size_t>(nf) * sizeof(sorted[0]));
    constexpr double kAreaEps = 1e-14;  // fraction of L^2
    const double inv_L = L > 0 && std::isfinite(L) ? 1 / L : 1;
    r.degenerate_faces = detail::parallel_count(threads, nf, [&](int64_t f) {
      const int32_t a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
      bool degenerate = a == b || b == c || a == c;
      if (!degenerate) {
        const Eigen::Vector3d pa = mesh.V.row(a), pb = mesh.V.row(b), pc = mesh.V.row(c);
        const Eigen::Vector3d u = (pb - pa) * inv_L, w = (pc - pa) * inv_L;
        degenerate = !(u.cross(w).norm() > 2 * kAreaEps);
      }
      sorted[f] = {a, b, c};
      std::sort(sorted[f].begin(), sorted[f].end());
      return degenerate;
    });
    detail::parallel_sort(threads, sorted.get(), sorted.get() + nf);
    r.duplicate_faces = detail::parallel_count(
        threads, nf - 1, [&](int64_t f) { return sorted[f + 1] == sorted[f]; });
  }

  // From here on the counts read `adj`, whose vertex numbering may be another (`rank`):
  // each count is the same under any renumbering.
  r.edges = adj.num_edges();
  r.non_manifold_edges = detail::parallel_count(
      threads, adj.num_edges(), [&](int64_t e) { return adj.edge_face_count[e] > 2; });
  r.boundary_edges = detail::parallel_count(threads, adj.num_edges(),
                                            [&](int64_t e) { return adj.edge_face_count[e] == 1; });
  if (r.boundary_edges > 0) {  // loops: the sets of vertices linked by boundary edges
    detail::UnionFind boundary_sets(nv);
    std::vector<char> on_boundary(nv, 0);
    for (int32_t e = 0; e < adj.num_edges(); ++e) {
      if (adj.edge_face_count[e] != 1) continue;
      const auto [a, b] = adj.edge_vertices[e];
      boundary_sets.unite(a, b);
      on_boundary[a] = on_boundary[b] = 1;
    }
    for (int32_t v = 0; v < nv; ++v)
      r.boundary_loops += on_boundary[v] && boundary_sets.find(v) == v;
  }

  {  // Components of faces (faces sharing a vertex are connected): disjoint sets united on
     // the threads; the count of roots is the count of sets.
    detail::ConcurrentUnionFind sets(nv);
    detail::parallel_for(threads, nf, [&](int64_t f) {
      sets.unite(mesh.F(f, 0), mesh.F(f, 1));
      sets.unite(mesh.F(f, 0), mesh.F(f, 2));
    });
    r.components = detail::parallel_count(
        threads, nv, [&](int64_t v) { return used[v] && sets.is_root(static_cast<int32_t>(v)); });
  }

  {  // Non-manifold vertices: the faces around v, linked through the edges at v, form more
     // than one fan. A small union-find over v's faces per vertex. The faces on edge (v, w)
     // are those with corners v and w (each once, build_adjacency's for_each_face_edge), so
     // where no edge at v has more than two, its edge_faces link them, as a sort of the
     // spokes (other corners) would; otherwise the spokes are sorted.
    struct Scratch {
      detail::UnionFind fans;
      std::vector<std::pair<int32_t, int32_t>> spokes;  // (other vertex of an edge at v, fan)
    };
    std::vector<uint8_t> pinched(static_cast<size_t>(nv), 0);
    detail::parallel_for(
        threads, nv,
        [] {
          return Scratch{detail::UnionFind(0), {}};
        },
        [&](int64_t v, Scratch& s) {
          const auto faces = adj.faces_of(static_cast<int32_t>(v));
          const auto count = static_cast<int32_t>(faces.size());
          if (count <= 1) return;
          s.fans.reset(count);
          const int32_t row = adj.offsets[v], row_end = adj.offsets[v + 1];
          bool at_most_two = true;
          for (int32_t k = row; k < row_end && at_most_two; ++k)
            at_most_two = adj.edge_face_count[adj.edge_of[k]] <= 2;
          if (at_most_two) {
            const auto local = [&](int32_t f) {
              return static_cast<int32_t>(std::lower_bound(faces.begin(), faces.end(), f) -
                                          faces.begin());
            };
            for (int32_t k = row; k < row_end; ++k) {
              const int32_t e = adj.edge_of[k];
              if (adj.edge_face_count[e] == 2)
                s.fans.unite(local(adj.edge_faces[e][0]), local(adj.edge_faces[e][1]));
            }
            int32_t roots = 0;
            for (int32_t i = 0; i < count; ++i) roots += s.fans.find(i) == i;
            pinched[static_cast<size_t>(v)] = roots > 1;
            return;
          }
          s.spokes.clear();
          for (int32_t i = 0; i < count; ++i) {
            const int32_t f = faces[static_cast<size_t>(i)];
            for (int k = 0; k < 3; ++k) {
              const int32_t w = rank.empty() ? mesh.F(f, k) : rank[mesh.F(f, k)];
              if (w != v) s.spokes.push_back({w, i});
            }
          }
          std::sort(s.spokes.begin(), s.spokes.end());
          for (size_t k = 1; k < s.spokes.size(); ++k)
            if (s.spokes[k].first == s.spokes[k - 1].first)
              s.fans.unite(s.spokes[k].second, s.spokes[k - 1].second);
          int32_t roots = 0;
          for (int32_t i = 0; i < count; ++i) roots += s.fans.find(i) == i;
          pinched[static_cast<size_t>(v)] = roots > 1;
        },
        int64_t{4096});
    r.non_manifold_vertices =
        detail::parallel_count(threads, nv, [&](int64_t v) { return pinched[v] != 0; });
  }
  r.euler_characteristic = used_count - r.edges + nf;
  return r;
}

std::string MeshReport::warnings() const {
  std::ostringstream out;
  const char* sep = "";
  auto item = [&](int64_t n, const char* what) {
    if (n == 0) return;
    out << sep << n << ' ' << what;
    sep = ", ";
  };
  item(unreferenced_vertices, "unreferenced vertices");
  item(duplicate_vertices, "duplicate vertices");
  item(degenerate_faces, "degenerate faces");
  item(duplicate_faces, "duplicate faces");
  item(non_manifold_edges, "non-manifold edges");
  item(non_manifold_vertices, "non-manifold vertices");
  return out.str();
}

std::vector<std::pair<const char*, int64_t>> MeshReport::counts() const {
  return {{"unreferenced vertices", unreferenced_vertices},
          {"duplicate vertices", duplicate_vertices},
          {"degenerate faces", degenerate_faces},
          {"duplicate faces", duplicate_faces},
          {"boundary edges", boundary_edges},
          {"boundary loops", boundary_loops},
          {"non-manifold edges", non_manifold_edges},
          {"non-manifold vertices", non_manifold_vertices},
          {"components", components},
          {"euler characteristic", euler_characteristic}};
}

}  // namespace asperity
