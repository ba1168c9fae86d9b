// One roughness benchmark run: wall time per stage, peak memory and window visits, printed
// as a Markdown table row (bench/run_benchmarks.sh assembles docs/benchmarks.md).

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/window.h"

namespace {
using Clock = std::chrono::steady_clock;

// Members and scanned neighbours of the windows the pipeline builds, counted on the original
// geometry (the smoothed passes build the same number of windows on slightly moved points):
// 10 smoothing windows of radius eps, 2 curvature windows of radius rho, 2 kav windows of 2 eps.
// A window's elements are its members and its edge points (every one is visited: kav averages
// both, smoothing integrates over the edge points); scans are the neighbours examined.
struct Visits {
  double members = 0, edge_points = 0, scans = 0;
};
Visits count_visits(const asperity::TriMesh& unit, const asperity::Adjacency& adj, double eps,
                    double rho) {
  asperity::WindowBuilder builder(adj);
  Visits total;
  for (const auto& [r, times] :
       {std::pair{eps, 10.0}, std::pair{rho, 2.0}, std::pair{2 * eps, 2.0}})
    for (int32_t v = 0; v < adj.num_vertices(); ++v) {
      const asperity::Window& w = builder.build(unit.V, v, r);
      total.members += times * static_cast<double>(w.vertices.size());
      total.edge_points += times * static_cast<double>(w.edge_points.size());
      for (const int32_t m : w.vertices)
        total.scans += times * static_cast<double>(adj.offsets[m + 1] - adj.offsets[m]);
    }
  return total;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: asperity_bench_roughness LABEL MESH SCALE\n");
    return 2;
  }
  try {
    const std::string label = argv[1];
    const double scale = std::stod(argv[3]);
    const auto t0 = Clock::now();
    const asperity::TriMesh mesh = asperity::read_mesh(argv[2]);
    const double t_read = asperity::seconds_since(t0);
    asperity::require_valid(mesh);
    asperity::RoughnessOptions o;
    o.scale = scale;
    const asperity::Roughness r = asperity::compute_roughness(mesh, o);
    const double peak = static_cast<double>(asperity::peak_rss_bytes());
    const double total = t_read + r.timings.total;

    asperity::TriMesh unit = mesh;
    const asperity::BoundingBox box = asperity::bounding_box(mesh);
    unit.V.rowwise() -= box.center().transpose();
    unit.V /= box.max_side();
    const asperity::Adjacency adj = asperity::build_adjacency(unit);
    const Visits visits = count_visits(unit, adj, scale, r.curvature_radius);
    const double window_time = r.timings.smoothing + r.timings.windows + r.timings.curvature;
    const double nv = static_cast<double>(mesh.V.rows());
    std::printf(
        "| %s | %.0f | %.3g | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.0f | %.0f | %.0f | "
        "%.0f | %.1f | %.1f |\n",
        label.c_str(), nv, scale, asperity::thread_count(), t_read, r.timings.curvature,
        r.timings.smoothing, r.timings.windows, r.timings.total, total, peak / nv,
        visits.members / nv, visits.edge_points / nv, visits.scans / nv,
        (visits.members + visits.edge_points) / window_time / 1e6,
        visits.scans / window_time / 1e6);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asperity_bench_roughness: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
