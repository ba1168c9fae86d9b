// The streaming splitter (docs/algorithms.md section 10, "Streaming"): a mesh file cut into
// the tiles of plan_tiles()/extract_tile(), byte for byte, with memory bounded by the tile size
// instead of the mesh. Every pass reads or writes files in the tile directory:
//   1. the input to positions (input order) and faces.bin (binary little-endian PLY streamed;
//      any other file read whole, then released: the documented fallback);
//   2. the faces, with their corners' positions through a fixed-size block cache: the box of
//      the referenced vertices, the longest edge and the edges' sum;
//   3. the Morton codes, bucketed by their high bits (a fixed histogram) into files of at most
//      about a tile's vertices, each sorted in memory: the global spatial order;
//   4. the sorted positions: the group extent g (reported) and the halo terms.
// Then, without a width (the per-group halo):
//   5. the vertices and the faces into files by coarse cell (about H/8 across), the ranks by
//      input vertex through a file (4M vertices a pass over the sorted file);
//   6-7. per tile: the per-group rule (halo_rule.h) over those files, reading only the cells
//      and the traversal groups it reaches, and the tile file from what it needs.
// With a width (the distance halo):
//   5. the cells of side H/4 with the tiles whose cores they hold, and for every occupied cell
//      the tiles within 5 cells (what a cell costs is geometric: it does not grow with the
//      vertex count); then the sorted positions again, a traversal group at a time: each
//      group's 64 records appended to the vertex file of every tile it touches;
//   6. the faces, again through the cache: each face appended to the face file of every tile
//      that holds its three corners;
//   7. per tile: its vertex and face files into tile_K.bin, the layout of extract_tile().

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/tiles/tiles.h"
#include "core/spatial_order.h"
#include "tiles/halo_rule.h"
#include "tiles/tile_io.h"
#include "tiles/tiles_detail.h"

namespace asperity::tiles {
namespace {

using Point = std::array<double, 3>;

// A FILE* that closes itself; write errors are reported when it is closed on purpose.
class File {
 public:
  File(const std::string& path, const char* mode)
      : path_(path), f_(std::fopen(path.c_str(), mode)) {
    if (!f_) throw IoError("tiles: cannot open " + path);
  }
  File(File&& o) noexcept : path_(std::move(o.path_)), f_(std::exchange(o.f_, nullptr)) {}
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File() {
    if (f_) std::fclose(f_);
  }
  template <class T>
  void write(const T* p, size_t n) {
    if (n && std::fwrite(p, sizeof(T), n, f_) != n) throw IoError("tiles: cannot write " + path_);
  }
  template <class T>
  size_t read(T* p, size_t n) {
    return std::fread(p, sizeof(T), n, f_);
  }
  void close() {
    if (std::fclose(std::exchange(f_, nullptr)) != 0) throw IoError("tiles: cannot write " + path_);
  }
  std::FILE* get() const { return f_; }

 private:
  std::string path_;
  std::FILE* f_;
};

// Every record of a file of T, in chunks of 64K.
template <class T, class Fn>
void for_each_record(const std::string& path, Fn fn) {
  File in(path, "rb");
  std::vector<T> chunk(65536);
  int64_t i = 0;
  for (size_t got; (got = in.read(chunk.data(), chunk.size())) > 0;)
    for (size_t j = 0; j < got; ++j) fn(i++, chunk[j]);
}

template <class T>
std::vector<T> read_all(const std::string& path) {
  std::vector<T> out;
  for_each_record<T>(path, [&](int64_t, const T& r) { out.push_back(r); });
  return out;
}

// Reads `bytes` at `offset` of an open file whole.
void read_at(int fd, void* data, size_t bytes, off_t offset, const std::string& path) {
  auto* to = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t r = ::pread(fd, to, bytes, offset);
    if (r <= 0 && errno != EINTR) throw IoError("tiles: cannot read " + path);
    if (r <= 0) continue;
    to += r, offset += r, bytes -= static_cast<size_t>(r);
  }
}

// Records of a file of T by index (positions by input vertex, ranks by input vertex), through
// kSlots cached blocks of kBlock records (6 MB of positions): faces mostly name nearby
// vertices; any order works, only slower.
template <class T>
class BlockCache {
 public:
  static constexpr int64_t kBlock = 1024, kSlots = 256;
  BlockCache(const std::string& path, int64_t n)
      : n_(n), fd_(::open(path.c_str(), O_RDONLY)), path_(path) {
    if (fd_ < 0) throw IoError("tiles: cannot read " + path);
    slot_of_.assign(static_cast<size_t>((n + kBlock - 1) / kBlock), -1);
    block_of_.assign(kSlots, -1);
    data_.resize(static_cast<size_t>(kSlots * kBlock));
  }
  BlockCache(const BlockCache&) = delete;
  BlockCache& operator=(const BlockCache&) = delete;
  ~BlockCache() { ::close(fd_); }
  const T& operator()(int64_t v) {
    const int64_t b = v / kBlock;
    int32_t s = slot_of_[static_cast<size_t>(b)];
    if (s < 0) {
      s = static_cast<int32_t>(hand_);
      hand_ = (hand_ + 1) % kSlots;
      if (block_of_[static_cast<size_t>(s)] >= 0)
        slot_of_[static_cast<size_t>(block_of_[static_cast<size_t>(s)])] = -1;
      block_of_[static_cast<size_t>(s)] = b;
      slot_of_[static_cast<size_t>(b)] = s;
      const int64_t count = std::min(kBlock, n_ - b * kBlock);
      read_at(fd_, &data_[static_cast<size_t>(s * kBlock)], static_cast<size_t>(count) * sizeof(T),
              static_cast<off_t>(b * kBlock * static_cast<int64_t>(sizeof(T))), path_);
    }
    return data_[static_cast<size_t>(s * kBlock + v - b * kBlock)];
  }

