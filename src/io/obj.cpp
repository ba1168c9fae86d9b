// Wavefront OBJ: only `v` and `f` matter, every other directive is skipped.
#include <array>
#include <string>
#include <vector>

#include "io/io_detail.h"

namespace asperity::detail {
namespace {

/// Bytes that no text OBJ contains: C0 controls other than whitespace, and DEL. OBJ ignores
/// unknown directives, so without this check any binary file would "parse" as an empty mesh.
constexpr std::array<bool, 256> make_binary_byte_table() {
  std::array<bool, 256> table{};
  for (int c = 0; c < 0x20; ++c) table[c] = true;
  for (char c : {'\t', '\n', '\v', '\f', '\r'}) table[static_cast<unsigned char>(c)] = false;
  table[0x7f] = true;
  return table;
}
constexpr std::array<bool, 256> kBinaryByte = make_binary_byte_table();

const char* find_binary_byte(const char* p, const char* end) {
  // Block-wise without early exit so that the common (clean) case runs branch-free.
  constexpr size_t kBlock = 256;
  while (static_cast<size_t>(end - p) >= kBlock) {
    bool any = false;
    for (size_t i = 0; i < kBlock; ++i) any |= kBinaryByte[static_cast<unsigned char>(p[i])];
    if (any) break;
    p += kBlock;
  }
  for (; p < end; ++p)
    if (kBinaryByte[static_cast<unsigned char>(*p)]) return p;
  return nullptr;
}

bool is_identifier_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_identifier_char(char c) {
  return is_identifier_start(c) || (c >= '0' && c <= '9');
}

class ObjParser {
 public:
  ObjParser(std::string_view data, const std::string& path)
      : begin_(data.data()), p_(data.data()), end_(data.data() + data.size()), path_(path) {}

  TriMesh parse() {
    if (const char* bad = find_binary_byte(begin_, end_)) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned char>(*bad));
      throw_format(path_, line_of(begin_, bad),
                   std::string("binary data (byte ") + hex + "): not a text OBJ file");
    }
    p_ = skip_bom(p_, end_);
    // Typical lines are 25-40 bytes; a guess avoids most regrowth without a counting pass.
    const auto guess = static_cast<Eigen::Index>(data_size() / 64);
    vertices_.reserve(guess);
    faces_.reserve(guess);

    while (p_ < end_) {
      p_ = skip_blanks(p_, end_);
      if (p_ == end_) break;
      const char c = *p_;
      if (c == '\n') {
        ++p_;
        ++line_;
        continue;
      }
      if (c == '#') {
        p_ = find_eol(p_, end_);
        continue;
      }
      const char* word_end = p_;
      while (word_end < end_ && !is_space(*word_end)) ++word_end;
      const auto word = std::string_view(p_, static_cast<size_t>(word_end - p_));
      if (word == "v") {
        p_ = word_end;
        parse_vertex();
      } else if (word == "f") {
        p_ = word_end;
        parse_face();
      } else {
        check_directive(word);
        skip_statement();
      }
    }
    if (forward_max_ >= vertices_.size())
      throw_format(path_, forward_line_,
                   "vertex index " + std::to_string(forward_max_ + 1) + " out of range (" +
                       std::to_string(vertices_.size()) + " vertices)");
    TriMesh mesh;
    mesh.V = vertices_.take();
    mesh.F = faces_.take();
    // OBJ skips what it does not know, so any text "parses": say which file has no mesh.
    if (mesh.F.rows() == 0)
      throw_format(path_, "no faces ('f' lines): not an OBJ mesh (" +
                              std::to_string(mesh.V.rows()) + " vertices)");
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw_format(path_, line_, what); }

  size_t data_size() const { return static_cast<size_t>(end_ - begin_); }

  /// A backslash at the end of a line joins the next line to the statement.
  const char* continuation_end(const char* q) const {
    ++q;  // the backslash
    if (q < end_ && *q == '\r') ++q;
    return (q < end_ && *q == '\n') ? q + 1 : nullptr;
  }

  void skip_separators() {
    while (true) {
      p_ = skip_blanks(p_, end_);
      if (p_ < end_ && *p_ == '\\') {
        if (const char* next = continuation_end(p_)) {
          p_ = next;
          ++line_;
          continue;
        }
      }
      return;
    }
  }

