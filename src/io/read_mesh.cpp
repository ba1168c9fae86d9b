// Format detection and the read_mesh dispatch.
#include <chrono>
#include <string>
#include <utility>

#include "asperity/core/timing.h"
#include "asperity/io/mesh_io.h"
#include "io/io_detail.h"

namespace asperity {
namespace detail {

std::optional<MeshFormat> format_from_extension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (iequals(ext, ".off")) return MeshFormat::Off;
  if (iequals(ext, ".ply")) return MeshFormat::Ply;
  if (iequals(ext, ".obj")) return MeshFormat::Obj;
  if (iequals(ext, ".stl")) return MeshFormat::Stl;
  return std::nullopt;
}

std::optional<MeshFormat> format_from_content(std::string_view head, uint64_t size) {
  if (head.starts_with("ply") && (head.size() == 3 || head[3] == '\n' || head[3] == '\r'))
    return MeshFormat::Ply;
  // A binary STL is recognised by its size alone, which needs the real file size: `head` may
  // be only the first bytes.
  if (head.size() >= 84) {
    const auto count = load_unaligned<uint32_t>(head.data() + 80, !kHostLittleEndian);
    if (84 + 50 * uint64_t{count} == size) return MeshFormat::Stl;
  }
  if (stl_is_ascii(head)) return MeshFormat::Stl;

  // OFF and OBJ: the first word that is not in a comment.
  const char* p = skip_bom(head.data(), head.data() + head.size());
  const char* end = head.data() + head.size();
  while (p < end) {
    while (p < end && is_space(*p)) ++p;
    if (p < end && *p == '#') {
      p = find_eol(p, end);
      continue;
    }
    break;
  }
  const char* word_end = p;
  while (word_end < end && !is_space(*word_end) && *word_end != '#') ++word_end;
  const auto word = std::string_view(p, static_cast<size_t>(word_end - p));
  if (word.empty()) return std::nullopt;
  if (is_off_keyword(word)) return MeshFormat::Off;
  for (std::string_view directive :
       {"v", "vn", "vt", "vp", "f", "g", "o", "s", "l", "p", "mtllib", "usemtl"})
    if (word == directive) return MeshFormat::Obj;
  return std::nullopt;
}

}  // namespace detail

namespace {

constexpr const char* kUnknownFormat =
    ": unknown mesh format (neither the extension nor the content is OFF, PLY, OBJ or STL)";

}  // namespace

MeshFormat detect_format(const std::string& path) {
  if (const auto format = detail::format_from_extension(path)) return *format;
  // 4 KiB covers any plausible comment block before an OFF or OBJ header.
  const detail::FileData head = detail::FileData::read(path, 4096);
  if (const auto format = detail::format_from_content(head.view(), detail::file_size(path)))
    return *format;
  throw FormatError(path + kUnknownFormat);
}

TriMesh read_mesh(const std::string& path) {
  const detail::FileData data = detail::FileData::read(path);
  std::optional<MeshFormat> format = detail::format_from_extension(path);
  if (!format) format = detail::format_from_content(data.view(), data.size());
  if (!format) throw FormatError(path + kUnknownFormat);
  switch (*format) {
    case MeshFormat::Off:
      return detail::parse_off(data.view(), path);
    case MeshFormat::Ply:
      return detail::parse_ply(data.view(), path);
    case MeshFormat::Obj:
      return detail::parse_obj(data.view(), path);
    case MeshFormat::Stl:
      return detail::parse_stl(data.view(), path);
  }
  throw FormatError(path + kUnknownFormat);
}

PreparedMesh read_prepared_mesh(const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  TriMesh mesh = read_mesh(path);
  const double read_seconds = seconds_since(t0);
  PreparedMesh p = prepare_mesh(std::move(mesh));
  p.path = path;
  p.read_seconds = read_seconds;
  return p;
}

std::string read_file(const std::string& path) {
  return std::string(detail::FileData::read(path).view());
}

MeshWithFields read_mesh_with_fields(const std::string& path) {
  MeshWithFields out;
  const detail::FileData data = detail::FileData::read(path);
  std::optional<MeshFormat> format = detail::format_from_extension(path);
  if (!format) format = detail::format_from_content(data.view(), data.size());
  if (format == MeshFormat::Ply) {
    out.mesh = detail::parse_ply(data.view(), path, &out.fields);
    return out;
  }
  out.mesh = read_mesh(path);
  return out;
}

}  // namespace asperity