 private:
  int64_t n_;
  int fd_;
  std::string path_;
  int64_t hand_ = 0;
  std::vector<int32_t> slot_of_;  // per block of the file (4 bytes per 1024 records)
  std::vector<int64_t> block_of_;
  std::vector<T> data_;
};
using PositionCache = BlockCache<Point>;

// ------------------------------------------------------------------ pass 1: the input

enum class Ty { I8, U8, I16, U16, I32, U32, F32, F64 };

std::optional<Ty> type_named(std::string_view s) {
  static const std::pair<std::string_view, Ty> names[] = {
      {"char", Ty::I8},   {"int8", Ty::I8},     {"uchar", Ty::U8},   {"uint8", Ty::U8},
      {"short", Ty::I16}, {"int16", Ty::I16},   {"ushort", Ty::U16}, {"uint16", Ty::U16},
      {"int", Ty::I32},   {"int32", Ty::I32},   {"uint", Ty::U32},   {"uint32", Ty::U32},
      {"float", Ty::F32}, {"float32", Ty::F32}, {"double", Ty::F64}, {"float64", Ty::F64}};
  for (const auto& [name, t] : names)
    if (name == s) return t;
  return std::nullopt;
}

size_t size_of(Ty t) {
  constexpr size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return sizes[static_cast<int>(t)];
}

template <class T>
T load(const char* p) {
  T x;
  std::memcpy(&x, p, sizeof x);
  return x;
}

// A stored scalar as read_mesh's PLY parser converts it: a plain cast of the stored type, to
// double for a coordinate, to int64_t for a list count or a vertex index (is_int() types only).
template <class To>
To as(const char* p, Ty t) {
  switch (t) {
    case Ty::I8:
      return static_cast<To>(load<int8_t>(p));
    case Ty::U8:
      return static_cast<To>(load<uint8_t>(p));
    case Ty::I16:
      return static_cast<To>(load<int16_t>(p));
    case Ty::U16:
      return static_cast<To>(load<uint16_t>(p));
    case Ty::I32:
      return static_cast<To>(load<int32_t>(p));
    case Ty::U32:
      return static_cast<To>(load<uint32_t>(p));
    case Ty::F32:
      return static_cast<To>(load<float>(p));
    case Ty::F64:
      return static_cast<To>(load<double>(p));
  }
  return 0;
}
bool is_int(Ty t) {
  return t != Ty::F32 && t != Ty::F64;
}

struct Prop {
  std::string name;
  Ty type = Ty::F32;
  bool list = false;
  Ty count = Ty::U8;
};
struct Elem {
  std::string name;
  uint64_t count = 0;
  std::vector<Prop> props;
};

// Buffered reading of a file from its start.
class Input {
 public:
  explicit Input(const std::string& path) : file_(path, "rb"), buf_(1 << 20) {}
  // n bytes, or nullptr at the end of the file.
  const char* take(size_t n) {
    if (len_ - at_ < n) {
      std::memmove(buf_.data(), buf_.data() + at_, len_ - at_);
      len_ -= at_, at_ = 0;
      if (n > buf_.size()) buf_.resize(n);
      for (size_t r; len_ < n && (r = file_.read(buf_.data() + len_, buf_.size() - len_)) > 0;)
        len_ += r;
      if (len_ < n) return nullptr;
    }
    const char* p = buf_.data() + at_;
    at_ += n;
    return p;
  }
  bool line(std::string& out) {
    out.clear();
    for (const char* c; (c = take(1)) != nullptr && *c != '\n';) {
      out += *c;
      if (out.size() > 4096) return false;
    }
    if (!out.empty() && out.back() == '\r') out.pop_back();
    return true;
  }

 private:
  File file_;
  std::vector<char> buf_;
  size_t at_ = 0, len_ = 0;
};

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

// The header of a binary little-endian PLY that this reader streams (one vertex element with
// scalar x, y, z; one face element with an integer vertex_indices list; other elements without
// lists); nullopt for anything else, which read_mesh() then reads (and reports) as usual.
std::optional<std::vector<Elem>> streamable_header(Input& in) {
  std::string line;
  if (std::endian::native != std::endian::little || !in.line(line) ||
      words_of(line) != std::vector<std::string>{"ply"})
    return std::nullopt;
  std::vector<Elem> elems;
  bool format = false;
  while (true) {
    if (!in.line(line)) return std::nullopt;
    const auto w = words_of(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header" && w.size() == 1) break;
    if (w[0] == "format" && w.size() == 3 && w[1] == "binary_little_endian" &&
        (w[2] == "1.0" || w[2] == "1")) {
      format = true;
    } else if (w[0] == "element" && w.size() == 3) {
      Elem e;
      e.name = w[1];
      const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size()) return std::nullopt;
      elems.push_back(std::move(e));
    } else if (w[0] == "property" && !elems.empty() && (w.size() == 3 || w.size() == 5)) {
      Prop p;
      const auto t = type_named(w.size() == 3 ? w[1] : w[3]);
      const auto c = w.size() == 5 ? type_named(w[2]) : std::optional<Ty>(Ty::U8);
      if (!t || !c || (w.size() == 5 && (w[1] != "list" || !is_int(*c)))) return std::nullopt;
      p.name = w.back(), p.type = *t, p.list = w.size() == 5, p.count = *c;
      for (const Prop& q : elems.back().props)
        if (q.name == p.name) return std::nullopt;
      elems.back().props.push_back(p);
    } else {
      return std::nullopt;
    }
  }
  int vertex = 0, face = 0;
  for (const Elem& e : elems) {
    vertex += e.name == "vertex", face += e.name == "face";
    for (const Prop& p : e.props)
      if (p.list && e.name != "face") return std::nullopt;
    if (e.name == "vertex") {
      if (e.count > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) return std::nullopt;
      for (const char* axis : {"x", "y", "z"})
        if (std::none_of(e.props.begin(), e.props.end(),
                         [&](const Prop& p) { return p.name == axis; }))
          return std::nullopt;
    }
    if (e.name == "face" && std::none_of(e.props.begin(), e.props.end(), [](const Prop& p) {
          return p.list && is_int(p.type) &&
                 (p.name == "vertex_indices" || p.name == "vertex_index");
        }))
      return std::nullopt;
  }
  if (!format || vertex != 1 || face > 1) return std::nullopt;
  return elems;
}

[[noreturn]] void truncated(const std::string& path, const Elem& e, uint64_t got) {
  const std::string what = e.name == "vertex" ? "vertices"
                           : e.name == "face" ? "faces"
                                              : "'" + e.name + "' elements";
  throw FormatError(path + ": truncated (expected " + std::to_string(e.count) + " " + what +
                    ", got " + std::to_string(got) + ")");
}

void check_finite(const Point& p, int64_t v) {
  if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) return;
  std::ostringstream msg;  // the words of require_valid()
  msg << "non-finite coordinate at vertex " << v << " (" << p[0] << ' ' << p[1] << ' ' << p[2]
      << ')';
  throw InvalidInput(msg.str());
}

