// Writers. Every one validates its input before creating anything, then writes through
// AtomicFile so that a failure midway leaves no partial file.
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <utility>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "io/io_detail.h"

namespace asperity {
namespace detail {

void check_faces_for_writing(const TriMesh& mesh, const char* function) {
  // On the threads: parallel_for rethrows the error of the lowest face, as a plain loop would.
  const Eigen::Index nv = mesh.V.rows();
  parallel_for(Threads{}, mesh.F.rows(), [&](int64_t f) {
    for (int c = 0; c < 3; ++c) {
      const int32_t index = mesh.F(f, c);
      if (index < 0 || index >= nv)
        throw InvalidInput(std::string(function) + ": face " + std::to_string(f) +
                           " has vertex index " + std::to_string(index) + " out of range (" +
                           std::to_string(nv) + " vertices)");
    }
  });
}

void check_finite_for_writing(const TriMesh& mesh, const char* function) {
  parallel_for(Threads{}, mesh.V.rows(), [&](int64_t v) {  // the lowest vertex's error
    if (mesh.V.row(v).allFinite()) return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: vertex %lld has a non-finite coordinate (%g %g %g)",
                  function, static_cast<long long>(v), mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
    throw InvalidInput(buf);
  });
}

}  // namespace detail

namespace {

/// Computed values that are not finite are refused, never written.
void check_finite_fields(std::span<const ScalarField> fields, const char* function) {
  for (const ScalarField& field : fields) {
    // On the threads; parallel_for rethrows the error of the lowest index.
    detail::parallel_for(detail::Threads{}, static_cast<int64_t>(field.values.size()),
                         [&](int64_t i) {
                           if (std::isfinite(field.values[i])) return;
                           char buf[64];
                           std::snprintf(buf, sizeof buf, "%g", field.values[i]);
                           throw InvalidInput(std::string(function) + ": field '" + field.name +
                                              "' is " + buf + " at vertex " + std::to_string(i) +
                                              " (non-finite values are not written)");
                         });
  }
}

void check_field_sizes(std::span<const ScalarField> fields, size_t expected, const char* function,
                       const char* expected_what) {
  for (const ScalarField& field : fields) {
    if (field.values.size() != expected)
      throw InvalidInput(std::string(function) + ": field '" + field.name + "' has " +
                         std::to_string(field.values.size()) + " values, expected " +
                         std::to_string(expected) + " (" + expected_what + ")");
  }
}

/// A PLY property name is one header word; the standard names would clash with the ones the
/// writer emits itself.
void check_ply_names(std::span<const ScalarField> fields, const char* function,
                     std::set<std::string> seen) {
  for (const ScalarField& field : fields) {
    bool ok = !field.name.empty();
    for (const char c : field.name) ok = ok && c > ' ' && c < 0x7f;
    if (!ok)
      throw InvalidInput(std::string(function) + ": field name '" + field.name +
                         "' is not a property name (empty, blank or non-ASCII)");
    if (!seen.insert(field.name).second)
      throw InvalidInput(std::string(function) + ": field name '" + field.name +
                         "' is used twice or reserved");
    // The unit is the rest of a header line: printable ASCII, not starting with a blank.
    bool unit_ok = field.unit.empty() || field.unit[0] != ' ';
    for (const char c : field.unit) unit_ok = unit_ok && c >= ' ' && c < 0x7f;
    if (!unit_ok)
      throw InvalidInput(std::string(function) + ": the unit of field '" + field.name +
                         "' is not one line of printable ASCII");
  }
}

/// What write_ply and write_vtk refuse before creating anything: fields or colours that are
/// not one per vertex, bad or `reserved` names, non-finite values, bad faces or positions.
void check_map(const TriMesh& mesh, std::span<const ScalarField> fields,
               std::span<const Rgb> colors, const char* function, std::set<std::string> reserved) {
  const auto nv = static_cast<size_t>(mesh.V.rows());
  check_field_sizes(fields, nv, function, "one per vertex");
  if (!colors.empty() && colors.size() != nv)
    throw InvalidInput(std::string(function) + ": " + std::to_string(colors.size()) +
                       " colours for " + std::to_string(nv) + " vertices");
  check_ply_names(fields, function, std::move(reserved));
  check_finite_fields(fields, function);
  detail::check_faces_for_writing(mesh, function);
  detail::check_finite_for_writing(mesh, function);
}

/// RFC 4180 quoting, needed only for names holding a comma, quote or line break.
std::string csv_quoted(const std::string& name) {
  if (name.find_first_of(",\"\r\n") == std::string::npos) return name;
  std::string out = "\"";
  for (const char c : name) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void write_mesh(const std::string& path, const TriMesh& mesh, bool ascii_ply) {
  const auto format = detail::format_from_extension(path);
  if (!format) {
    const std::string target = detail::output_target(path);  // the user's name, if a temporary
    throw InvalidInput("write_mesh: unknown extension of '" + (target.empty() ? path : target) +
                       "' (expected .off, .ply, .obj or .stl)");
  }
  detail::check_faces_for_writing(mesh, "write_mesh");
  detail::check_finite_for_writing(mesh, "write_mesh");
  if (*format == MeshFormat::Stl &&
      mesh.F.rows() > static_cast<Eigen::Index>(std::numeric_limits<uint32_t>::max()))
    throw InvalidInput("write_mesh: too many faces for STL");
  detail::AtomicFile out(path);
  switch (*format) {
    case MeshFormat::Off:
      detail::write_off(out, mesh);
      break;
    case MeshFormat::Obj:
      detail::write_obj(out, mesh);
      break;
    case MeshFormat::Ply:
      if (ascii_ply) {
        detail::write_ply_ascii(out, mesh);
      } else {
        detail::write_ply_binary(out, mesh, {}, {});
      }
      break;
    case MeshFormat::Stl:
      detail::write_stl(out, mesh);
      break;
  }
  out.commit();
}

void write_ply(const std::string& path, const TriMesh& mesh, std::span<const ScalarField> fields,
               std::span<const Rgb> colors) {
  check_map(mesh, fields, colors, "write_ply", {"x", "y", "z", "red", "green", "blue"});
  detail::AtomicFile out(path);
  detail::write_ply_binary(out, mesh, fields, colors);
  out.commit();
}

void write_vtk(const std::string& path, const TriMesh& mesh, std::span<const ScalarField> fields,
               std::span<const Rgb> colors) {
  check_map(mesh, fields, colors, "write_vtk", {"RGB"});
  // Format 4.2 sizes its cell list with a 32-bit int: 4 ints per triangle.
  if (mesh.F.rows() > std::numeric_limits<int32_t>::max() / 4)
    throw InvalidInput("write_vtk: " + std::to_string(mesh.F.rows()) +
                       " triangles are more than legacy VTK can index; write PLY");
  detail::AtomicFile out(path);
  detail::write_vtk_binary(out, mesh, fields, colors);
  out.commit();
}

void write_csv(const std::string& path, std::span<const ScalarField> fields) {
  const size_t rows = fields.empty() ? 0 : fields[0].values.size();
  check_field_sizes(fields, rows, "write_csv", "as many as the first field");
  check_finite_fields(fields, "write_csv");
  detail::AtomicFile out(path);
  std::string header = "vertex";
  for (const ScalarField& field : fields) {
    header += ',';  // appended piecewise: GCC 12 warns (-Wrestrict) on "," + string at -O3
    header += csv_quoted(field.name);
  }
  header += '\n';
  out.write(header);
  detail::write_records(out, rows, 24 + 32 * fields.size(), [&](char* p, size_t i) {
    p = std::to_chars(p, p + 20, i).ptr;
    for (const ScalarField& field : fields) {
      *p++ = ',';
      p = std::to_chars(p, p + 31, field.values[i], std::chars_format::general, 9).ptr;
    }
    *p++ = '\n';
    return p;
  });
  out.commit();
}

void write_text_file(const std::string& path, const std::string& text) {
  detail::AtomicFile out(path);
  out.write(text);
  out.commit();
}

}  // namespace asperity
