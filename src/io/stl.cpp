// STL (stereolithography), ASCII and binary. STL stores each triangle's corners by position,
// so shared vertices are recovered by merging equal positions.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/io_detail.h"

namespace asperity::detail {
namespace {

constexpr size_t kHeaderSize = 84;  // 80-byte header + uint32 triangle count
constexpr size_t kRecordSize = 50;  // normal, 3 corners (12 floats), uint16 attribute

uint64_t binary_triangle_count(std::string_view data) {
  return load_unaligned<uint32_t>(data.data() + 80, !kHostLittleEndian);
}

bool is_binary_size(std::string_view data) {
  return data.size() >= kHeaderSize &&
         kHeaderSize + kRecordSize * binary_triangle_count(data) == data.size();
}

/// ASCII STL starts with the word "solid" (binary files may too, hence the size test first).
bool starts_with_solid(std::string_view data) {
  const char* p = skip_bom(data.data(), data.data() + data.size());
  const char* end = data.data() + data.size();
  while (p < end && is_space(*p)) ++p;
  if (end - p < 5 || !iequals(std::string_view(p, 5), "solid")) return false;
  return end - p == 5 || is_space(p[5]);
}

TriMesh parse_binary(std::string_view data, const std::string& path) {
  const uint64_t count = binary_triangle_count(data);
  // Closed meshes have about half as many vertices as triangles.
  CornerMerger merger(static_cast<size_t>(count / 2 + 16));
  TriMesh mesh;
  mesh.F.resize(static_cast<Eigen::Index>(count), 3);
  const char* record = data.data() + kHeaderSize;
  int32_t* face = mesh.F.data();
  for (uint64_t t = 0; t < count; ++t, record += kRecordSize, face += 3) {
    for (int c = 0; c < 3; ++c) {
      const char* corner = record + 12 + 12 * c;
      const auto x = load_unaligned<float>(corner, !kHostLittleEndian);
      const auto y = load_unaligned<float>(corner + 4, !kHostLittleEndian);
      const auto z = load_unaligned<float>(corner + 8, !kHostLittleEndian);
      if (merger.vertex_count() == std::numeric_limits<int32_t>::max())
        throw_format(path, "too many vertices");
      face[c] = merger.insert(x, y, z);
    }
  }
  mesh.V = merger.take();
  mesh.precision = PositionPrecision::Float;
  return mesh;
}

class AsciiStlParser {
 public:
  AsciiStlParser(std::string_view data, const std::string& path)
      : begin_(data.data()),
        p_(skip_bom(data.data(), data.data() + data.size())),
        end_(data.data() + data.size()),
        path_(path),
        merger_(data.size() / 512 + 16) {}

  TriMesh parse() {
    if (!iequals(next_word(), "solid")) fail("not an ASCII STL file (no 'solid')");
    skip_rest_of_line();  // the solid's name
    while (true) {
      const std::string_view word = next_word();
      if (word.empty()) fail("truncated (no 'endsolid')");
      if (iequals(word, "endsolid")) {
        skip_rest_of_line();
        // Some tools concatenate several solids; anything else after the end is ignored.
        const char* mark = p_;
        const int64_t mark_line = line_;
        if (iequals(next_word(), "solid")) {
          skip_rest_of_line();
          continue;
        }
        p_ = mark;
        line_ = mark_line;
        break;
      }
      if (!iequals(word, "facet"))
        fail("expected 'facet' or 'endsolid', found '" + printable(word) + "'");
      parse_facet();
    }
    TriMesh mesh;
    mesh.V = merger_.take();
    mesh.F = faces_.take();
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw_format(path_, p_ == end_ ? last_line(begin_, end_) : line_, what);
  }