// Pass 1: positions (n x 3 doubles) and faces.bin (triangles, int32); returns {n, faces}.
std::pair<int64_t, int64_t> read_input(const std::string& input, const std::string& positions,
                                       const std::string& faces_path) {
  File pos(positions, "wb"), faces(faces_path, "wb");
  int64_t n = 0, nf = 0;
  Input in(input);
  const auto elems = streamable_header(in);
  if (!elems) {
    // Text formats and unusual PLYs: read whole (the mesh is released before the next pass).
    const TriMesh m = read_mesh(input);
    require_valid(m);
    pos.write(m.V.data(), static_cast<size_t>(m.V.size()));
    faces.write(m.F.data(), static_cast<size_t>(m.F.size()));
    n = m.V.rows(), nf = m.F.rows();
  } else {
    uint64_t vertices = 0;
    for (const Elem& e : *elems)
      if (e.name == "vertex") vertices = e.count;
    std::vector<int64_t> polygon;
    for (const Elem& e : *elems) {
      for (uint64_t i = 0; i < e.count; ++i) {
        Point p{};
        for (const Prop& q : e.props) {
          if (!q.list) {
            const char* b = in.take(size_of(q.type));
            if (!b) truncated(input, e, i);
            for (int k = 0; k < 3; ++k)
              if (e.name == "vertex" && q.name == std::string_view(&"xyz"[k], 1))
                p[k] = as<double>(b, q.type);
            continue;
          }
          const char* c = in.take(size_of(q.count));
          if (!c) truncated(input, e, i);
          const auto count = as<int64_t>(c, q.count);
          const bool indices = q.name == "vertex_indices" || q.name == "vertex_index";
          if (count < 0)
            throw FormatError(input + ": face " + std::to_string(i) + ": negative list size");
          if (indices && count < 3)
            throw FormatError(input + ": face " + std::to_string(i) + " has " +
                              std::to_string(count) + " vertices (at least 3 needed)");
          // A corrupt count must not become a huge buffer: lists here are polygons.
          if (count > (1 << 24))
            throw FormatError(input + ": " + e.name + " " + std::to_string(i) + ": a list of " +
                              std::to_string(count) + " items");
          const char* items = in.take(static_cast<size_t>(count) * size_of(q.type));
          if (!items) truncated(input, e, i);
          if (!indices) continue;
          polygon.clear();
          for (int64_t k = 0; k < count; ++k) {
            const auto v = as<int64_t>(items + k * static_cast<int64_t>(size_of(q.type)), q.type);
            if (v < 0 || static_cast<uint64_t>(v) >= vertices)
              throw FormatError(input + ": face " + std::to_string(i) + ": vertex index " +
                                std::to_string(v) + " out of range (" + std::to_string(vertices) +
                                " vertices)");
            polygon.push_back(v);
          }
          for (size_t k = 2; k < polygon.size(); ++k) {  // a fan, as read_mesh()
            const int32_t tri[3] = {static_cast<int32_t>(polygon[0]),
                                    static_cast<int32_t>(polygon[k - 1]),
                                    static_cast<int32_t>(polygon[k])};
            faces.write(tri, 3);
            ++nf;
          }
        }
        if (e.name == "vertex") {
          check_finite(p, n++);
          pos.write(p.data(), 3);
        }
      }
    }
    if (nf == 0) throw InvalidInput("empty mesh: no faces");
  }
  pos.close();
  faces.close();
  return {n, nf};
}

// ------------------------------------------------------------------ the passes

struct SortRecord {
  uint64_t code;
  int64_t id;
  Point p;
};
struct Ranked {  // a vertex in the global order
  Point p;
  int64_t id;
};
struct TileVertex {  // a record of a tile's vertex file
  Point p;
  int64_t id;     // -1: padding of a group, outside the tile
  int64_t depth;  // Tile::depth: 0 in the core, kUnneeded for the padding
};
using Tri = std::array<int32_t, 3>;

// Pass 3: the positions in the global spatial order (detail::spatial_order's codes and ties),
// sorted a bucket of at most about `budget` vertices at a time.
void sort_spatially(const std::string& positions, const std::string& sorted, const std::string& dir,
                    const BoundingBox& box, int64_t n, int64_t budget) {
  const double L = box.max_side();
  const double scale = L > 0 ? 2097151.0 / L : 0.0;
  auto code = [&](const Point& p) {
    uint64_t c = 0;
    for (int k = 0; k < 3; ++k) {
      const double q = std::clamp((p[k] - box.min[k]) * scale, 0.0, 2097151.0);
      c |= asperity::detail::spread_bits_3(static_cast<uint64_t>(q)) << k;
    }
    return c;
  };
  constexpr int kShift = 45;  // 18 high bits of the 63: a histogram of 2 MB
  std::vector<int64_t> histogram(size_t{1} << 18, 0);
  for_each_record<Point>(positions,
                         [&](int64_t, const Point& p) { ++histogram[code(p) >> kShift]; });
  budget = std::max(budget, n / 256 + 1);  // at most about 256 bucket files open
  std::vector<int32_t> bucket_of(histogram.size());
  int32_t buckets = 0;
  for (int64_t b = 0, held = 0; b < static_cast<int64_t>(histogram.size()); ++b) {
    if (held > 0 && held + histogram[static_cast<size_t>(b)] > budget) ++buckets, held = 0;
    held += histogram[static_cast<size_t>(b)];
    bucket_of[static_cast<size_t>(b)] = buckets;
  }
  ++buckets;
  histogram = {};
  auto bucket_path = [&](int b) { return dir + "/split_bucket_" + std::to_string(b) + ".tmp"; };
  {
    std::vector<File> out;
    for (int b = 0; b < buckets; ++b) out.emplace_back(bucket_path(b), "wb");
    for_each_record<Point>(positions, [&](int64_t v, const Point& p) {
      const SortRecord r{code(p), v, p};
      out[static_cast<size_t>(bucket_of[r.code >> kShift])].write(&r, 1);
    });
    for (File& f : out) f.close();
  }
  File out(sorted, "wb");
  for (int b = 0; b < buckets; ++b) {
    std::vector<SortRecord> rs = read_all<SortRecord>(bucket_path(b));
    std::remove(bucket_path(b).c_str());
    std::sort(rs.begin(), rs.end(), [](const SortRecord& x, const SortRecord& y) {
      return x.code != y.code ? x.code < y.code : x.id < y.id;
    });
    for (const SortRecord& r : rs) {
      const Ranked k{r.p, r.id};
      out.write(&k, 1);
    }
  }
  out.close();
}

