// Legacy VTK output: the reader that ParaView, VisIt and meshio share. ParaView's PLY reader
// keeps only positions, faces and colours (docs/interop.md), so a map meant for ParaView is
// written here, with every field as point data.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "asperity/io/mesh_io.h"
#include "io/io_detail.h"

namespace asperity::detail {

namespace {

// One binary block: `count` values of T, big-endian, then the newline that ends the block
// (meshio checks for it).
template <class T, class Get>
void write_block(AtomicFile& out, size_t count, size_t per_item, Get get) {
  constexpr size_t kChunk = 4096;
  for (size_t i = 0; i < count;) {
    const size_t n = std::min(kChunk, count - i);
    char* p = out.reserve(n * per_item * sizeof(T));
    for (size_t j = 0; j < n; ++j, ++i)
      for (size_t c = 0; c < per_item; ++c, p += sizeof(T)) store_be(p, static_cast<T>(get(i, c)));
    out.advance_to(p);
  }
  out.write("\n");
}

}  // namespace

void write_vtk_binary(AtomicFile& out, const TriMesh& mesh, std::span<const ScalarField> fields,
                      std::span<const Rgb> colors) {
  const auto nv = static_cast<size_t>(mesh.V.rows());
  const auto nf = static_cast<size_t>(mesh.F.rows());
  // The same precision rules as the PLY: positions as the input had them, a field as float
  // unless a value is beyond the float range.
  const bool float_positions = positions_fit_float(mesh);
  out.write(
      "# vtk DataFile Version 4.2\nwritten by asperity\nBINARY\nDATASET "
      "UNSTRUCTURED_GRID\nPOINTS " +
      std::to_string(nv) + (float_positions ? " float\n" : " double\n"));
  const auto position = [&](size_t i, size_t c) {
    return mesh.V(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c));
  };
  if (float_positions) {
    write_block<float>(out, nv, 3, position);
  } else {
    write_block<double>(out, nv, 3, position);
  }
  out.write("CELLS " + std::to_string(nf) + " " + std::to_string(4 * nf) + "\n");
  write_block<int32_t>(out, nf, 4, [&](size_t f, size_t c) {
    return c == 0 ? 3 : mesh.F(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(c - 1));
  });
  out.write("CELL_TYPES " + std::to_string(nf) + "\n");
  write_block<int32_t>(out, nf, 1, [](size_t, size_t) { return 5; });  // VTK_TRIANGLE
  if (fields.empty() && colors.empty()) return;
  out.write("POINT_DATA " + std::to_string(nv) + "\n");
  for (const ScalarField& f : fields) {
    bool wide = false;
    for (const double x : f.values) wide = wide || std::abs(x) > std::numeric_limits<float>::max();
    out.write("SCALARS " + f.name + (wide ? " double" : " float") + " 1\nLOOKUP_TABLE default\n");
    const auto value = [&](size_t i, size_t) { return f.values[i]; };
    if (wide) {
      write_block<double>(out, nv, 1, value);
    } else {
      write_block<float>(out, nv, 1, value);
    }
  }
  if (!colors.empty()) {
    out.write("COLOR_SCALARS RGB 3\n");
    write_block<uint8_t>(out, nv, 3, [&](size_t i, size_t c) { return colors[i][c]; });
  }
}

}  // namespace asperity::detail
