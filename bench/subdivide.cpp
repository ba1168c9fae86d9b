// Midpoint subdivision (every triangle into four) for the scaling benchmarks: no real mesh
// with 200K+ vertices is available, so AmO (90K) is subdivided to 360K and 1.44M vertices.
// New vertices lie on the old edges: the surface is unchanged, only the sampling is finer.

#include <cstdio>
#include <exception>
#include <string>
#include <unordered_map>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/io/mesh_io.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: asperity_bench_subdivide INPUT LEVELS OUTPUT.ply\n");
    return 2;
  }
  try {
    asperity::TriMesh m = asperity::read_mesh(argv[1]);
    const int levels = std::stoi(argv[2]);
    for (int level = 0; level < levels; ++level) {
      const auto nv = m.V.rows(), nf = m.F.rows();
      std::unordered_map<uint64_t, int32_t> midpoint;
      midpoint.reserve(static_cast<size_t>(nf) * 2);
      std::vector<double> extra;
      auto mid = [&](int32_t a, int32_t b) {
        const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
        auto [it, inserted] =
            midpoint.try_emplace(key, static_cast<int32_t>(nv + extra.size() / 3));
        if (inserted)
          for (int k = 0; k < 3; ++k) extra.push_back(0.5 * (m.V(a, k) + m.V(b, k)));
        return it->second;
      };
      asperity::Triangles F(4 * nf, 3);
      for (Eigen::Index f = 0; f < nf; ++f) {
        const int32_t a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
        const int32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
        F.row(4 * f) << a, ab, ca;
        F.row(4 * f + 1) << ab, b, bc;
        F.row(4 * f + 2) << ca, bc, c;
        F.row(4 * f + 3) << ab, bc, ca;
      }
      asperity::Positions V(nv + static_cast<Eigen::Index>(extra.size() / 3), 3);
      V.topRows(nv) = m.V;
      for (size_t i = 0; i < extra.size() / 3; ++i)
        V.row(nv + static_cast<Eigen::Index>(i)) << extra[3 * i], extra[3 * i + 1],
            extra[3 * i + 2];
      m.V = std::move(V);
      m.F = std::move(F);
    }
    asperity::write_mesh(argv[3], m);
    std::printf("%lld vertices, %lld faces -> %s\n", static_cast<long long>(m.V.rows()),
                static_cast<long long>(m.F.rows()), argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asperity_bench_subdivide: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