// Each traversal group (64 consecutive ranks) of the sorted file.
template <class Fn>
void for_each_group(const std::string& sorted, Fn fn) {
  std::vector<Ranked> group;
  int64_t first = 0;
  for_each_record<Ranked>(sorted, [&](int64_t r, const Ranked& k) {
    if (group.empty()) first = r;
    group.push_back(k);
    if (static_cast<int64_t>(group.size()) == detail::kGroup) fn(first, group), group.clear();
  });
  if (!group.empty()) fn(first, group);
}

// The tile files, in the layout of extract_tile(): 64 vertices at the box's min corner, the
// groups' records, the max corner; the faces (tile vertices) and the thin face; the ids; the
// depths (Tile::depth).
struct TileWriter {
  std::string dir;
  BoundingBox box;
  int64_t held = 0, largest = 0;  // tile vertices, with the padding
  // face(i): the i-th of `faces` faces, as tile vertices.
  template <class Face>
  void write(int k, const std::vector<TileVertex>& vs, size_t faces, Face face) {
    const double L = box.max_side();
    const int64_t rows = detail::kGroup + static_cast<int64_t>(vs.size()) + 1;
    held += rows;
    largest = std::max(largest, rows);
    detail::write_atomically(detail::tile_path(dir, k), [&](std::ofstream& out) {
      const int64_t head[2] = {rows, static_cast<int64_t>(faces) + 1};
      detail::put(out, head, 2);
      for (int64_t i = 0; i < detail::kGroup; ++i) {
        Point p{box.min[0], box.min[1], box.min[2]};
        if (i == 1) p[0] += 1e-9 * L;
        detail::put(out, p.data(), 3);
      }
      for (const TileVertex& v : vs) detail::put(out, v.p.data(), 3);
      detail::put(out, box.max.data(), 3);
      for (size_t i = 0; i < faces; ++i) detail::put(out, face(i).data(), 3);
      const int32_t thin[3] = {0, 1, static_cast<int32_t>(rows - 1)};
      detail::put(out, thin, 3);
      const std::vector<int64_t> pad(detail::kGroup, -1);
      detail::put(out, pad.data(), pad.size());
      for (const TileVertex& v : vs) detail::put(out, &v.id, 1);
      detail::put(out, pad.data(), 1);
      const std::vector<uint8_t> no(detail::kGroup, kUnneeded);
      detail::put(out, no.data(), no.size());
      for (const TileVertex& v : vs) {
        const auto d = static_cast<uint8_t>(v.depth);
        detail::put(out, &d, 1);
      }
      detail::put(out, no.data(), 1);
    });
  }
};

// ------------------------------------------------------------------ the per-group halo

// The per-group rule (halo_rule.h) reads the mesh where it looks only: the vertices and the
// faces are written into files by coarse cell (a block of ratio^3 of the rule's cells, about
// H/8 across, so that their index is geometric like the distance cells), and each tile loads
// the coarse cells the rule reaches, the traversal groups it names from the sorted file.
struct CellVertex {
  Point p;
  int64_t rank;
};
struct CellFace {
  int64_t f;  // its index in faces.bin: the tile keeps the mesh's face order
  int32_t r[3];
  int32_t unused;
};
struct Bucket {  // a coarse cell's records in the two cell files
  int64_t v_first = 0, v_count = 0, f_first = 0, f_count = 0;
};