  bool at_statement_end() const { return p_ == end_ || *p_ == '\n' || *p_ == '#'; }
  bool ends_token(const char* q) const {
    return q == end_ || is_space(*q) || *q == '#' || *q == '\\';
  }

  std::string_view token() const {
    const char* q = p_;
    while (q < end_ && !is_space(*q)) ++q;
    return {p_, static_cast<size_t>(q - p_)};
  }

  /// Skips to the end of the statement (past continuation lines), leaving p_ at its '\n'.
  void skip_statement() {
    while (true) {
      p_ = find_eol(p_, end_);
      if (p_ == end_) return;
      const char* last = p_;
      if (last > begin_ && last[-1] == '\r') --last;
      if (last > begin_ && last[-1] == '\\') {
        ++p_;
        ++line_;
        continue;
      }
      return;
    }
  }

  /// Unknown directives are legal (OBJ readers must skip them) but must look like one.
  void check_directive(std::string_view word) const {
    bool ok = is_identifier_start(word[0]);
    for (size_t i = 1; ok && i < word.size(); ++i) ok = is_identifier_char(word[i]);
    if (!ok) fail("unexpected '" + printable(word) + "' (not an OBJ directive)");
  }

  void parse_vertex() {
    double xyz[3];
    for (double& value : xyz) {
      skip_separators();
      if (at_statement_end()) fail("vertex needs 3 coordinates");
      const char* q = parse_double(p_, end_, value);
      if (!q || !ends_token(q)) fail("malformed number '" + printable(token()) + "'");
      p_ = q;
    }
    if (vertices_.size() == std::numeric_limits<int32_t>::max()) fail("too many vertices");
    vertices_.add(xyz[0], xyz[1], xyz[2]);
    skip_statement();  // optional w, or r g b of the vertex-colour extension
  }

  void parse_face() {
    polygon_.clear();
    const int64_t seen = vertices_.size();
    while (true) {
      skip_separators();
      if (at_statement_end()) break;
      int64_t index;
      const char* q = parse_int(p_, end_, index);
      if (!q) fail("malformed vertex index '" + printable(token()) + "'");
      if (q < end_ && *q == '/') {
        // Texture and normal indices (a/b, a//c, a/b/c) are not needed.
        ++q;
        while (q < end_ && ((*q >= '0' && *q <= '9') || *q == '/' || *q == '-' || *q == '+')) ++q;
      }
      if (!ends_token(q)) fail("malformed vertex reference '" + printable(token()) + "'");
      int64_t resolved;
      if (index > 0) {
        if (index > std::numeric_limits<int32_t>::max())
          fail("vertex index " + std::to_string(index) + " out of range");
        resolved = index - 1;
        // A positive index may refer to a vertex defined further down; checked at the end.
        if (resolved >= seen && resolved > forward_max_) {
          forward_max_ = resolved;
          forward_line_ = line_;
        }
      } else if (index < 0) {
        resolved = seen + index;
        if (resolved < 0)
          fail("relative vertex index " + std::to_string(index) + " before the first vertex (" +
               std::to_string(seen) + " vertices so far)");
      } else {
        fail("vertex index 0 (OBJ indices start at 1)");
      }
      polygon_.push_back(static_cast<int32_t>(resolved));
      p_ = q;
    }
    if (polygon_.size() < 3)
      fail("face with " + std::to_string(polygon_.size()) + " vertices (at least 3 needed)");
    add_fan(faces_, polygon_.data(), polygon_.size());
    skip_statement();  // a trailing comment
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  const std::string& path_;
  int64_t line_ = 1;
  PositionList vertices_;
  TriangleList faces_;
  std::vector<int32_t> polygon_;
  int64_t forward_max_ = -1;
  int64_t forward_line_ = 0;
};

}  // namespace

TriMesh parse_obj(std::string_view data, const std::string& path) {
  return ObjParser(data, path).parse();
}

void write_obj(AtomicFile& out, const TriMesh& mesh) {
  out.write("# written by asperity\n");
  write_text_rows(out, mesh, "v ", "f ", 1);
}

}  // namespace asperity::detail
