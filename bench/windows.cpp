// The shared window traversal against the one-window-at-a-time builder, in one process: the
// two run alternately REPEAT times (so that a machine loaded by others slows both alike), and
// the medians of their stage times are compared; then the deviation of the fields, and the
// shared path with the SSE2 ball test forced, compared bit for bit with the dispatched one.
//
//   asperity_bench_windows MESH SCALE [REPEAT=5]
//
// REPEAT 0 prints the work of the two builders (one thread); -1 runs the shared path once and
// -2 the one-centre path once (for profilers).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/window.h"
#include "core/spatial_order.h"
#include "roughness/shared_window.h"

namespace {
using Clock = std::chrono::steady_clock;

// Work of the two builders on the mesh as compute_roughness sees it (unit box, Morton order),
// one thread: members, edge points, neighbour scans (one-centre) and expansions (shared).
void traversal_stats(const asperity::TriMesh& mesh, double r) {
  const asperity::BoundingBox box = asperity::bounding_box(mesh);
  const std::vector<int32_t> order = asperity::detail::spatial_order(mesh.V, box);
  std::vector<int32_t> rank(order.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int32_t>(i);
  asperity::TriMesh unit;
  unit.V = asperity::unit_box_positions(mesh.V, box, order);
  unit.F.resize(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) unit.F(f, k) = rank[mesh.F(f, k)];
  const asperity::Adjacency adj = asperity::build_adjacency(unit);
  const auto nv = static_cast<int32_t>(unit.V.rows());
  asperity::WindowBuilder one(adj);
  double members = 0, edge_points = 0, scans = 0;
  std::vector<size_t> one_members(static_cast<size_t>(nv)), one_edges(static_cast<size_t>(nv));
  auto t0 = Clock::now();
  for (int32_t v = 0; v < nv; ++v) {
    const asperity::Window& w = one.build(unit.V, v, r);
    members += static_cast<double>(w.vertices.size());
    edge_points += static_cast<double>(w.edge_points.size());
    for (const int32_t m : w.vertices) scans += adj.offsets[m + 1] - adj.offsets[m];
    one_members[static_cast<size_t>(v)] = w.vertices.size();
    one_edges[static_cast<size_t>(v)] = w.edge_points.size();
  }
  const double t_one = asperity::seconds_since(t0);
  asperity::detail::SharedWindowBuilder shared(adj);
  constexpr int32_t kLanes = asperity::detail::SharedWindowBuilder::kMaxLanes;
  double expansions = 0, shared_scans = 0, shared_edges = 0, crossings = 0;
  t0 = Clock::now();
  std::vector<int32_t> centres;
  for (int32_t g = 0; g < nv; g += kLanes) {
    centres.clear();
    for (int32_t v = g; v < std::min(nv, g + kLanes); ++v) centres.push_back(v);
    shared.build(unit.V, centres, r, false);
    expansions += static_cast<double>(shared.expansions());
    shared_scans += static_cast<double>(shared.scans());
    crossings += static_cast<double>(shared.crossings().size());
    for (int l = 0; l < shared.lanes(); ++l)
      shared_edges += static_cast<double>(shared.edge_point_count(l));
  }
  const double t_shared = asperity::seconds_since(t0);
  // Member and edge-point counts of every window, shared against one-centre.
  int64_t differ = 0;
  std::vector<int32_t> got;
  for (int32_t g = 0; g < nv; g += kLanes) {
    centres.clear();
    for (int32_t v = g; v < std::min(nv, g + kLanes); ++v) centres.push_back(v);
    shared.build(unit.V, centres, r);
    for (int l = 0; l < shared.lanes(); ++l) {
      shared.members(l, got);
      const auto v = static_cast<size_t>(g + l);
      differ += got.size() != one_members[v] || shared.edge_points(l).size() != one_edges[v] ||
                shared.edge_point_count(l) != one_edges[v];
    }
  }
  std::printf(
      "r = %g: per window %.1f members, %.1f edge points (shared: %.1f), %.1f scans; "
      "shared: %.2f expansions and %.1f scans per window, %.1f crossed edges per group "
      "(%.2f edge points each); build time one-centre %.3f s, shared %.3f s (1 thread); "
      "windows whose member or edge-point count differs: %lld\n",
      r, members / nv, edge_points / nv, shared_edges / nv, scans / nv, expansions / nv,
      shared_scans / nv, crossings / ((nv + kLanes - 1) / kLanes), shared_edges / crossings, t_one,
      t_shared, static_cast<long long>(differ));
}

struct Runs {
  std::vector<double> smoothing, windows, curvature, total, cpu;
};
double max_abs_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}
bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}
bool same_bits(const asperity::Roughness& a, const asperity::Roughness& b) {
  return same_bits(a.roughness, b.roughness) && same_bits(a.kav, b.kav) &&
         same_bits(a.kav_smoothed, b.kav_smoothed) && same_bits(a.k_max_smoothed, b.k_max_smoothed);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: asperity_bench_windows MESH SCALE [REPEAT]\n");
    return 2;
  }
  try {
    using asperity::detail::WindowIsa;
    const asperity::TriMesh mesh = asperity::read_mesh(argv[1]);
    asperity::require_valid(mesh);
    const double scale = std::stod(argv[2]);
    const int repeat = argc > 3 ? std::stoi(argv[3]) : 5;
    const WindowIsa isa = asperity::detail::window_isa();
    std::printf("mesh %s: %lld vertices, eps %g, %d threads, ball test %s, %d repetitions\n",
                argv[1], static_cast<long long>(mesh.V.rows()), scale, asperity::thread_count(),
                asperity::detail::window_isa_name(isa), repeat);
    if (repeat == 0) {
      traversal_stats(mesh, scale);
      traversal_stats(mesh, 2 * scale);
      return 0;
    }
    if (repeat < 0) {  // one run of one path (-1 shared, -2 one-centre), for profilers
      asperity::RoughnessOptions o;
      o.scale = scale;
      o.shared_windows = repeat == -1;
      const auto t = asperity::compute_roughness(mesh, o).timings;
      std::printf("total %.3f s (curvature %.3f, smoothing %.3f, windows %.3f)\n", t.total,
                  t.curvature, t.smoothing, t.windows);
      return 0;
    }
    Runs runs[2];
    asperity::Roughness result[2];
    for (int i = 0; i < repeat; ++i)
      for (const int shared : {0, 1}) {
        asperity::RoughnessOptions o;
        o.scale = scale;
        o.shared_windows = shared != 0;
        const double c0 = asperity::cpu_seconds();
        result[shared] = asperity::compute_roughness(mesh, o);
        const auto& t = result[shared].timings;
        Runs& r = runs[shared];
        r.cpu.push_back(asperity::cpu_seconds() - c0);
        r.smoothing.push_back(t.smoothing);
        r.windows.push_back(t.windows);
        r.curvature.push_back(t.curvature);
        r.total.push_back(t.total);
        std::printf(
            "  run %d %-9s total %.3f s (curvature %.3f, smoothing %.3f, windows %.3f), "
            "CPU %.3f s\n",
            i, shared ? "shared" : "one-centre", t.total, t.curvature, t.smoothing, t.windows,
            r.cpu.back());
        std::fflush(stdout);
      }
    std::printf("| stage | one-centre s | shared s | speed-up |\n|---|---|---|---|\n");
    auto row = [&](const char* name, const std::vector<double>& a, const std::vector<double>& b) {
      std::printf("| %s | %.3f | %.3f | %.2f |\n", name, asperity::percentile(a, 50),
                  asperity::percentile(b, 50),
                  asperity::percentile(a, 50) / asperity::percentile(b, 50));
    };
    row("curvature", runs[0].curvature, runs[1].curvature);
    row("smoothing", runs[0].smoothing, runs[1].smoothing);
    row("kav windows", runs[0].windows, runs[1].windows);
    row("roughness (wall)", runs[0].total, runs[1].total);
    row("roughness (CPU)", runs[0].cpu, runs[1].cpu);

    const asperity::Roughness &old_r = result[0], &new_r = result[1];
    const double max_r = old_r.roughness.cwiseAbs().maxCoeff();
    std::printf(
        "max |dR| / max R = %.3g (max R %.6g); max |dkav| / max kav = %.3g; "
        "max |dkav_s| / max kav_s = %.3g; bit-identical R: %s\n",
        max_abs_diff(old_r.roughness, new_r.roughness) / max_r, max_r,
        max_abs_diff(old_r.kav, new_r.kav) / old_r.kav.cwiseAbs().maxCoeff(),
        max_abs_diff(old_r.kav_smoothed, new_r.kav_smoothed) /
            old_r.kav_smoothed.cwiseAbs().maxCoeff(),
        same_bits(old_r.roughness, new_r.roughness) ? "yes" : "no");

    asperity::RoughnessOptions o;
    o.scale = scale;
    const WindowIsa before = asperity::detail::force_window_isa(WindowIsa::Sse2);
    const asperity::Roughness sse2 = asperity::compute_roughness(mesh, o);
    asperity::detail::force_window_isa(before);
    o.threads = 1;
    const asperity::Roughness one_thread = asperity::compute_roughness(mesh, o);
    std::printf("shared path: SSE2 forced == %s: %s; 1 thread == %d threads: %s\n",
                asperity::detail::window_isa_name(isa),
                same_bits(sse2, new_r) ? "bit-identical" : "DIFFERENT", asperity::thread_count(),
                same_bits(one_thread, new_r) ? "bit-identical" : "DIFFERENT");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asperity_bench_windows: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