int64_t floor_div(int64_t a, int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

struct CellIndex {
  BoundingBox box;
  double side = 0;    // the rule's cells
  int64_t ratio = 1;  // a coarse cell: ratio^3 rule cells
  std::unordered_map<uint64_t, int32_t> id;
  std::vector<Bucket> bucket;
  std::array<int64_t, 3> coarse(const std::array<int64_t, 3>& c) const {
    return {floor_div(c[0], ratio), floor_div(c[1], ratio), floor_div(c[2], ratio)};
  }
  std::array<int64_t, 3> coarse_of(const Point& p) const {
    return coarse(detail::cell_of(p.data(), box, side));
  }
  int32_t find(const std::array<int64_t, 3>& cc) const {
    const auto it = id.find(detail::cell_key(cc[0], cc[1], cc[2]));
    return it == id.end() ? -1 : it->second;
  }
};

// Records into the buckets of one file, each bucket a run from its offset, through a buffer of
// a few records per bucket.
template <class Rec>
class BucketWriter {
 public:
  BucketWriter(const std::string& path, std::vector<int64_t> first)
      : file_(path, "wb"), next_(std::move(first)), buf_(next_.size()) {}
  void add(size_t b, const Rec& r) {
    buf_[b].push_back(r);
    if (buf_[b].size() == kBuffer) flush(b);
  }
  void close() {
    for (size_t b = 0; b < buf_.size(); ++b) flush(b);
    file_.close();
  }

 private:
  static constexpr size_t kBuffer = 16;
  void flush(size_t b) {
    if (buf_[b].empty()) return;
    if (::fseeko(file_.get(), static_cast<off_t>(next_[b] * static_cast<int64_t>(sizeof(Rec))),
                 SEEK_SET) != 0)
      throw IoError("tiles: cannot seek in a cell file");
    file_.write(buf_[b].data(), buf_[b].size());
    next_[b] += static_cast<int64_t>(buf_[b].size());
    buf_[b].clear();
  }
  File file_;
  std::vector<int64_t> next_;
  std::vector<std::vector<Rec>> buf_;
};

// Writes the cell files (and the ranks by input vertex they need), returns their index.
CellIndex write_cell_files(const std::string& dir, const std::string& sorted,
                           const std::string& positions, int64_t n, const BoundingBox& box,
                           double side, int64_t ratio) {
  CellIndex ix;
  ix.box = box, ix.side = side, ix.ratio = ratio;
  auto bucket_of = [&](const Point& p) {
    const auto cc = ix.coarse_of(p);
    const auto it = ix.id.try_emplace(detail::cell_key(cc[0], cc[1], cc[2]),
                                      static_cast<int32_t>(ix.bucket.size()));
    if (it.second) ix.bucket.emplace_back();
    return static_cast<size_t>(it.first->second);
  };
  const std::string rank_path = dir + "/split_rank.tmp";
  for_each_record<Ranked>(sorted,
                          [&](int64_t, const Ranked& k) { ++ix.bucket[bucket_of(k.p)].v_count; });
  {
    // The ranks by input vertex, 4M vertices (16 MB) per pass over the sorted file.
    constexpr int64_t kChunk = int64_t{1} << 22;
    File out(rank_path, "wb");
    std::vector<int32_t> chunk;
    for (int64_t from = 0; from < n; from += kChunk) {
      chunk.assign(static_cast<size_t>(std::min(kChunk, n - from)), -1);
      for_each_record<Ranked>(sorted, [&](int64_t r, const Ranked& k) {
        if (k.id >= from && k.id < from + kChunk)
          chunk[static_cast<size_t>(k.id - from)] = static_cast<int32_t>(r);
      });
      out.write(chunk.data(), chunk.size());
    }
    out.close();
  }
  // Each face once into the bucket of every coarse cell one of its corners is in.
  auto for_each_face = [&](auto fn) {
    PositionCache position(positions, n);
    BlockCache<int32_t> rank(rank_path, n);
    for_each_record<Tri>(dir + "/faces.bin", [&](int64_t f, const Tri& t) {
      std::array<size_t, 3> b{};
      CellFace face{f, {}, 0};
      for (int j = 0; j < 3; ++j) {
        b[static_cast<size_t>(j)] = bucket_of(position(t[static_cast<size_t>(j)]));
        face.r[j] = rank(t[static_cast<size_t>(j)]);
      }
      for (int j = 0; j < 3; ++j)
        if (std::find(b.begin(), b.begin() + j, b[static_cast<size_t>(j)]) == b.begin() + j)
          fn(b[static_cast<size_t>(j)], face);
    });
  };
  for_each_face([&](size_t b, const CellFace&) { ++ix.bucket[b].f_count; });
  std::vector<int64_t> vf, ff;
  for (Bucket& b : ix.bucket) {
    b.v_first = vf.empty() ? 0 : vf.back() + ix.bucket[vf.size() - 1].v_count;
    b.f_first = ff.empty() ? 0 : ff.back() + ix.bucket[ff.size() - 1].f_count;
    vf.push_back(b.v_first), ff.push_back(b.f_first);
  }
  {
    BucketWriter<CellVertex> out(dir + "/split_cell_vertices.tmp", vf);
    for_each_record<Ranked>(sorted, [&](int64_t r, const Ranked& k) {
      out.add(bucket_of(k.p), CellVertex{k.p, r});
    });
    out.close();
  }
  {
    BucketWriter<CellFace> out(dir + "/split_cell_faces.tmp", ff);
    for_each_face([&](size_t b, const CellFace& f) { out.add(b, f); });
    out.close();
  }
  std::remove(rank_path.c_str());
  return ix;
}

// The rule's source over the files: groups from the sorted file (positions, ids, clusters as
// the planner forms them), cells and faces from the cell files, each read once, when the rule
// first looks there. What it holds is what the tile's rule reached, plus one coarse cell.
class FileSource {
 public:
  struct Group {
    int m = 0;  // 0: not read yet
    std::array<Point, detail::kGroup> p{};
    std::array<int64_t, detail::kGroup> id{};
    std::array<int32_t, detail::kGroup> first{};
  };
  FileSource(const CellIndex& ix, const std::string& dir, const std::string& sorted, int64_t n,
             double link)
      : ix_(ix),
        n_(n),
        link_(link),
        sorted_(sorted),
        vertices_(dir + "/split_cell_vertices.tmp"),
        faces_path_(dir + "/split_cell_faces.tmp") {
    for (const std::string* path : {&sorted_, &vertices_, &faces_path_}) {
      fd_.push_back(::open(path->c_str(), O_RDONLY));
      if (fd_.back() < 0) throw IoError("tiles: cannot read " + *path);
    }
  }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;
  ~FileSource() {
    for (const int fd : fd_) ::close(fd);
  }
  const Group& group(int64_t g) {
    Group& out = groups_[g];
    if (out.m > 0) return out;
    out.m = static_cast<int>(std::min(detail::kGroup, n_ - g * detail::kGroup));
    std::array<Ranked, detail::kGroup> rec{};
    read_at(fd_[0], rec.data(), sizeof(Ranked) * static_cast<size_t>(out.m),
            static_cast<off_t>(g * detail::kGroup * static_cast<int64_t>(sizeof(Ranked))), sorted_);
    for (int i = 0; i < out.m; ++i) out.p[i] = rec[i].p, out.id[i] = rec[i].id;
    detail::cluster_extent(out.p.data(), out.m, ix_.box.max_side(), link_, out.first.data());
    return out;
  }
  const Point& position(int64_t r) {
    return group(r / detail::kGroup).p[static_cast<size_t>(r % detail::kGroup)];
  }
  int64_t cluster(int64_t r) {
    const int64_t g = r / detail::kGroup;
    return g * detail::kGroup + group(g).first[static_cast<size_t>(r % detail::kGroup)];
  }
  template <class Fn>
  bool cell(const std::array<int64_t, 3>& c, Fn fn) {
    load(ix_.coarse(c));
    const auto it = fine_.find(detail::cell_key(c[0], c[1], c[2]));
    if (it == fine_.end()) return false;
    for (const CellVertex* v = it->second.first; v != it->second.first + it->second.second; ++v)
      fn(v->rank, v->p);
    return true;
  }
  template <class Fn>
  void faces(int64_t r, Fn fn) {
    load(ix_.coarse_of(position(r)));
    const auto it = incident_.find(r / detail::kGroup);
    if (it == incident_.end()) return;
    const auto [first, count] = it->second[static_cast<size_t>(r % detail::kGroup)];
    for (int64_t k = first; k < first + count; ++k)
      fn(face_[static_cast<size_t>(slots_[static_cast<size_t>(k)])].r);
  }
  // Every face of the coarse cells read so far (a face across cells more than once).
  const std::deque<CellFace>& loaded_faces() const { return face_; }
  // The cells' vertices, which only the rule reads; the faces, once the tile has taken its own.
  void drop_cells() { fine_ = {}, cells_ = {}; }
  void drop_lists() { slots_ = {}, incident_ = {}; }  // each vertex's faces
  void drop_faces() { face_ = {}; }

 private:
  void load(const std::array<int64_t, 3>& cc) {
    if (!loaded_.insert(detail::cell_key(cc[0], cc[1], cc[2])).second) return;
    const int32_t b = ix_.find(cc);
    if (b < 0) return;
    const Bucket& k = ix_.bucket[static_cast<size_t>(b)];
    std::vector<CellVertex> vs(static_cast<size_t>(k.v_count));
    read_at(fd_[1], vs.data(), sizeof(CellVertex) * vs.size(),
            static_cast<off_t>(k.v_first * static_cast<int64_t>(sizeof(CellVertex))), vertices_);
    std::vector<int64_t> ranks;  // increasing: the file was written in rank order
    std::vector<std::pair<uint64_t, int64_t>> keyed;  // (rule cell, rank)
    for (const CellVertex& v : vs) {
      const auto c = detail::cell_of(v.p.data(), ix_.box, ix_.side);
      keyed.emplace_back(detail::cell_key(c[0], c[1], c[2]), v.rank);
      ranks.push_back(v.rank);
    }
    // The rule cells of this coarse cell as runs of one array (exactly its size).
    std::vector<size_t> by_cell(vs.size());
    std::iota(by_cell.begin(), by_cell.end(), size_t{0});
    std::sort(by_cell.begin(), by_cell.end(),
              [&](size_t x, size_t y) { return keyed[x] < keyed[y]; });
    std::vector<CellVertex>& held = cells_.emplace_back(vs.size());
    for (size_t i = 0; i < vs.size(); ++i) held[i] = vs[by_cell[i]];
    for (size_t i = 0; i < held.size();) {
      size_t j = i;
      while (j < held.size() && keyed[by_cell[j]].first == keyed[by_cell[i]].first) ++j;
      fine_[keyed[by_cell[i]].first] = {&held[i], static_cast<int32_t>(j - i)};
      i = j;
    }
    std::vector<CellFace> fs(static_cast<size_t>(k.f_count));
    read_at(fd_[2], fs.data(), sizeof(CellFace) * fs.size(),
            static_cast<off_t>(k.f_first * static_cast<int64_t>(sizeof(CellFace))), faces_path_);
    std::vector<std::pair<int64_t, int64_t>> pairs;  // (corner in this cell, face slot)
    for (const CellFace& f : fs) {
      const auto slot = static_cast<int64_t>(face_.size());
      face_.push_back(f);
      for (const int32_t r : f.r)
        if (std::binary_search(ranks.begin(), ranks.end(), int64_t{r})) pairs.emplace_back(r, slot);
    }
    std::sort(pairs.begin(), pairs.end());
    for (size_t i = 0; i < pairs.size();) {
      size_t j = i;
      while (j < pairs.size() && pairs[j].first == pairs[i].first)
        slots_.push_back(static_cast<int32_t>(pairs[j++].second));
      incident_[pairs[i].first / detail::kGroup]
               [static_cast<size_t>(pairs[i].first % detail::kGroup)] = {
                   static_cast<int64_t>(slots_.size() - (j - i)), static_cast<int32_t>(j - i)};
      i = j;
    }
  }

  const CellIndex& ix_;
  int64_t n_;
  double link_;
  std::string sorted_, vertices_, faces_path_;
  std::vector<int> fd_;
  std::unordered_map<int64_t, Group> groups_;
  std::unordered_set<uint64_t> loaded_;
  // The coarse cells read (each sorted by rule cell) and, by rule cell, its run in them.
  std::deque<std::vector<CellVertex>> cells_;
  std::unordered_map<uint64_t, std::pair<const CellVertex*, int32_t>> fine_;
  // Growing without copies (a tile's faces are most of what the source holds).
  std::deque<CellFace> face_;
  std::deque<int32_t> slots_;
  // By traversal group, each member's faces (first slot, count), once its coarse cell is read.
  std::unordered_map<int64_t, std::array<std::pair<int64_t, int32_t>, detail::kGroup>> incident_;
};

// Passes 5 to 7 with the per-group halo: the cell files, then per tile the rule over them and
// the tile file from what it needs (the groups from the sorted file, the faces of the cells).
void split_per_group(const std::string& dir, const std::string& sorted,
                     const std::string& positions, const TilePlan& plan, double edges,
                     TileWriter& out) {
  const Halo& h = plan.halo;
  const double L = plan.box.max_side();
  const double side = detail::rule_cell_side(h, L, edges, plan.faces);
  const auto ratio = static_cast<int64_t>(
      std::clamp(std::floor(halo_width(h) * L / 8 / side), 1.0, double{1 << 16}));
  const CellIndex ix =
      write_cell_files(dir, sorted, positions, plan.vertices, plan.box, side, ratio);
  for (int k = 0; k < plan.tiles(); ++k) {
    const int64_t begin = plan.core_begin[static_cast<size_t>(k)];
    const int64_t end = plan.core_begin[static_cast<size_t>(k) + 1];
    FileSource src(ix, dir, sorted, plan.vertices, detail::group_link(h));
    const std::vector<detail::Needed> need =
        detail::rule_needed(src, h, plan.box, side, plan.vertices, begin, end);
    auto depth_of = [&](int64_t r) {  // kUnneeded when not needed
      const auto it = std::lower_bound(need.begin(), need.end(), detail::Needed(r, 0));
      return it != need.end() && it->rank() == r ? it->depth() : kUnneeded;
    };
    auto needed = [&](int64_t r) { return depth_of(r) != kUnneeded; };
    // Every face of a needed vertex is in the cell of that vertex: read them all.
    for (const detail::Needed& r : need) src.faces(r.rank(), [](const int32_t*) {});
    src.drop_cells();
    std::vector<int64_t> groups;
    for (const detail::Needed& r : need)
      if (groups.empty() || groups.back() != r.rank() / detail::kGroup)
        groups.push_back(r.rank() / detail::kGroup);
    auto local = [&](int64_t r) {  // groups of 64 after the 64 corner vertices
      const auto gi =
          std::lower_bound(groups.begin(), groups.end(), r / detail::kGroup) - groups.begin();
      return static_cast<int32_t>(detail::kGroup + gi * detail::kGroup + r % detail::kGroup);
    };
    // The tile's faces, counted first: this array and the cells' faces are the peak of a tile.
    src.drop_lists();
    auto inside = [&](const CellFace& f) {
      return needed(f.r[0]) && needed(f.r[1]) && needed(f.r[2]);
    };
    std::vector<std::pair<int64_t, Tri>> faces;  // (index in the mesh, corners in the tile)
    faces.reserve(static_cast<size_t>(
        std::count_if(src.loaded_faces().begin(), src.loaded_faces().end(), inside)));
    for (const CellFace& f : src.loaded_faces())
      if (inside(f)) faces.push_back({f.f, {local(f.r[0]), local(f.r[1]), local(f.r[2])}});
    src.drop_faces();
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    std::vector<TileVertex> vs;
    vs.reserve(groups.size() * detail::kGroup);
    for (const int64_t g : groups) {
      const FileSource::Group& group = src.group(g);
      for (int i = 0; i < group.m; ++i) {
        const int64_t r = g * detail::kGroup + i;
        const uint8_t depth = depth_of(r);
        vs.push_back({group.p[static_cast<size_t>(i)],
                      depth != kUnneeded ? group.id[static_cast<size_t>(i)] : -1, depth});
      }
    }
    out.write(k, vs, faces.size(), [&](size_t i) -> const Tri& { return faces[i].second; });
  }
  std::remove((dir + "/split_cell_vertices.tmp").c_str());
  std::remove((dir + "/split_cell_faces.tmp").c_str());
}

}  // namespace

