#include "asperity/applications/segmentation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <string>
#include <tuple>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/visit_stamp.h"

namespace asperity {
namespace {

// Faces sharing an edge with each face (-1 where none). Only the first two faces of an edge
// are known to the adjacency; on a non-manifold edge the extra faces are simply not linked.
std::vector<std::array<int32_t, 3>> face_neighbours(const TriMesh& mesh, const Adjacency& adj) {
  const auto nf = mesh.F.rows();
  std::vector<std::array<int32_t, 3>> nb(static_cast<size_t>(nf), {-1, -1, -1});
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int c = 0; c < 3; ++c) {
      const int32_t a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 3);
      if (a == b) continue;
      const auto ns = adj.neighbors_of(a);
      const auto it = std::lower_bound(ns.begin(), ns.end(), b);
      if (it == ns.end() || *it != b) continue;
      const int32_t e = adj.edges_of(a)[static_cast<size_t>(it - ns.begin())];
      const auto& ef = adj.edge_faces[static_cast<size_t>(e)];
      const int32_t other = ef[0] == f ? ef[1] : ef[0];
      nb[static_cast<size_t>(f)][c] = other == f ? -1 : other;
    }
  }
  return nb;
}

struct Vsa {
  const std::vector<std::array<int32_t, 3>>& nb;
  const std::vector<double>& area;
  const std::vector<double>& rough;

  double error(int32_t f, double proxy) const {
    const double d = rough[static_cast<size_t>(f)] - proxy;
    return area[static_cast<size_t>(f)] * d * d;
  }

  // Flooding from the seeds; faces no seed reaches (other components) seed new regions,
  // appended to `seeds` and `proxies`.
  void flood(std::vector<int32_t>& seeds, std::vector<double>& proxies,
             std::vector<int32_t>& label) const {
    using Item = std::tuple<double, int32_t, int32_t>;  // error, face, region
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    std::fill(label.begin(), label.end(), -1);
    const auto grow = [&](int32_t f, int32_t k) {
      for (const int32_t g : nb[static_cast<size_t>(f)])
        if (g >= 0 && label[static_cast<size_t>(g)] < 0)
          queue.emplace(error(g, proxies[static_cast<size_t>(k)]), g, k);
    };
    const auto drain = [&] {
      while (!queue.empty()) {
        const auto [e, f, k] = queue.top();
        queue.pop();
        if (label[static_cast<size_t>(f)] >= 0) continue;
        label[static_cast<size_t>(f)] = k;
        grow(f, k);
      }
    };
    for (size_t k = 0; k < seeds.size(); ++k)
      label[static_cast<size_t>(seeds[k])] = static_cast<int32_t>(k);
    for (size_t k = 0; k < seeds.size(); ++k) grow(seeds[k], static_cast<int32_t>(k));
    drain();
    for (size_t f = 0; f < label.size(); ++f) {
      if (label[f] >= 0) continue;
      const auto k = static_cast<int32_t>(seeds.size());
      seeds.push_back(static_cast<int32_t>(f));
      proxies.push_back(rough[f]);
      label[f] = k;
      grow(static_cast<int32_t>(f), k);
      drain();
    }
  }

  // Area-weighted mean roughness of each region (plain mean when the area is zero).
  std::vector<double> fit(const std::vector<int32_t>& label, int32_t regions) const {
    std::vector<double> wsum(static_cast<size_t>(regions), 0), asum(wsum), sum(wsum), n(wsum);
    for (size_t f = 0; f < label.size(); ++f) {
      const auto k = static_cast<size_t>(label[f]);
      wsum[k] += area[f] * rough[f];
      asum[k] += area[f];
      sum[k] += rough[f];
      n[k] += 1;
    }
    std::vector<double> proxy(static_cast<size_t>(regions), 0);
    for (size_t k = 0; k < proxy.size(); ++k)
      proxy[k] = asum[k] > 0 ? wsum[k] / asum[k] : (n[k] > 0 ? sum[k] / n[k] : 0);
    return proxy;
  }
};

}  // namespace

