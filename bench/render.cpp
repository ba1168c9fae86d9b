// Render speed: `asperity_bench_render MESH [REPEAT]` renders the mesh's height field (one
// view, default size and antialiasing, then all six views) and prints the best wall time of
// REPEAT runs (default 3). The target of docs/benchmarks.md: under 2 s for 1M vertices.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/io/mesh_io.h"
#include "asperity/render/render.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: asperity_bench_render MESH [REPEAT]\n");
    return 2;
  }
  try {
    const asperity::TriMesh m = asperity::read_mesh(argv[1]);
    const int repeat = argc > 2 ? std::stoi(argv[2]) : 3;
    std::vector<double> height(static_cast<size_t>(m.V.rows()));
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) height[static_cast<size_t>(v)] = m.V(v, 1);
    for (const bool all : {false, true}) {
      asperity::RenderOptions o;
      if (all) o.views = asperity::all_views();
      double best = 1e300;
      for (int k = 0; k < repeat; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        const asperity::Image image = asperity::render_field(m, height, o);
        best = std::min(best, asperity::seconds_since(t0));
      }
      std::printf(
          "render %s: %lld vertices, %lld faces, %dx%d, supersample %d, %d threads: %.3f s\n",
          all ? "6 views" : "front", static_cast<long long>(m.V.rows()),
          static_cast<long long>(m.F.rows()), o.width, o.height, o.supersample,
          asperity::thread_count(), best);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asperity_bench_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