namespace {

// The request of a split as manifest lines: the input (its absolute path, size and
// modification time: a changed or replaced file is another request) and every option the
// tiles depend on, numbers with 17 digits.
std::vector<std::pair<std::string, std::string>> split_request(const std::string& input,
                                                               const RoughnessOptions& o,
                                                               const TileOptions& to) {
  struct stat st {};
  if (::stat(input.c_str(), &st) != 0) throw IoError("cannot read '" + input + "'");
  auto number = [](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  const long long mtime_ns =
      static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return {{"request_input", std::filesystem::absolute(input).lexically_normal().string()},
          {"request_input_bytes", std::to_string(static_cast<long long>(st.st_size))},
          {"request_input_mtime_ns", std::to_string(mtime_ns)},
          {"request_scale", number(o.scale)},
          {"request_radius_rule", std::string(name_of(o.radius_rule))},
          {"request_curvature_radius", number(o.curvature_radius)},
          {"request_fix_boundary", o.smoothing.fix_boundary ? "1" : "0"},
          {"request_core_vertices", std::to_string(static_cast<long long>(to.core_vertices))},
          {"request_tiles", std::to_string(to.tiles)},
          {"request_displacement", number(to.displacement)},
          {"request_width", number(to.width)}};
}

}  // namespace

int split_to_directory(const std::string& input, const std::string& dir,
                       const RoughnessOptions& options, const TileOptions& to) {
  if (options.smoothing.iterations != SmoothingOptions{}.iterations ||
      options.smoothing.variant != SmoothingOptions{}.variant ||
      options.smoothing.lambda != SmoothingOptions{}.lambda ||
      options.smoothing.mu != SmoothingOptions{}.mu || !options.shared_windows)
    throw InvalidInput("tiles: the files keep the default smoothing passes only");
  detail::check_tileable(options, to);
  if (options.auto_scale)
    throw InvalidInput(
        "tiles: --scale auto needs the whole mesh; give the scale (asperity info prints it)");
  // What was asked, recorded in the manifest: a directory that holds the split of another
  // request (another input, another file at the same path, other options) is refused rather
  // than resumed, so a re-run never stitches tiles of something else.
  const std::vector<std::pair<std::string, std::string>> request =
      split_request(input, options, to);
  if (detail::exists(dir + "/manifest.txt")) {
    const auto m = detail::read_manifest(dir);
    for (const auto& [key, value] : request) {
      const auto it = m.find(key);
      if (it == m.end() || it->second != value)
        throw InvalidInput("tiles: " + dir + " holds the split of another request (" + key + " " +
                           (it == m.end() ? std::string("missing") : it->second) + " there, " +
                           value + " here); remove it or choose another directory");
    }
    return static_cast<int>(std::stod(m.at("tiles")));  // the same request: resume
  }
  ::mkdir(dir.c_str(), 0777);
  const std::string positions = dir + "/split_positions.tmp", sorted = dir + "/split_sorted.tmp";
  // Plain locals, not a structured binding: the manifest's lambda below captures them, which
  // clang (the fuzz build) refuses for a binding.
  const auto counts = read_input(input, positions, dir + "/faces.bin");
  const auto n = counts.first, nf = counts.second;

  // Pass 2: the box of the referenced vertices and the longest edge.
  BoundingBox box;
  box.min.setConstant(std::numeric_limits<double>::infinity());
  box.max.setConstant(-std::numeric_limits<double>::infinity());
  double longest = 0, edges = 0;  // edges: the rule's cell side, as the planner sums them
  {
    PositionCache position(positions, n);
    for_each_record<Tri>(dir + "/faces.bin", [&](int64_t, const Tri& f) {
      const Point c[3] = {position(f[0]), position(f[1]), position(f[2])};
      for (int k = 0; k < 3; ++k) {
        box.min = box.min.cwiseMin(Eigen::Vector3d(c[k][0], c[k][1], c[k][2]));
        box.max = box.max.cwiseMax(Eigen::Vector3d(c[k][0], c[k][1], c[k][2]));
        // l / L is monotone in l: the largest l over L is the largest of the l / L.
        const double e = detail::distance(c[k], c[(k + 1) % 3]);
        longest = std::max(longest, e);
        edges += e;
      }
    });
  }
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(box.max[k] - box.min[k]))
      throw InvalidInput(std::string("coordinates out of range: the bounding box side along ") +
                         "xyz"[k] + " exceeds the double range");
  const double L = box.max_side();
  if (!(L > 0)) throw InvalidInput("degenerate mesh: all referenced vertices coincide (L = 0)");
  if (L < std::numeric_limits<double>::min())
    throw InvalidInput("mesh too small: L is below the smallest normal double");