namespace {
// segment_by_roughness with the mesh's adjacency given (null: built here once the options
// are checked).
Segmentation segment(const TriMesh& mesh, std::span<const double> roughness,
                     const SegmentationOptions& o, const Adjacency* given) {
  const auto nv = mesh.V.rows();
  const auto nf = static_cast<int32_t>(mesh.F.rows());
  if (static_cast<Eigen::Index>(roughness.size()) != nv)
    throw InvalidInput("segment_by_roughness: need one roughness value per vertex (" +
                       std::to_string(nv) + "), got " + std::to_string(roughness.size()));
  // The ranges of the field table (application_fields.cpp, what --help prints); then the
  // bound that depends on the mesh.
  check_fields(o, "segment_by_roughness");
  if (o.regions > nf)
    throw InvalidInput("segment_by_roughness: regions must be in [1, #F = " + std::to_string(nf) +
                       "], got " + std::to_string(o.regions));

  Adjacency own;
  if (!given) own = build_adjacency(mesh);
  const Adjacency& adj = given ? *given : own;
  const auto nb = face_neighbours(mesh, adj);
  std::vector<double> area(static_cast<size_t>(nf)), rough(static_cast<size_t>(nf));
  for (int32_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    area[static_cast<size_t>(f)] = 0.5 * (b - a).cross(c - a).norm();
    rough[static_cast<size_t>(f)] = (roughness[static_cast<size_t>(mesh.F(f, 0))] +
                                     roughness[static_cast<size_t>(mesh.F(f, 1))] +
                                     roughness[static_cast<size_t>(mesh.F(f, 2))]) /
                                    3.0;
  }
  const Vsa vsa{nb, area, rough};

  std::vector<int32_t> seeds, label(static_cast<size_t>(nf), -1);
  const int32_t stride = nf / o.regions;
  for (int32_t k = 0; k < o.regions; ++k) seeds.push_back(k * stride);
  std::vector<double> proxies;
  for (const int32_t s : seeds) proxies.push_back(rough[static_cast<size_t>(s)]);
  vsa.flood(seeds, proxies, label);
  for (int it = 0; it < o.iterations; ++it) {
    proxies = vsa.fit(label, static_cast<int32_t>(seeds.size()));
    // New seed = the face of least error in its region (smallest index on ties).
    std::vector<double> best(seeds.size(), INFINITY);
    for (int32_t f = 0; f < nf; ++f) {
      const auto k = static_cast<size_t>(label[static_cast<size_t>(f)]);
      const double e = vsa.error(f, proxies[k]);
      if (e < best[k]) best[k] = e, seeds[k] = f;
    }
    vsa.flood(seeds, proxies, label);
  }

  Segmentation s;
  s.vsa_regions = static_cast<int32_t>(seeds.size());

  // Size cap: split regions with too many distinct vertices (an upper bound of the
  // majority-labelled vertex count). Work list of face sets, processed in order.
  std::vector<std::vector<int32_t>> work(seeds.size());
  for (int32_t f = 0; f < nf; ++f)
    work[static_cast<size_t>(label[static_cast<size_t>(f)])].push_back(f);
  std::vector<std::vector<int32_t>> done;
  VisitStamp seen(static_cast<size_t>(nv));
  std::vector<int32_t> side(static_cast<size_t>(nf), -1);
  for (size_t w = 0; w < work.size(); ++w) {
    std::vector<int32_t> faces = std::move(work[w]);
    if (faces.empty()) continue;
    seen.begin();
    int64_t distinct = 0;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (const int32_t f : faces)
      for (int c = 0; c < 3; ++c) {
        const int32_t v = mesh.F(f, c);
        distinct += seen.visit(v);
        lo = lo.cwiseMin(mesh.V.row(v).transpose());
        hi = hi.cwiseMax(mesh.V.row(v).transpose());
      }
    if (distinct <= o.max_region_vertices) {
      done.push_back(std::move(faces));
      continue;
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const auto centroid = [&](int32_t f) {
      return mesh.V(mesh.F(f, 0), axis) + mesh.V(mesh.F(f, 1), axis) + mesh.V(mesh.F(f, 2), axis);
    };
    std::vector<std::pair<double, int32_t>> keyed;
    for (const int32_t f : faces) keyed.emplace_back(centroid(f), f);
    std::sort(keyed.begin(), keyed.end());
    const size_t half = keyed.size() / 2;
    for (size_t i = 0; i < keyed.size(); ++i)
      side[static_cast<size_t>(keyed[i].second)] = i < half ? 0 : 1;
    // Connected components of each half through edges inside the same half.
    std::vector<int32_t> stack;
    for (const auto& [key, f0] : keyed) {
      (void)key;
      if (side[static_cast<size_t>(f0)] < 0) continue;
      const int32_t h = side[static_cast<size_t>(f0)];
      std::vector<int32_t> comp;
      side[static_cast<size_t>(f0)] = -1;
      stack.push_back(f0);
      while (!stack.empty()) {
        const int32_t f = stack.back();
        stack.pop_back();
        comp.push_back(f);
        for (const int32_t g : nb[static_cast<size_t>(f)])
          if (g >= 0 && side[static_cast<size_t>(g)] == h)
            side[static_cast<size_t>(g)] = -1, stack.push_back(g);
      }
      std::sort(comp.begin(), comp.end());
      work.push_back(std::move(comp));
    }
  }

  const auto nr = static_cast<int32_t>(done.size());
  s.face_region.assign(static_cast<size_t>(nf), -1);
  for (int32_t j = 0; j < nr; ++j)
    for (const int32_t f : done[static_cast<size_t>(j)]) s.face_region[static_cast<size_t>(f)] = j;
  const auto fitted = vsa.fit(s.face_region, nr);
  s.region_roughness = Eigen::Map<const Eigen::VectorXd>(fitted.data(), nr);

  // Vertex label: majority of incident faces (a repeated corner votes once), ties to the
  // smallest region id.
  s.vertex_region.assign(static_cast<size_t>(nv), -1);
  s.region_vertices.assign(static_cast<size_t>(nr), 0);
  std::vector<int32_t> list;
  for (int32_t v = 0; v < static_cast<int32_t>(nv); ++v) {
    list.clear();
    for (const int32_t f : adj.faces_of(v)) list.push_back(s.face_region[static_cast<size_t>(f)]);
    if (list.empty()) continue;
    std::sort(list.begin(), list.end());
    int32_t best = list[0], best_count = 0;
    for (size_t i = 0; i < list.size();) {
      size_t k = i;
      while (k < list.size() && list[k] == list[i]) ++k;
      if (static_cast<int32_t>(k - i) > best_count)
        best = list[i], best_count = static_cast<int32_t>(k - i);
      i = k;
    }
    s.vertex_region[static_cast<size_t>(v)] = best;
    ++s.region_vertices[static_cast<size_t>(best)];
  }
  return s;
}

}  // namespace

Segmentation segment_by_roughness(const TriMesh& mesh, std::span<const double> roughness,
                                  const SegmentationOptions& options) {
  return segment(mesh, roughness, options, nullptr);
}

Segmentation segment_by_roughness(const PreparedMesh& p, std::span<const double> roughness,
                                  const SegmentationOptions& options) {
  const Adjacency adj = input_order_adjacency(p);
  return segment(p.mesh, roughness, options, &adj);
}

}  // namespace asperity
