// libFuzzer target for the mesh readers (`make fuzz`): the first byte picks the format (0 OFF,
// 1 PLY, 2 OBJ, 3 STL, modulo 4), the rest is the file. Any outcome but a mesh or an
// InvalidInput / FormatError is a bug (sanitizers abort on the rest); a mesh that passes
// require_valid must be self-consistent and give a finite analysis.

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const ext[] = {".off", ".ply", ".obj", ".stl"};
  // The readers take paths (they map the file); one file per fuzzing process.
  static const std::string base = "/tmp/asperity-read-fuzz-" + std::to_string(getpid());
  const std::string path = base + ext[data[0] % 4];
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    const asperity::TriMesh mesh = asperity::read_mesh(path);
    asperity::require_valid(mesh);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (mesh.F(f, k) < 0 || mesh.F(f, k) >= mesh.V.rows()) __builtin_trap();
    const asperity::MeshReport report = asperity::analyze(mesh);
    if (!std::isfinite(report.bbox.max_side())) __builtin_trap();
  } catch (const asperity::InvalidInput&) {
  } catch (const asperity::FormatError&) {
  }
  std::remove(path.c_str());
  return 0;
}
