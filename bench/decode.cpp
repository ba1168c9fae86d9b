// Decoder speed: encodes a mesh (a file, or by default a geodesic sphere of 40,962 vertices)
// in each mode, then decodes every stream several times and prints the best wall time. This
// was the `CodecGeometry.DecodesFast` "test", which asserted nothing: timing is a benchmark.
//
//   asperity_bench_decode [MESH] [--repeat N]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/core/timing.h"
#include "asperity/io/mesh_io.h"
#include "shapes.h"

int main(int argc, char** argv) {
  try {
    std::string path;
    int repeat = 5;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--repeat" && i + 1 < argc)
        repeat = std::max(1, std::stoi(argv[++i]));
      else
        path = a;
    }
    const asperity::TriMesh mesh =
        path.empty() ? asperity::shapes::geodesic_sphere(64) : asperity::read_mesh(path);
    const char* name = path.empty() ? "geodesic sphere (n = 64)" : path.c_str();
    using asperity::QuantizationMode;
    for (const auto& [label, mode] : {std::pair{"static", QuantizationMode::Static},
                                      std::pair{"two-level", QuantizationMode::TwoLevel},
                                      std::pair{"continuous", QuantizationMode::Continuous}}) {
      const std::vector<uint8_t> bytes = asperity::encode_mesh(mesh, {.mode = mode});
      const asperity::TriMesh first = asperity::decode_mesh(bytes);
      double best = 1e9;
      for (int i = 0; i < repeat; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const asperity::TriMesh out = asperity::decode_mesh(bytes);
        best = std::min(best, asperity::seconds_since(t0));
        if (!(out.V == first.V && out.F == first.F)) {
          std::fprintf(stderr, "decode: %s: decoding is not deterministic\n", label);
          return 1;
        }
      }
      std::printf("decode %-10s %s: %ld vertices, %zu B, best of %d: %.2f ms\n", label, name,
                  static_cast<long>(first.V.rows()), bytes.size(), repeat, 1e3 * best);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decode: %s\n", e.what());
    return 2;
  }
}
