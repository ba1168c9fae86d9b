// The proxy scale path of compute_roughness (RoughnessPath::Proxy, docs/algorithms.md §8).
//
// R = max(0, kav - kav_s) is a difference of two means over windows of radius 2 eps, so it
// varies at scale eps whatever the resolution; only k_max (rho = eps/2) carries detail at the
// scale of the edges. So: k_max at every vertex (exact, done by the caller); a proxy of the
// mesh simplified to edge length h_p = edge * eps (meshopt_simplify: its vertices are a subset
// of the mesh's, then moved to the centroids of their cells); kav on the original mesh, exact,
// at the proxy's vertices only; the 10 Taubin passes on the proxy; the smoothed mesh rebuilt at
// full resolution from the proxy's moves (the detail finer than the proxy attenuated as the
// passes would), k_max_s on it at every vertex and kav_s at the proxy's vertices; both kav
// fields interpolated to every vertex with barycentric coordinates in a proxy triangle.

#include "roughness/proxy.h"

#include <meshoptimizer.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <span>
#include <utility>
#include <vector>

#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/smoothing.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"
#include "roughness/shared_window.h"

namespace asperity::detail {
namespace {

using Clock = std::chrono::steady_clock;

bool proper(const Triangles& F, Eigen::Index f) {
  return F(f, 0) != F(f, 1) && F(f, 1) != F(f, 2) && F(f, 0) != F(f, 2);
}

double surface_area(const TriMesh& mesh) {
  double area = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = position(mesh.V, mesh.F(f, 0));
    area +=
        0.5 * (position(mesh.V, mesh.F(f, 1)) - a).cross(position(mesh.V, mesh.F(f, 2)) - a).norm();
  }
  return area;
}

// The proxy: `mesh` has the positions of the original vertices `vertex` (increasing, so the
// spatial order of the original carries over) and the simplified faces.
struct Proxy {
  TriMesh mesh;
  std::vector<int32_t> vertex;  // proxy vertex -> original vertex
};

Proxy simplify(const TriMesh& unit, double target_vertices) {
  const auto nv = static_cast<size_t>(unit.V.rows());
  std::vector<unsigned int> indices;
  indices.reserve(static_cast<size_t>(3 * unit.F.rows()));
  for (Eigen::Index f = 0; f < unit.F.rows(); ++f)
    if (proper(unit.F, f))
      for (int k = 0; k < 3; ++k) indices.push_back(static_cast<unsigned int>(unit.F(f, k)));
  std::vector<float> positions(3 * nv);
  for (size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      positions[3 * v + k] = static_cast<float>(unit.V(static_cast<Eigen::Index>(v), k));
  // Faces in proportion to the vertices (keeps the Euler characteristic's share).
  const double faces = static_cast<double>(indices.size() / 3);
  const auto target_faces = static_cast<size_t>(
      std::max(4.0, std::round(faces * target_vertices / static_cast<double>(nv))));
  std::vector<unsigned int> out(indices.size());
  float error = 0;
  // No error bound (1 = the mesh's extent): the count decides.
  out.resize(meshopt_simplify(out.data(), indices.data(), indices.size(), positions.data(), nv,
                              3 * sizeof(float), std::min(indices.size(), 3 * target_faces), 1.0f,
                              0, &error));
  std::vector<float>().swap(positions);
  std::vector<unsigned int>().swap(indices);

  Proxy p;
  std::vector<int32_t> remap(nv, -1);
  for (const unsigned int i : out) remap[i] = 0;
  for (size_t v = 0; v < nv; ++v)
    if (remap[v] == 0) {
      remap[v] = static_cast<int32_t>(p.vertex.size());
      p.vertex.push_back(static_cast<int32_t>(v));
    }
  p.mesh.V.resize(static_cast<Eigen::Index>(p.vertex.size()), 3);
  for (size_t i = 0; i < p.vertex.size(); ++i)
    p.mesh.V.row(static_cast<Eigen::Index>(i)) = unit.V.row(p.vertex[i]);
  p.mesh.F.resize(static_cast<Eigen::Index>(out.size() / 3), 3);
  for (size_t i = 0; i < out.size(); ++i)
    p.mesh.F(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = remap[out[i]];
  return p;
}

// kav at the given centres (original vertices, increasing): mean of `values` over W_r(c) on
// P, as window_means computes it, groups of 64 consecutive centres sharing one traversal.
std::vector<double> means_at(const Positions& P, const Adjacency& adjacency,
                             std::span<const double> values, std::span<const int32_t> centres,
                             double r, Threads threads) {
  const auto n = static_cast<int64_t>(centres.size());
  std::vector<double> out(centres.size());
  constexpr int64_t kLanes = SharedWindowBuilder::kMaxLanes;
  parallel_for(
      threads, (n + kLanes - 1) / kLanes, [&] { return SharedWindowBuilder(adjacency); },
      [&](int64_t g, SharedWindowBuilder& builder) {
        const int64_t begin = g * kLanes, lanes = std::min(kLanes, n - begin);
        builder.build(P, centres.subspan(static_cast<size_t>(begin), static_cast<size_t>(lanes)),
                      r);
        std::array<double, kLanes> sums{};
        std::array<int64_t, kLanes> counts{};
        builder.member_sums(values, sums.data(), counts.data());
        for (int l = 0; l < lanes; ++l) {
          double sum = sums[l];
          const auto ep = builder.edge_points(l);
          for (const EdgePoint& e : ep)
            sum += (1 - e.t) * values[e.inside] + e.t * values[e.outside];
          const auto count = static_cast<size_t>(counts[l]) + ep.size();
          out[static_cast<size_t>(begin + l)] = count == 0 ? 0.0 : sum / static_cast<double>(count);
        }
      },
      2);
  return out;
}

// The proxy vertex nearest to every original vertex along the mesh's edges (multi-source
// Dijkstra with Euclidean edge lengths; sequential, so deterministic); -1 where no proxy
// vertex is reachable.
std::vector<int32_t> nearest_proxy_vertex(const Positions& P, const Adjacency& adjacency,
                                          std::span<const int32_t> sources) {
  const auto nv = static_cast<size_t>(P.rows());
  std::vector<int32_t> label(nv, -1);
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int32_t>;
  std::vector<Item> storage;
  storage.reserve(nv);
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap(std::greater<>{},
                                                                    std::move(storage));
  for (size_t i = 0; i < sources.size(); ++i) {
    dist[static_cast<size_t>(sources[i])] = 0;
    label[static_cast<size_t>(sources[i])] = static_cast<int32_t>(i);
    heap.emplace(0.0, sources[i]);
  }
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[static_cast<size_t>(v)]) continue;
    const Eigen::Vector3d p = position(P, v);
    for (const int32_t b : adjacency.neighbors_of(v)) {
      const double nd = d + (position(P, b) - p).norm();
      if (nd < dist[static_cast<size_t>(b)]) {
        dist[static_cast<size_t>(b)] = nd;
        label[static_cast<size_t>(b)] = label[static_cast<size_t>(v)];
        heap.emplace(nd, b);
      }
    }
  }
  return label;
}

// Barycentric weights of point q in the proxy triangle around proxy vertex c that contains
// its projection best (the largest smallest coordinate; the first such face in the fan's
// order), negative coordinates clamped to 0; c alone when no face of its fan has area.
struct Weights {
  std::array<int32_t, 3> vertex;
  std::array<double, 3> weight;
};
Weights barycentric(const TriMesh& proxy, const Adjacency& adjacency, int32_t c,
                    const Eigen::Vector3d& q) {
  Weights best{{c, c, c}, {1, 0, 0}};
  double best_score = -std::numeric_limits<double>::infinity();
  for (const int32_t f : adjacency.faces_of(c)) {
    const int32_t i0 = proxy.F(f, 0), i1 = proxy.F(f, 1), i2 = proxy.F(f, 2);
    const Eigen::Vector3d a = position(proxy.V, i0);
    const Eigen::Vector3d e0 = position(proxy.V, i1) - a, e1 = position(proxy.V, i2) - a;
    const Eigen::Vector3d d = q - a;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
    const double d20 = d.dot(e0), d21 = d.dot(e1);
    const double denom = d00 * d11 - d01 * d01;
    if (!(denom > 1e-12 * d00 * d11)) continue;  // degenerate face
    const double b1 = (d11 * d20 - d01 * d21) / denom, b2 = (d00 * d21 - d01 * d20) / denom;
    const double b0 = 1 - b1 - b2;
    const double score = std::min({b0, b1, b2});
    if (score > best_score) {
      best_score = score;
      best = {{i0, i1, i2}, {b0, b1, b2}};
    }
  }
  double total = 0;
  for (double& w : best.weight) total += (w = std::max(w, 0.0));
  if (!(total > 0)) return {{c, c, c}, {1, 0, 0}};
  for (double& w : best.weight) w /= total;
  return best;
}

}  // namespace