  std::string_view next_word() {
    while (p_ < end_ && is_space(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    const char* start = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    return {start, static_cast<size_t>(p_ - start)};
  }

  void skip_rest_of_line() { p_ = find_eol(p_, end_); }

  void expect(std::string_view keyword) {
    const std::string_view word = next_word();
    if (!iequals(word, keyword))
      fail("expected '" + std::string(keyword) + "', found '" + printable(word) + "'");
  }

  double read_double() {
    const std::string_view word = next_word();
    if (word.empty()) fail("truncated (no 'endsolid')");
    double value;
    if (!parse_double_token(word, value)) fail("malformed number '" + printable(word) + "'");
    return value;
  }

  void parse_facet() {
    std::string_view word = next_word();
    if (iequals(word, "normal")) {
      for (int c = 0; c < 3; ++c) read_double();
      word = next_word();
    }
    if (!iequals(word, "outer")) fail("expected 'outer loop', found '" + printable(word) + "'");
    expect("loop");
    corners_.clear();
    while (iequals(word = next_word(), "vertex")) {
      const double x = read_double();
      const double y = read_double();
      const double z = read_double();
      if (merger_.vertex_count() == std::numeric_limits<int32_t>::max()) fail("too many vertices");
      corners_.push_back(merger_.insert(x, y, z));
    }
    if (!iequals(word, "endloop"))
      fail("expected 'vertex' or 'endloop', found '" + printable(word) + "'");
    expect("endfacet");
    if (corners_.size() < 3)
      fail("facet with " + std::to_string(corners_.size()) + " vertices (at least 3 needed)");
    add_fan(faces_, corners_.data(), corners_.size());
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  const std::string& path_;
  int64_t line_ = 1;
  CornerMerger merger_;
  TriangleList faces_;
  std::vector<int32_t> corners_;
};

}  // namespace

bool stl_is_ascii(std::string_view data) {
  return starts_with_solid(data);
}

TriMesh parse_stl(std::string_view data, const std::string& path) {
  // The size test comes first: binary headers are free text and often begin with "solid".
  if (is_binary_size(data)) return parse_binary(data, path);
  if (starts_with_solid(data)) return AsciiStlParser(data, path).parse();
  if (data.size() < kHeaderSize)
    throw_format(path, "not an STL file (too short for binary STL: " + std::to_string(data.size()) +
                           " bytes, no 'solid')");
  // Binary records and counts hold controls and bytes above ASCII; an ASCII text file holds
  // none: a text file named .stl (an OBJ, an OFF) is said to be one, not a binary STL with an
  // absurd triangle count.
  const std::string_view head = data.substr(0, 4096);
  if (std::all_of(head.begin(), head.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return (u >= 0x20 && u < 0x7f) || (u >= '\t' && u <= '\r');
      }))
    throw_format(path,
                 "not an STL file: text that does not begin with 'solid' (an OBJ or OFF "
                 "named .stl?), and not the size of a binary STL");
  const uint64_t count = binary_triangle_count(data);
  const uint64_t got = (data.size() - kHeaderSize) / kRecordSize;
  if (got < count)
    throw_format(path, "truncated (expected " + std::to_string(count) + " triangles, got " +
                           std::to_string(got) + ")");
  throw_format(path, "binary STL of " + std::to_string(count) + " triangles must have " +
                         std::to_string(kHeaderSize + kRecordSize * count) + " bytes, not " +
                         std::to_string(data.size()));
}

void write_stl(AtomicFile& out, const TriMesh& mesh) {
  char header[kHeaderSize] = {};
  // Must not begin with "solid": some readers would then take the file for ASCII.
  const std::string_view title = "binary STL written by asperity";
  std::memcpy(header, title.data(), title.size());
  store_le(header + 80, static_cast<uint32_t>(mesh.F.rows()));
  out.write(header, sizeof header);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2));
    Eigen::Vector3d normal = (b - a).cross(c - a);
    const double length = normal.norm();
    normal = (length > 0 && std::isfinite(length)) ? Eigen::Vector3d(normal / length)
                                                   : Eigen::Vector3d::Zero();
    char* p = out.reserve(kRecordSize);
    const Eigen::Vector3d* vectors[4] = {&normal, &a, &b, &c};
    for (const Eigen::Vector3d* v : vectors)
      for (int k = 0; k < 3; ++k, p += 4) store_le(p, static_cast<float>((*v)[k]));
    store_le(p, uint16_t{0});
    out.advance_to(p + 2);
  }
}

}  // namespace asperity::detail
