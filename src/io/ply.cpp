// PLY (Stanford polygon format): ASCII and binary of either byte order.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "io/io_detail.h"

namespace asperity::detail {
namespace {

enum class PlyType : uint8_t {
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kFloat32,
  kFloat64
};

std::optional<PlyType> parse_type(std::string_view name) {
  struct Alias {
    std::string_view name;
    PlyType type;
  };
  static constexpr Alias kAliases[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUInt8},
      {"uint8", PlyType::kUInt8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16},  {"uint16", PlyType::kUInt16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUInt32},     {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const Alias& alias : kAliases)
    if (alias.name == name) return alias.type;
  return std::nullopt;
}

size_t type_size(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool is_integer(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

// One switch over the stored types for every destination type.
template <class T>
T load_as(const char* p, PlyType type, bool swap) {
  switch (type) {
    case PlyType::kInt8:
      return static_cast<T>(load_unaligned<int8_t>(p, false));
    case PlyType::kUInt8:
      return static_cast<T>(load_unaligned<uint8_t>(p, false));
    case PlyType::kInt16:
      return static_cast<T>(load_unaligned<int16_t>(p, swap));
    case PlyType::kUInt16:
      return static_cast<T>(load_unaligned<uint16_t>(p, swap));
    case PlyType::kInt32:
      return static_cast<T>(load_unaligned<int32_t>(p, swap));
    case PlyType::kUInt32:
      return static_cast<T>(load_unaligned<uint32_t>(p, swap));
    case PlyType::kFloat32:
      return static_cast<T>(load_unaligned<float>(p, swap));
    case PlyType::kFloat64:
      return static_cast<T>(load_unaligned<double>(p, swap));
  }
  return T{};
}

double load_double(const char* p, PlyType type, bool swap) {
  return load_as<double>(p, type, swap);
}

/// Only for integer types (checked when the header is read); -1 otherwise.
int64_t load_int(const char* p, PlyType type, bool swap) {
  return is_integer(type) ? load_as<int64_t>(p, type, swap) : -1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // of the items, for a list
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  int64_t line = 0;  // of its header line, for messages

  /// Bytes of one binary instance when every list is empty: a lower bound used to reject
  /// counts that the file cannot hold before anything is allocated.
  uint64_t min_binary_size() const {
    uint64_t size = 0;
    for (const PlyProperty& p : properties) size += type_size(p.is_list ? p.count_type : p.type);
    return size;
  }
  bool has_lists() const {
    for (const PlyProperty& p : properties)
      if (p.is_list) return true;
    return false;
  }
  /// "vertices", "faces", else the element's own name: for messages.
  std::string plural() const {
    if (name == "vertex") return "vertices";
    if (name == "face") return "faces";
    return "'" + name + "' elements";
  }
};

enum class Encoding { kAscii, kBinaryLittle, kBinaryBig };

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

class PlyParser {
 public:
  /// `fields`: when given, receives the scalar vertex properties other than x, y, z.
  PlyParser(std::string_view data, const std::string& path,
            std::vector<VertexField>* fields = nullptr)
      : begin_(data.data()), end_(data.data() + data.size()), path_(path), fields_(fields) {}

  TriMesh parse() {
    const char* body = parse_header();
    const bool ascii = encoding_ == Encoding::kAscii;
    // Before anything else: a count the file cannot hold is reported as truncation, whatever
    // else is wrong with it.
    if (!ascii) check_binary_counts_fit(body);
    locate_mesh_elements();

    TriMesh mesh;
    // ASCII values have no fixed size, so their counts only bound the reservations and the
    // parse itself finds (and locates) a truncation.
    if (!ascii) {
      mesh.V.resize(static_cast<Eigen::Index>(num_vertices_), 3);
      advise_huge_pages(mesh.V.data(), static_cast<size_t>(mesh.V.size()) * sizeof(double));
    }
    if (face_ >= 0) faces_.reserve(reservation(elements_[face_], body));
    if (ascii && vertex_ >= 0) ascii_vertices_.reserve(reservation(elements_[vertex_], body));

    const char* p = body;
    line_ = body_line_;
    for (size_t e = 0; e < elements_.size(); ++e) {
      const PlyElement& element = elements_[e];
      if (element.properties.empty() || element.count == 0) continue;
      const bool is_vertex = static_cast<int>(e) == vertex_;
      const bool is_face = static_cast<int>(e) == face_;
      if (encoding_ == Encoding::kAscii) {
        p = read_ascii_element(p, element, is_vertex, is_face);
      } else if (is_vertex) {
        p = read_binary_vertices(p, element, mesh.V.data());
      } else if (is_face) {
        p = read_binary_faces(p, element);
      } else {
        p = skip_binary_element(p, element);
      }
    }
    if (ascii) mesh.V = ascii_vertices_.take();
    mesh.F = faces_.take();
    mesh.precision = position_precision();
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw_format(path_, what); }
  [[noreturn]] void fail_line(const std::string& what) const { throw_format(path_, line_, what); }
  [[noreturn]] void fail_element(const PlyElement& element, const std::string& what) const {
    throw_format(path_, element.line, what);
  }
  /// `at_end`: the data ran out (ASCII), which is reported at the file's last line.
  [[noreturn]] void fail_truncated(const PlyElement& element, uint64_t got,
                                   bool at_end = false) const {
    const std::string what = "truncated (expected " + std::to_string(element.count) + " " +
                             element.plural() + ", got " + std::to_string(got) + ")";
    if (encoding_ != Encoding::kAscii) fail(what);
    throw_format(path_, at_end ? last_line(begin_, end_) : line_, what);
  }

  /// Float when every coordinate is stored in a binary type that a float holds exactly
  /// (float, 8- and 16-bit integers); ASCII values are text, int32 and double need a double.
  PositionPrecision position_precision() const {
    if (encoding_ == Encoding::kAscii || vertex_ < 0) return PositionPrecision::Double;
    for (const int k : xyz_) {
      switch (elements_[vertex_].properties[static_cast<size_t>(k)].type) {
        case PlyType::kFloat32:
        case PlyType::kInt8:
        case PlyType::kUInt8:
        case PlyType::kInt16:
        case PlyType::kUInt16:
          break;
        default:
          return PositionPrecision::Double;
      }
    }
    return PositionPrecision::Float;
  }

  // ---------------------------------------------------------------------------------- header

  /// Returns the first byte of the body.
  const char* parse_header() {
    const char* p = begin_;
    auto next_line = [&](std::string_view& line) {
      if (p >= end_) return false;
      const char* eol = find_eol(p, end_);
      line = std::string_view(p, static_cast<size_t>(eol - p));
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      p = eol < end_ ? eol + 1 : end_;
      return true;
    };
    std::string_view line;
    if (!next_line(line) || split_words(line) != std::vector<std::string_view>{"ply"})
      fail("not a PLY file (the first line is not 'ply')");
    line_ = 1;
    bool have_format = false;
    while (true) {
      if (!next_line(line)) fail("truncated header (no 'end_header' line)");
      ++line_;
      const std::vector<std::string_view> words = split_words(line);
      if (words.empty()) continue;
      const std::string_view keyword = words[0];
      if (keyword == "comment" && words.size() >= 4 && words[1] == "unit") {
        // "comment unit NAME UNIT...": the unit of vertex property NAME (asperity's writer).
        const size_t at = static_cast<size_t>(words[3].data() - line.data());
        units_.emplace_back(std::string(words[2]), std::string(line.substr(at)));
        continue;
      }
      if (keyword == "comment" && words.size() == 4 && words[1] == "scale") {
        // "comment scale NAME E": the eps of map NAME (asperity's writer); a comment that
        // is not a positive finite number is an ordinary comment.
        double scale = 0;
        const auto [end, ec] =
            std::from_chars(words[3].data(), words[3].data() + words[3].size(), scale);
        if (ec == std::errc() && end == words[3].data() + words[3].size() && std::isfinite(scale) &&
            scale > 0)
          scales_.emplace_back(std::string(words[2]), scale);
        continue;
      }
      if (keyword == "comment" || keyword == "obj_info") continue;
      if (keyword == "end_header") {
        if (words.size() != 1) fail_line("unexpected text after 'end_header'");
        break;
      }
      if (keyword == "format") {
        if (words.size() != 3) fail_line("malformed 'format' line");
        if (words[1] == "ascii") {
          encoding_ = Encoding::kAscii;
        } else if (words[1] == "binary_little_endian") {
          encoding_ = Encoding::kBinaryLittle;
        } else if (words[1] == "binary_big_endian") {
          encoding_ = Encoding::kBinaryBig;
        } else {
          fail_line("unknown PLY format '" + printable(words[1]) + "'");
        }
        if (words[2] != "1.0" && words[2] != "1")
          fail_line("unsupported PLY version '" + printable(words[2]) + "'");
        have_format = true;
      } else if (keyword == "element") {
        if (words.size() != 3) fail_line("malformed 'element' line");
        PlyElement element;
        element.name = std::string(words[1]);
        element.line = line_;
        const auto r =
            std::from_chars(words[2].data(), words[2].data() + words[2].size(), element.count);
        if (r.ec != std::errc() || r.ptr != words[2].data() + words[2].size())
          fail_line("malformed element count '" + printable(words[2]) + "'");
        elements_.push_back(std::move(element));
      } else if (keyword == "property") {
        if (elements_.empty()) fail_line("'property' before any 'element'");
        PlyProperty property = parse_property(words);
        // Two columns of one name: a reader would have to pick one silently (and the
        // report would list both under one name).
        for (const PlyProperty& earlier : elements_.back().properties)
          if (earlier.name == property.name)
            fail_line("property '" + printable(property.name) + "' of element '" +
                      printable(elements_.back().name) + "' is declared twice");
        elements_.back().properties.push_back(std::move(property));
      } else {
        fail_line("unexpected header line '" + printable(line) + "'");
      }
    }
    if (!have_format) fail("header has no 'format' line");
    swap_ = (encoding_ == Encoding::kBinaryLittle) != kHostLittleEndian &&
            encoding_ != Encoding::kAscii;
    body_line_ = line_ + 1;
    return p;
  }

  PlyProperty parse_property(const std::vector<std::string_view>& words) const {
    PlyProperty property;
    if (words.size() == 3) {
      const auto type = parse_type(words[1]);
      if (!type) fail_line("unknown property type '" + printable(words[1]) + "'");
      property.type = *type;
      property.name = std::string(words[2]);
    } else if (words.size() == 5 && words[1] == "list") {
      const auto count_type = parse_type(words[2]);
      const auto item_type = parse_type(words[3]);
      if (!count_type || !item_type)
        fail_line("unknown property type '" + printable(count_type ? words[3] : words[2]) + "'");
      if (!is_integer(*count_type)) fail_line("list count type must be an integer type");
      property.is_list = true;
      property.count_type = *count_type;
      property.type = *item_type;
      property.name = std::string(words[4]);
    } else {
      fail_line("malformed 'property' line");
    }
    return property;
  }

  void locate_mesh_elements() {
    for (size_t e = 0; e < elements_.size(); ++e) {
      const std::string& name = elements_[e].name;
      if (name == "vertex") {
        if (vertex_ >= 0) fail_element(elements_[e], "two 'vertex' elements");
        vertex_ = static_cast<int>(e);
      } else if (name == "face") {
        if (face_ >= 0) fail_element(elements_[e], "two 'face' elements");
        face_ = static_cast<int>(e);
      }
    }
    if (vertex_ >= 0) {
      const PlyElement& vertex = elements_[vertex_];
      if (vertex.count > static_cast<uint64_t>(std::numeric_limits<int32_t>::max()))
        fail_element(vertex, "too many vertices (" + std::to_string(vertex.count) + ")");
      num_vertices_ = vertex.count;
      const char* axes[3] = {"x", "y", "z"};
      for (int c = 0; c < 3; ++c) {
        for (size_t k = 0; k < vertex.properties.size(); ++k) {
          if (vertex.properties[k].name == axes[c]) {
            xyz_[c] = static_cast<int>(k);
            break;
          }
        }
        if (xyz_[c] < 0)
          fail_element(vertex, std::string("vertex element has no '") + axes[c] + "' property");
        if (vertex.properties[xyz_[c]].is_list)
          fail_element(vertex, std::string("vertex property '") + axes[c] + "' is a list");
      }
      if (fields_) {
        field_of_.assign(vertex.properties.size(), -1);
        for (size_t k = 0; k < vertex.properties.size(); ++k) {
          const PlyProperty& property = vertex.properties[k];
          if (property.is_list || static_cast<int>(k) == xyz_[0] ||
              static_cast<int>(k) == xyz_[1] || static_cast<int>(k) == xyz_[2])
            continue;
          field_of_[k] = static_cast<int>(fields_->size());
          // Values are appended as they are read: the count only bounds the reservation.
          const std::string field = field_of_ply_property(property.name);
          std::string unit;
          for (const auto& [name, u] : units_)
            if (name == field) unit = u;
          double scale = std::numeric_limits<double>::quiet_NaN();
          for (const auto& [name, e] : scales_)
            if (name == field) scale = e;
          fields_->push_back({field, {}, unit, scale});
        }
      }
    }
    if (face_ >= 0) {
      const PlyElement& face = elements_[face_];
      for (size_t k = 0; k < face.properties.size(); ++k) {
        const PlyProperty& property = face.properties[k];
        if (property.name == "vertex_indices" || property.name == "vertex_index") {
          if (!property.is_list)
            fail_element(face, "face property '" + property.name + "' is not a list");
          if (!is_integer(property.type))
            fail_element(face, "face vertex indices must have an integer type");
          indices_ = static_cast<int>(k);
          break;
        }
      }
      if (indices_ < 0 && face.count > 0)
        fail_element(face, "face element has no 'vertex_indices' list");
    }
  }

  /// Rejects binary element counts that the remaining bytes cannot hold, before anything is
  /// allocated. Exact for fixed-size elements.
  void check_binary_counts_fit(const char* body) const {
    auto available = static_cast<uint64_t>(end_ - body);
    for (const PlyElement& element : elements_) {
      if (element.properties.empty() || element.count == 0) continue;
      const uint64_t min_size = element.min_binary_size();
      if (element.count > available / min_size) fail_truncated(element, available / min_size);
      available -= element.count * min_size;
    }
  }

  /// Rows worth reserving for `element`: its count, capped by what the body could hold (an
  /// ASCII value takes at least one character and one separator).
  Eigen::Index reservation(const PlyElement& element, const char* body) const {
    const auto bytes = static_cast<uint64_t>(end_ - body) + 1;
    const uint64_t min_size =
        encoding_ == Encoding::kAscii ? 2 * element.properties.size() : element.min_binary_size();
    const uint64_t cap = min_size == 0 ? 0 : bytes / min_size;
    return static_cast<Eigen::Index>(std::min(element.count, cap));
  }

  // ---------------------------------------------------------------------------------- binary

  template <class T, bool kSwap>
  static void copy_coordinates(const char* base, size_t stride, const size_t offset[3],
                               uint64_t count, double* out) {
    // Each vertex is read and written on its own, and the first touch of the new positions
    // is spread over the threads too.
    parallel_ranges(Threads{}, static_cast<int64_t>(count), [&](int64_t first, int64_t last) {
      const char* b = base + static_cast<size_t>(first) * stride;
      double* o = out + 3 * first;
      for (int64_t i = first; i < last; ++i, b += stride, o += 3) {
        o[0] = static_cast<double>(load_unaligned<T>(b + offset[0], kSwap));
        o[1] = static_cast<double>(load_unaligned<T>(b + offset[1], kSwap));
        o[2] = static_cast<double>(load_unaligned<T>(b + offset[2], kSwap));
      }
    });
  }

  template <bool kSwap>
  static bool copy_same_type(PlyType type, const char* base, size_t stride, const size_t offset[3],
                             uint64_t count, double* out) {
    switch (type) {
      case PlyType::kFloat32:
        copy_coordinates<float, kSwap>(base, stride, offset, count, out);
        return true;
      case PlyType::kFloat64:
        copy_coordinates<double, kSwap>(base, stride, offset, count, out);
        return true;
      case PlyType::kInt32:
        copy_coordinates<int32_t, kSwap>(base, stride, offset, count, out);
        return true;
      default:
        return false;
    }
  }

  const char* read_binary_vertices(const char* p, const PlyElement& element, double* out) {
    if (!element.has_lists()) {
      size_t offset[3] = {0, 0, 0};
      PlyType type[3] = {};
      size_t stride = 0;
      for (size_t k = 0; k < element.properties.size(); ++k) {
        for (int c = 0; c < 3; ++c) {
          if (static_cast<int>(k) == xyz_[c]) {
            offset[c] = stride;
            type[c] = element.properties[k].type;
          }
        }
        stride += type_size(element.properties[k].type);
      }
      const auto available = static_cast<uint64_t>(end_ - p);
      if (element.count > available / stride) fail_truncated(element, available / stride);
      const bool same = type[0] == type[1] && type[1] == type[2];
      const bool done =
          same && (swap_ ? copy_same_type<true>(type[0], p, stride, offset, element.count, out)
                         : copy_same_type<false>(type[0], p, stride, offset, element.count, out));
      if (!done) {
        const char* base = p;
        for (uint64_t i = 0; i < element.count; ++i, base += stride, out += 3)
          for (int c = 0; c < 3; ++c) out[c] = load_double(base + offset[c], type[c], swap_);
      }
      if (fields_) {
        size_t at = 0;
        for (size_t k = 0; k < element.properties.size(); ++k) {
          const PlyType t = element.properties[k].type;
          if (field_of_[k] >= 0) {
            std::vector<double>& values = (*fields_)[static_cast<size_t>(field_of_[k])].values;
            values.resize(element.count);
            const char* base = p + at;
            for (uint64_t i = 0; i < element.count; ++i, base += stride)
              values[i] = load_double(base, t, swap_);
          }
          at += type_size(t);
        }
      }
      return p + element.count * stride;
    }
    // Lists in the vertex element (rare): walk each instance.
    for (uint64_t i = 0; i < element.count; ++i, out += 3) {
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& property = element.properties[k];
        if (property.is_list) {
          p = skip_binary_list(p, property, element, i);
          continue;
        }
        const size_t size = type_size(property.type);
        if (static_cast<size_t>(end_ - p) < size) fail_truncated(element, i);
        for (int c = 0; c < 3; ++c)
          if (static_cast<int>(k) == xyz_[c]) out[c] = load_double(p, property.type, swap_);
        if (fields_ && field_of_[k] >= 0)
          (*fields_)[static_cast<size_t>(field_of_[k])].values.push_back(
              load_double(p, property.type, swap_));
        p += size;
      }
    }
    return p;
  }

  const char* skip_binary_list(const char* p, const PlyProperty& property,
                               const PlyElement& element, uint64_t instance) const {
    const size_t count_size = type_size(property.count_type);
    if (static_cast<size_t>(end_ - p) < count_size) fail_truncated(element, instance);
    const int64_t n = load_int(p, property.count_type, swap_);
    p += count_size;
    if (n < 0) fail(element.name + " " + std::to_string(instance) + ": negative list size");
    const size_t item_size = type_size(property.type);
    if (static_cast<uint64_t>(n) > static_cast<uint64_t>(end_ - p) / item_size)
      fail_truncated(element, instance);
    return p + static_cast<size_t>(n) * item_size;
  }

  const char* skip_binary_element(const char* p, const PlyElement& element) const {
    if (!element.has_lists()) {
      const uint64_t stride = element.min_binary_size();
      const auto available = static_cast<uint64_t>(end_ - p);
      if (element.count > available / stride) fail_truncated(element, available / stride);
      return p + element.count * stride;
    }
    for (uint64_t i = 0; i < element.count; ++i) {
      for (const PlyProperty& property : element.properties) {
        if (property.is_list) {
          p = skip_binary_list(p, property, element, i);
        } else {
          const size_t size = type_size(property.type);
          if (static_cast<size_t>(end_ - p) < size) fail_truncated(element, i);
          p += size;
        }
      }
    }
    return p;
  }

  [[noreturn]] void fail_index(uint64_t face, int64_t index) const {
    fail("face " + std::to_string(face) + ": vertex index " + std::to_string(index) +
         " out of range (" + std::to_string(num_vertices_) + " vertices)");
  }

  [[noreturn]] void fail_face_size(uint64_t face, int64_t n) const {
    fail("face " + std::to_string(face) + " has " + std::to_string(n) +
         " vertices (at least 3 needed)");
  }

  /// The common layout `list uchar int vertex_indices` and nothing else, mostly triangles.
  template <bool kSwap>
  const char* read_uchar_int_faces(const char* p, const PlyElement& element) {
    const uint64_t nv = num_vertices_;
    if (const char* end = read_uchar_int_triangles<kSwap>(p, element)) return end;
    for (uint64_t f = 0; f < element.count; ++f) {
      if (p == end_) fail_truncated(element, f);
      const auto n = static_cast<uint8_t>(*p++);
      if (static_cast<size_t>(end_ - p) < 4u * n) fail_truncated(element, f);
      if (n < 3) fail_face_size(f, n);
      int32_t corners[255];
      for (unsigned k = 0; k < n; ++k) {
        const int32_t index = load_unaligned<int32_t>(p + 4 * k, kSwap);
        // A uint32 index above 2^31 reads as negative here: out of range either way.
        if (index < 0 || static_cast<uint64_t>(index) >= nv) fail_index(f, index);
        corners[k] = index;
      }
      p += 4u * n;
      if (n == 3) {
        faces_.add(corners[0], corners[1], corners[2]);
      } else {
        add_fan(faces_, corners, n);
      }
    }
    return p;
  }

  /// When every face of the element is a triangle (its 13-byte records all fit and all start
  /// with 3) reads them on the process's threads and returns the end; else returns nullptr,
  /// having read nothing, for the face-by-face reader. With triangles only, the one possible
  /// error is an index out of range, and parallel_for reports the lowest face's (its corners
  /// in order), as that reader would.
  template <bool kSwap>
  const char* read_uchar_int_triangles(const char* p, const PlyElement& element) {
    constexpr uint64_t kRecord = 13;
    if (element.count > static_cast<uint64_t>(end_ - p) / kRecord) return nullptr;
    const auto count = static_cast<int64_t>(element.count);
    const Threads threads{};
    if (parallel_count(threads, count, [&](int64_t f) { return p[f * kRecord] != 3; }) > 0)
      return nullptr;
    const uint64_t nv = num_vertices_;
    int32_t* out = faces_.append(count);
    parallel_for(threads, count, [&](int64_t f) {
      const char* q = p + f * kRecord + 1;
      for (int k = 0; k < 3; ++k) {
        const int32_t index = load_unaligned<int32_t>(q + 4 * k, kSwap);
        if (index < 0 || static_cast<uint64_t>(index) >= nv)
          fail_index(static_cast<uint64_t>(f), index);
        out[3 * f + k] = index;
      }
    });
    return p + element.count * kRecord;
  }

  const char* read_binary_faces(const char* p, const PlyElement& element) {
    const PlyProperty& list = element.properties[indices_];
    if (element.properties.size() == 1 && list.count_type == PlyType::kUInt8 &&
        (list.type == PlyType::kInt32 || list.type == PlyType::kUInt32))
      return swap_ ? read_uchar_int_faces<true>(p, element)
                   : read_uchar_int_faces<false>(p, element);

    const size_t item_size = type_size(list.type);
    const size_t count_size = type_size(list.count_type);
    for (uint64_t f = 0; f < element.count; ++f) {
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& property = element.properties[k];
        if (static_cast<int>(k) != indices_) {
          if (property.is_list) {
            p = skip_binary_list(p, property, element, f);
          } else {
            const size_t size = type_size(property.type);
            if (static_cast<size_t>(end_ - p) < size) fail_truncated(element, f);
            p += size;
          }
          continue;
        }
        if (static_cast<size_t>(end_ - p) < count_size) fail_truncated(element, f);
        const int64_t n = load_int(p, list.count_type, swap_);
        p += count_size;
        if (n < 3) fail_face_size(f, n);
        if (static_cast<uint64_t>(n) > static_cast<uint64_t>(end_ - p) / item_size)
          fail_truncated(element, f);
        polygon_.clear();
        for (int64_t c = 0; c < n; ++c, p += item_size) {
          const int64_t index = load_int(p, list.type, swap_);
          if (index < 0 || static_cast<uint64_t>(index) >= num_vertices_) fail_index(f, index);
          polygon_.push_back(static_cast<int32_t>(index));
        }
        add_fan(faces_, polygon_.data(), polygon_.size());
      }
    }
    return p;
  }

  // ----------------------------------------------------------------------------------- ascii

  /// The token at p (within the line), p left unchanged.
  std::string_view ascii_token(const char* p) const {
    const char* q = p;
    while (q < end_ && !is_space(*q)) ++q;
    return {p, static_cast<size_t>(q - p)};
  }

  /// Reads one element instance per line, keeping x y z of the vertex element and the
  /// polygons of the face element; other values are only checked to be numbers.
  const char* read_ascii_element(const char* p, const PlyElement& element, bool is_vertex,
                                 bool is_face) {
    const std::string singular = element.name;
    for (uint64_t i = 0; i < element.count; ++i) {
      // Blank lines between instances are tolerated.
      while (true) {
        p = skip_blanks(p, end_);
        if (p < end_ && *p == '\n') {
          ++p;
          ++line_;
          continue;
        }
        break;
      }
      if (p == end_) fail_truncated(element, i, /*at_end=*/true);
      double xyz[3] = {0, 0, 0};
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& property = element.properties[k];
        if (property.is_list) {
          const int64_t n = ascii_int(p, element, i, property);
          if (n < 0) fail_line(singular + " " + std::to_string(i) + ": negative list size");
          const bool indices = is_face && static_cast<int>(k) == indices_;
          if (indices) {
            if (n < 3)
              fail_line("face with " + std::to_string(n) + " vertices (at least 3 needed)");
            polygon_.clear();
          }
          for (int64_t c = 0; c < n; ++c) {
            if (indices) {
              const int64_t index = ascii_int(p, element, i, property);
              if (index < 0 || static_cast<uint64_t>(index) >= num_vertices_)
                fail_line("vertex index " + std::to_string(index) + " out of range (" +
                          std::to_string(num_vertices_) + " vertices)");
              polygon_.push_back(static_cast<int32_t>(index));
            } else {
              ascii_value(p, element, i, property);
            }
          }
          if (indices) add_fan(faces_, polygon_.data(), polygon_.size());
        } else {
          const double value = ascii_value(p, element, i, property);
          if (is_vertex) {
            for (int c = 0; c < 3; ++c)
              if (static_cast<int>(k) == xyz_[c]) xyz[c] = value;
            if (fields_ && field_of_[k] >= 0)
              (*fields_)[static_cast<size_t>(field_of_[k])].values.push_back(value);
          }
        }
      }
      if (is_vertex) ascii_vertices_.add(xyz[0], xyz[1], xyz[2]);
      p = skip_blanks(p, end_);
      if (p < end_ && *p != '\n')
        fail_line("more values than the header declares for " + singular + " " + std::to_string(i) +
                  " ('" + printable(ascii_token(p)) + "')");
    }
    return p;
  }