  TilePlan plan;  // no order: it stays on disk
  plan.options = options;
  plan.vertices = n, plan.faces = nf, plan.box = box;
  plan.core_begin = detail::core_begins(n, to);
  Halo& h = plan.halo;
  h = detail::halo_terms(options, to);
  h.longest_edge = longest / L;
  const int tiles = plan.tiles();
  sort_spatially(positions, sorted, dir, box, n, plan.core_begin[1]);

  // Pass 4: g and H; the cells and the tiles near each.
  for_each_group(sorted, [&](int64_t, const std::vector<Ranked>& g) {
    std::array<Point, detail::kGroup> p{};
    for (size_t i = 0; i < g.size(); ++i) p[i] = g[i].p;
    h.group_extent = std::max(
        h.group_extent,
        detail::cluster_extent(p.data(), static_cast<int>(g.size()), L, detail::group_link(h)));
  });
  TileWriter tile_file{dir, box};
  if (to.width <= 0) {
    // The per-group halo of plan_tiles() and extract_tile(), read from files where it reaches.
    h.width = halo_width(h);
    split_per_group(dir, sorted, positions, plan, edges, tile_file);
    std::remove(sorted.c_str());
    std::remove(positions.c_str());
  } else {
    h.width = to.width;
    const double side = h.width * L / 4;
    struct Cell {
      std::array<int64_t, 3> c;
      std::vector<int32_t> core, near;  // the tiles with core vertices in it, the tiles near it
    };
    std::unordered_map<uint64_t, Cell> cells;
    auto cell_at = [&](const Point& p) -> Cell& {
      const auto c = detail::cell_of(p.data(), box, side);
      Cell& cell = cells[detail::cell_key(c[0], c[1], c[2])];
      cell.c = c;
      return cell;
    };
    {
      int32_t tile = 0;
      for_each_record<Ranked>(sorted, [&](int64_t r, const Ranked& k) {
        while (r >= plan.core_begin[static_cast<size_t>(tile) + 1]) ++tile;
        Cell& cell = cell_at(k.p);
        if (cell.core.empty() || cell.core.back() != tile) cell.core.push_back(tile);
      });
    }
    for (auto& [key, cell] : cells) {
      if (cell.core.empty()) continue;
      for (int64_t dx = -detail::kReach; dx <= detail::kReach; ++dx)
        for (int64_t dy = -detail::kReach; dy <= detail::kReach; ++dy)
          for (int64_t dz = -detail::kReach; dz <= detail::kReach; ++dz) {
            const auto it =
                cells.find(detail::cell_key(cell.c[0] + dx, cell.c[1] + dy, cell.c[2] + dz));
            if (it == cells.end()) continue;
            // Kept free of repeats as it grows: a cell hears from up to 11^3 core cells.
            std::vector<int32_t>& near = it->second.near;
            for (const int32_t t : cell.core)
              if (std::find(near.begin(), near.end(), t) == near.end()) near.push_back(t);
          }
    }
    for (auto& [key, cell] : cells) {
      std::sort(cell.near.begin(), cell.near.end());
      cell.near.shrink_to_fit();
      cell.core = {};
    }
    auto vertex_path = [&](int k) { return dir + "/split_vertices_" + std::to_string(k) + ".tmp"; };
    auto face_path = [&](int k) { return dir + "/split_faces_" + std::to_string(k) + ".tmp"; };

    // Pass 5: every group whole into each tile it touches.
    {
      std::vector<File> out;
      for (int k = 0; k < tiles; ++k) out.emplace_back(vertex_path(k), "wb");
      std::vector<const std::vector<int32_t>*> near;
      std::vector<int32_t> touched;
      for_each_group(sorted, [&](int64_t first, const std::vector<Ranked>& g) {
        near.clear(), touched.clear();
        for (const Ranked& k : g) {
          near.push_back(&cell_at(k.p).near);
          touched.insert(touched.end(), near.back()->begin(), near.back()->end());
        }
        std::sort(touched.begin(), touched.end());
        touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
        for (const int32_t t : touched)
          for (size_t i = 0; i < g.size(); ++i) {
            const int64_t r = first + static_cast<int64_t>(i);
            const bool in = std::binary_search(near[i]->begin(), near[i]->end(), t);
            const bool core = r >= plan.core_begin[static_cast<size_t>(t)] &&
                              r < plan.core_begin[static_cast<size_t>(t) + 1];
            // A given width: depth 1 outside the core (extract_tile()'s).
            const TileVertex tv{g[i].p, in ? g[i].id : -1, !in ? kUnneeded : core ? 0 : 1};
            out[static_cast<size_t>(t)].write(&tv, 1);
          }
      });
      for (File& f : out) f.close();
    }
    std::remove(sorted.c_str());

    // Pass 6: each face into the tiles that hold its three corners.
    {
      std::vector<File> out;
      for (int k = 0; k < tiles; ++k) out.emplace_back(face_path(k), "wb");
      PositionCache position(positions, n);
      std::vector<int32_t> both, all;
      for_each_record<Tri>(dir + "/faces.bin", [&](int64_t, const Tri& f) {
        const std::vector<int32_t>& a = cell_at(position(f[0])).near;
        const std::vector<int32_t>& b = cell_at(position(f[1])).near;
        const std::vector<int32_t>& c = cell_at(position(f[2])).near;
        both.clear(), all.clear();
        std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
        std::set_intersection(both.begin(), both.end(), c.begin(), c.end(),
                              std::back_inserter(all));
        for (const int32_t t : all) out[static_cast<size_t>(t)].write(&f, 1);
      });
      for (File& f : out) f.close();
    }
    std::remove(positions.c_str());
    cells = {};

    // Pass 7: the tile files, in the layout of extract_tile().
    for (int k = 0; k < tiles; ++k) {
      const std::vector<TileVertex> vs = read_all<TileVertex>(vertex_path(k));
      std::vector<Tri> fs = read_all<Tri>(face_path(k));
      std::remove(vertex_path(k).c_str());
      std::remove(face_path(k).c_str());
      std::vector<std::pair<int64_t, int32_t>> local;  // (input vertex, tile vertex)
      for (size_t i = 0; i < vs.size(); ++i)
        if (vs[i].id >= 0)
          local.emplace_back(vs[i].id,
                             static_cast<int32_t>(detail::kGroup + static_cast<int64_t>(i)));
      std::sort(local.begin(), local.end());
      for (Tri& f : fs)
        for (int32_t& v : f)
          v = std::lower_bound(local.begin(), local.end(), std::pair<int64_t, int32_t>(v, -1))
                  ->second;
      tile_file.write(k, vs, fs.size(), [&](size_t i) -> const Tri& { return fs[i]; });
    }
  }
  // Written last: a manifest means every tile file is there.
  detail::write_atomically(dir + "/manifest.txt", [&](std::ofstream& out) {
    char buf[64];
    auto line = [&](const char* key, double v) {
      std::snprintf(buf, sizeof buf, "%.17g", v);
      out << key << ' ' << buf << '\n';
    };
    out << "tile_format " << detail::kTileFormat << '\n';
    out << "input " << input << '\n';
    for (const auto& [key, value] : request) out << key << ' ' << value << '\n';
    line("vertices", static_cast<double>(n));
    line("faces", static_cast<double>(nf));
    line("tiles", tiles);
    line("scale", options.scale);
    line("radius_fixed", options.radius_rule == RoughnessRadiusRule::Fixed ? 1 : 0);
    line("curvature_radius", options.curvature_radius);
    line("iterations", options.smoothing.iterations);
    line("fix_boundary", options.smoothing.fix_boundary ? 1 : 0);
    line("rho", h.rho);
    line("longest_edge", h.longest_edge);
    line("group_extent", h.group_extent);
    line("displacement", h.displacement);
    line("halo", h.width);
    line("tile_vertices_total", static_cast<double>(tile_file.held));
    line("tile_vertices_largest", static_cast<double>(tile_file.largest));
  });
  return tiles;
}

}  // namespace asperity::tiles