double proxy_target_vertices(const TriMesh& mesh, double eps, const ProxyOptions& options) {
  const double h = options.edge * eps;
  return std::max(4.0, surface_area(mesh) / (std::sqrt(3.0) / 2 * h * h));
}

bool proxy_roughness(TriMesh& unit, const Adjacency& adjacency, const CurvatureOptions& copt,
                     double eps, const RoughnessOptions& o, Roughness& r) {
  const Threads threads{o.threads};
  const auto nv = static_cast<int64_t>(unit.V.rows());
  const double target = proxy_target_vertices(unit, eps, o.proxy);
  if (static_cast<double>(nv) < o.proxy.min_reduction * target) return false;
  auto report = [&](const char* stage, double f) {
    if (o.progress) o.progress(stage, f);
  };

  auto t0 = Clock::now();
  report("proxy", 0.3);
  Proxy proxy = simplify(unit, target);
  if (proxy.mesh.F.rows() == 0) return false;  // nothing left to smooth: the exact path
  const Adjacency padj = build_adjacency(proxy.mesh);
  r.timings.proxy_build = seconds_since(t0);

  // kav on the original mesh, exact, at the proxy's vertices.
  t0 = Clock::now();
  report("windows", 0.4);
  const std::span<const double> kmax = span_of(r.k_max);
  const std::vector<double> kav = means_at(unit.V, adjacency, kmax, proxy.vertex, 2 * eps, threads);
  r.timings.windows += seconds_since(t0);

  // Each proxy vertex moved to the centroid of its cell (the vertices nearest to it along
  // the edges): a box filter of width h_p, so the proxy no longer carries the mesh's detail
  // finer than itself (which its vertices, being mesh vertices, would alias).
  t0 = Clock::now();
  const std::vector<int32_t> label = nearest_proxy_vertex(unit.V, adjacency, proxy.vertex);
  if (o.proxy.centroids) {
    Positions sum = Positions::Zero(proxy.mesh.V.rows(), 3);
    std::vector<int64_t> count(proxy.vertex.size(), 0);
    for (int64_t i = 0; i < nv; ++i) {
      const int32_t c = label[static_cast<size_t>(i)];
      if (c < 0) continue;
      sum.row(c) += unit.V.row(i);
      ++count[static_cast<size_t>(c)];
    }
    for (Eigen::Index c = 0; c < sum.rows(); ++c)  // count >= 1: each is its own source
      if (count[static_cast<size_t>(c)] > 0)
        proxy.mesh.V.row(c) = sum.row(c) / static_cast<double>(count[static_cast<size_t>(c)]);
  }
  r.timings.proxy_transfer = seconds_since(t0);

  // The smoothed side on the proxy.
  t0 = Clock::now();
  report("smoothing", 0.5);
  SmoothingOptions sopt = o.smoothing;
  sopt.scale_absolute = eps;
  sopt.threads = o.threads;
  sopt.shared_windows = o.shared_windows;
  sopt.progress = {};
  SmoothingResult smoothed = smooth_adaptive(proxy.mesh, padj, sopt);
  r.timings.smoothing = seconds_since(t0);
  r.flipped_faces_fraction = smoothed.flipped_faces_fraction;
  r.max_displacement = smoothed.max_displacement;
  // Every vertex's place on the proxy: the proxy vertex nearest along the mesh's edges and
  // barycentric coordinates in a triangle of its fan.
  t0 = Clock::now();
  report("transfer", 0.6);
  std::vector<Weights> where(static_cast<size_t>(nv));
  parallel_for(threads, nv, [&](int64_t i) {
    const int32_t c = label[static_cast<size_t>(i)];
    where[static_cast<size_t>(i)] =
        c < 0 ? Weights{{-1, -1, -1}, {0, 0, 0}}
              : barycentric(proxy.mesh, padj, c, position(unit.V, static_cast<int32_t>(i)));
  });
  auto interpolate = [&](auto&& field, Eigen::VectorXd& out) {
    out.resize(nv);
    parallel_for(threads, nv, [&](int64_t i) {
      const Weights& w = where[static_cast<size_t>(i)];
      if (w.vertex[0] < 0) return;  // unreached: set below
      double x = 0;
      for (int j = 0; j < 3; ++j) x += w.weight[j] * field(w.vertex[j]);
      out[i] = x;
    });
  };
  interpolate([&](int32_t c) { return kav[static_cast<size_t>(c)]; }, r.kav);
  r.timings.proxy_transfer += seconds_since(t0);

  if (o.proxy.detail) {
    // The smoothed mesh at full resolution: each vertex moves by the proxy's smoothing move
    // interpolated at it, and its height above the unsmoothed proxy (along the interpolated
    // proxy normal) is scaled by keep = prod (1 - gamma), what the Taubin passes leave of
    // detail much finer than eps (its window mean sees only the smooth surface, so each pass
    // maps it to (1 - gamma) of itself). The move field is smooth, so the mesh does not fold
    // where the interpolation changes triangles. (A model of the Robust and Literal
    // variants; FeaturePreserving steps are not of that form.)
    t0 = Clock::now();
    double keep = 1;
    for (int k = 0; k < o.smoothing.iterations; ++k)
      keep *= (1 - o.smoothing.lambda) * (1 - o.smoothing.mu);
    // Unit vertex normals of the unsmoothed proxy (sums of the faces' area normals).
    Positions normal = Positions::Zero(proxy.mesh.V.rows(), 3);
    for (Eigen::Index f = 0; f < proxy.mesh.F.rows(); ++f) {
      const Eigen::Vector3d a = position(proxy.mesh.V, proxy.mesh.F(f, 0));
      const Eigen::Vector3d n = (position(proxy.mesh.V, proxy.mesh.F(f, 1)) - a)
                                    .cross(position(proxy.mesh.V, proxy.mesh.F(f, 2)) - a);
      for (int k = 0; k < 3; ++k) normal.row(proxy.mesh.F(f, k)) += n.transpose();
    }
    for (Eigen::Index v = 0; v < normal.rows(); ++v) {
      const double length = normal.row(v).norm();
      if (length > 0) normal.row(v) /= length;
    }
    Positions fine(nv, 3);
    parallel_for(threads, nv, [&](int64_t i) {
      const Weights& w = where[static_cast<size_t>(i)];
      const Eigen::Vector3d p = position(unit.V, static_cast<int32_t>(i));
      if (w.vertex[0] < 0) {
        fine.row(i) = p.transpose();
        return;
      }
      // The proxy's smoothing move interpolated at p, and p's height above the proxy.
      Eigen::Vector3d move = Eigen::Vector3d::Zero(), q = Eigen::Vector3d::Zero();
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d a = position(proxy.mesh.V, w.vertex[j]);
        move += w.weight[j] * (position(smoothed.V, w.vertex[j]) - a);
        q += w.weight[j] * a;
        n += w.weight[j] * position(normal, w.vertex[j]);
      }
      const double length = n.norm();
      const double height = length > 0 ? (p - q).dot(n) / length : 0.0;
      const Eigen::Vector3d detail =
          length > 0 ? Eigen::Vector3d(height * n / length) : Eigen::Vector3d::Zero();
      fine.row(i) = (p + move - (1 - keep) * detail).transpose();
    });
    r.timings.proxy_transfer += seconds_since(t0);
    t0 = Clock::now();
    report("curvature (smoothed)", 0.7);
    unit.V.swap(fine);  // `unit` is the smoothed mesh until swapped back below
    r.k_max_smoothed = compute_curvature(unit, adjacency, copt).k_max;
    r.timings.curvature += seconds_since(t0);
    t0 = Clock::now();
    report("windows (smoothed)", 0.8);
    const std::vector<double> kav_s =
        means_at(unit.V, adjacency, span_of(r.k_max_smoothed), proxy.vertex, 2 * eps, threads);
    unit.V.swap(fine);
    r.timings.windows += seconds_since(t0);
    t0 = Clock::now();
    interpolate([&](int32_t c) { return kav_s[static_cast<size_t>(c)]; }, r.kav_smoothed);
    r.timings.proxy_transfer += seconds_since(t0);
  } else {
    // The smoothed side on the proxy alone.
    t0 = Clock::now();
    report("curvature (smoothed)", 0.7);
    const TriMesh smoothed_mesh{smoothed.V, proxy.mesh.F};
    const Eigen::VectorXd kmax_s = compute_curvature(smoothed_mesh, padj, copt).k_max;
    r.timings.curvature += seconds_since(t0);
    t0 = Clock::now();
    report("windows (smoothed)", 0.8);
    const Eigen::VectorXd kav_s =
        window_means(smoothed_mesh.V, padj, span_of(kmax_s), 2 * eps, threads, o.shared_windows);
    r.timings.windows += seconds_since(t0);
    t0 = Clock::now();
    interpolate([&](int32_t c) { return kav_s[c]; }, r.kav_smoothed);
    interpolate([&](int32_t c) { return kmax_s[c]; }, r.k_max_smoothed);
    r.timings.proxy_transfer += seconds_since(t0);
  }

  // Vertices of components the proxy lost: kav exact, not smoothed (R = 0).
  t0 = Clock::now();
  std::vector<int32_t> unreached;
  for (int64_t i = 0; i < nv; ++i)
    if (label[static_cast<size_t>(i)] < 0) unreached.push_back(static_cast<int32_t>(i));
  parallel_for(
      threads, static_cast<int64_t>(unreached.size()), [&] { return WindowBuilder(adjacency); },
      [&](int64_t j, WindowBuilder& builder) {
        const int32_t v = unreached[static_cast<size_t>(j)];
        r.kav[v] = r.kav_smoothed[v] = window_mean(builder.build(unit.V, v, 2 * eps), kmax);
        r.k_max_smoothed[v] = r.k_max[v];
      },
      64);
  r.timings.proxy_transfer += seconds_since(t0);

  r.path = RoughnessPath::Proxy;
  r.proxy_vertices = static_cast<int64_t>(proxy.vertex.size());
  r.proxy_faces = static_cast<int64_t>(proxy.mesh.F.rows());
  r.proxy_unreached = static_cast<int64_t>(unreached.size());
  return true;
}

}  // namespace asperity::detail