  /// Moves p to the next value of the current line; fails when the line ended.
  void ascii_seek_value(const char*& p, const PlyElement& element, uint64_t instance,
                        const PlyProperty& property) const {
    p = skip_blanks(p, end_);
    if (p == end_) fail_truncated(element, instance, /*at_end=*/true);
    if (*p == '\n')
      fail_line(element.name + " " + std::to_string(instance) + ": missing value for '" +
                property.name + "'");
  }

  double ascii_value(const char*& p, const PlyElement& element, uint64_t instance,
                     const PlyProperty& property) const {
    ascii_seek_value(p, element, instance, property);
    double value;
    const char* q = parse_double(p, end_, value);
    if (!q || (q < end_ && !is_space(*q)))
      fail_line("malformed number '" + printable(ascii_token(p)) + "'");
    p = q;
    return value;
  }

  int64_t ascii_int(const char*& p, const PlyElement& element, uint64_t instance,
                    const PlyProperty& property) const {
    ascii_seek_value(p, element, instance, property);
    int64_t value;
    const char* q = parse_int(p, end_, value);
    if (!q || (q < end_ && !is_space(*q)))
      fail_line("malformed integer '" + printable(ascii_token(p)) + "'");
    p = q;
    return value;
  }

  const char* begin_;
  const char* end_;
  const std::string& path_;
  Encoding encoding_ = Encoding::kAscii;
  bool swap_ = false;
  std::vector<PlyElement> elements_;
  int vertex_ = -1;
  int face_ = -1;
  int xyz_[3] = {-1, -1, -1};
  int indices_ = -1;
  uint64_t num_vertices_ = 0;
  int64_t line_ = 0;
  int64_t body_line_ = 0;
  TriangleList faces_;
  PositionList ascii_vertices_;
  std::vector<int32_t> polygon_;
  std::vector<VertexField>* fields_ = nullptr;
  std::vector<std::pair<std::string, std::string>> units_;  ///< "comment unit NAME UNIT" lines
  std::vector<std::pair<std::string, double>> scales_;      ///< "comment scale NAME E" lines
  std::vector<int> field_of_;  ///< per vertex property: index into *fields_, or -1
};

void write_header_end(AtomicFile& out, const TriMesh& mesh) {
  out.write("element face " + std::to_string(mesh.F.rows()) +
            "\nproperty list uchar int vertex_indices\nend_header\n");
}

}  // namespace

