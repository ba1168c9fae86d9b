// One vertex of high valence (issue 21): compute_roughness on a flat fan of N faces around one
// vertex and on N faces sharing one non-manifold edge, for N doubling from 10k, with the time
// per face. Per-vertex work is bounded by the window, so at a fixed eps the time per face grows
// only as the windows do: on the fan the ring vertices get denser with N, so at eps = 0.01 each
// window holds about 0.003 N of them (time per face grows linearly, inherent); at eps = 1e-4 the
// windows stay small and the time per face is flat. The last column is the mean size of the
// smoothing windows W_eps (members + edge points, all vertices), the work the time per
// face should follow. Before the fix, the centre's crossing lookups scanned its whole row:
// N^2 at any eps.
//
//   asperity_bench_fan [MAX_FACES=200000] [SCALE=1e-4]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/roughness.h"
#include "asperity/roughness/window.h"
#include "shapes.h"

namespace {

// n faces on the edge (0, 1), their apexes on a circle around it.
asperity::TriMesh book(int n) {
  asperity::TriMesh m;
  m.V.resize(n + 2, 3);
  m.F.resize(n, 3);
  m.V.row(0) << 0, 0, 0;
  m.V.row(1) << 1, 0, 0;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    m.V.row(2 + i) << 0.5, std::cos(a), std::sin(a);
    m.F.row(i) << 0, 1, 2 + i;
  }
  return m;
}

// Mean members and edge points of the smoothing windows W_eps over all vertices: the
// work per vertex that the time per face should follow.
double mean_window(const asperity::TriMesh& m, double scale) {
  const asperity::TriMesh unit = asperity::unit_box_mesh(m);
  const asperity::Adjacency adj = asperity::build_adjacency(unit);
  asperity::WindowBuilder builder(adj);
  double sum = 0;
  int count = 0;
  for (Eigen::Index v = 0; v < unit.V.rows(); ++v, ++count) {
    const asperity::Window& w = builder.build(unit.V, static_cast<int32_t>(v), scale);
    sum += static_cast<double>(w.vertices.size() + w.edge_points.size());
  }
  return sum / count;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int max_faces = argc > 1 ? std::atoi(argv[1]) : 200000;
    const double scale = argc > 2 ? std::atof(argv[2]) : 1e-4;
    std::printf(
        "| shape | faces | eps | seconds | microseconds/face | window size (members + edge "
        "points) |\n|---|---|---|---|---|---|\n");
    for (const char* shape : {"fan", "non-manifold edge"}) {
      for (int n = 10000; n <= max_faces; n *= 2) {
        const asperity::TriMesh m = shape[0] == 'f' ? asperity::shapes::fan(n) : book(n);
        const auto t0 = std::chrono::steady_clock::now();
        const asperity::Roughness r = asperity::compute_roughness(m, {.scale = scale});
        const double s = asperity::seconds_since(t0);
        std::printf("| %s | %d | %g | %.3f | %.2f | %.1f |\n", shape, n, scale, s, 1e6 * s / n,
                    mean_window(m, scale));
        if (r.roughness.size() != m.V.rows()) return 1;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asperity_bench_fan: %s\n", e.what());
    return 1;
  }
  return 0;
}
