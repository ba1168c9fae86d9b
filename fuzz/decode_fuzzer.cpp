// libFuzzer target for the mesh decoder (`make fuzz`). The checksum is not verified, so that
// mutated streams reach the header checks, the connectivity decoder and the geometry decoder;
// any outcome but a decoded mesh or a FormatError is a bug (sanitizers abort on the rest).

#include <cstddef>
#include <cstdint>
#include <span>

#include "asperity/codec/codec.h"
#include "asperity/core/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const asperity::TriMesh mesh =
        asperity::decode_mesh(std::span<const uint8_t>(data, size), {.verify_checksum = false});
    // A decoded mesh must be self-consistent: every index refers to a decoded vertex.
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (mesh.F(f, k) < 0 || mesh.F(f, k) >= mesh.V.rows()) __builtin_trap();
  } catch (const asperity::FormatError&) {
  }
  return 0;
}