TriMesh parse_ply(std::string_view data, const std::string& path,
                  std::vector<VertexField>* fields) {
  return PlyParser(data, path, fields).parse();
}

void write_ply_ascii(AtomicFile& out, const TriMesh& mesh) {
  out.write("ply\nformat ascii 1.0\ncomment written by asperity\nelement vertex " +
            std::to_string(mesh.V.rows()) +
            "\nproperty double x\nproperty double y\nproperty double z\n");
  write_header_end(out, mesh);
  write_text_rows(out, mesh, "", "3 ", 0);
}

bool positions_fit_float(const TriMesh& mesh) {
  if (mesh.precision != PositionPrecision::Float) return false;
  const double* v = mesh.V.data();
  for (Eigen::Index i = 0; i < mesh.V.size(); ++i)
    if (static_cast<double>(static_cast<float>(v[i])) != v[i] && !std::isnan(v[i])) return false;
  return true;
}

void write_ply_binary(AtomicFile& out, const TriMesh& mesh, std::span<const ScalarField> fields,
                      std::span<const Rgb> colors) {
  // Positions in the input's precision ("nothing lost"): float only for a float source whose
  // values are all floats still, double otherwise.
  const bool float_positions = positions_fit_float(mesh);
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by asperity\n";
  for (const ScalarField& f : fields) {
    if (!f.unit.empty()) header += "comment unit " + f.name + " " + f.unit + "\n";
    if (std::isfinite(f.scale)) {
      char scale[32];  // the shortest text that reads back to the same double
      const auto end = std::to_chars(scale, scale + sizeof scale, f.scale).ptr;
      header += "comment scale " + f.name + " " + std::string(scale, end) + "\n";
    }
  }
  header += "element vertex " + std::to_string(mesh.V.rows()) + "\n";
  header += float_positions ? "property float x\nproperty float y\nproperty float z\n"
                            : "property double x\nproperty double y\nproperty double z\n";
  // A field is float unless a value is beyond the float range (it would turn into inf).
  std::vector<uint8_t> double_field(fields.size(), 0);
  size_t field_bytes = 0;
  for (size_t k = 0; k < fields.size(); ++k) {
    for (const double x : fields[k].values)
      if (std::abs(x) > std::numeric_limits<float>::max()) double_field[k] = 1;
    header += (double_field[k] ? "property double " : "property float ") +
              ply_property_of_field(fields[k].name) + "\n";
    field_bytes += double_field[k] ? 8 : 4;
  }
  // "uint8", not its synonym "uchar": meshio (7.0) decodes "uchar" as a signed int8.
  if (!colors.empty()) header += "property uint8 red\nproperty uint8 green\nproperty uint8 blue\n";
  out.write(header);
  write_header_end(out, mesh);

  const size_t position_bytes = float_positions ? 12 : 24;
  const size_t record = position_bytes + field_bytes + (colors.empty() ? 0 : 3);
  write_records(out, static_cast<size_t>(mesh.V.rows()), record, [&](char* p, size_t row) {
    const auto i = static_cast<Eigen::Index>(row);
    if (float_positions) {
      for (int c = 0; c < 3; ++c, p += 4) store_le(p, static_cast<float>(mesh.V(i, c)));
    } else {
      for (int c = 0; c < 3; ++c, p += 8) store_le(p, mesh.V(i, c));
    }
    for (size_t k = 0; k < fields.size(); ++k) {
      const double x = fields[k].values[row];
      if (double_field[k]) {
        store_le(p, x);
        p += 8;
      } else {
        store_le(p, static_cast<float>(x));
        p += 4;
      }
    }
    if (!colors.empty()) {
      const Rgb& rgb = colors[row];
      for (int c = 0; c < 3; ++c) *p++ = static_cast<char>(rgb[c]);
    }
    return p;
  });
  write_records(out, static_cast<size_t>(mesh.F.rows()), 13, [&](char* p, size_t row) {
    const auto f = static_cast<Eigen::Index>(row);
    *p++ = 3;
    for (int c = 0; c < 3; ++c, p += 4) store_le(p, mesh.F(f, c));
    return p;
  });
}

}  // namespace asperity::detail
