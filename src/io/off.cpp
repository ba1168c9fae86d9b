// OFF (Geomview Object File Format), ASCII only.
#include <string>
#include <vector>

#include "io/io_detail.h"

namespace asperity::detail {
namespace {

struct OffKeyword {
  bool valid = false;
  bool four_d = false;  // "4OFF": homogeneous coordinates
  bool n_dim = false;   // "nOFF": a dimension line follows
};

/// Geomview's [ST][C][N][4][n]OFF: the prefixes announce extra per-vertex values (texture
/// coordinates, colour, normal) that follow x y z on each vertex line.
OffKeyword parse_keyword(std::string_view token) {
  OffKeyword k;
  size_t i = 0;
  if (token.substr(i, 2) == "ST") i += 2;
  if (i < token.size() && token[i] == 'C') ++i;
  if (i < token.size() && token[i] == 'N') ++i;
  if (i < token.size() && token[i] == '4') {
    k.four_d = true;
    ++i;
  }
  if (i < token.size() && token[i] == 'n') {
    k.n_dim = true;
    ++i;
  }
  k.valid = token.substr(i) == "OFF";
  return k;
}

class OffParser {
 public:
  OffParser(std::string_view data, const std::string& path)
      : begin_(data.data()), p_(data.data()), end_(data.data() + data.size()), path_(path) {
    p_ = skip_bom(p_, end_);
  }

  TriMesh parse() {
    if (!seek_content()) fail("empty file, expected an OFF header");
    const std::string_view keyword = token();
    const OffKeyword kind = parse_keyword(keyword);
    if (!kind.valid) fail("not an OFF file (first word '" + printable(keyword) + "')");
    if (kind.four_d || kind.n_dim)
      fail("'" + std::string(keyword) + "' (other than 3-D vertices) is not supported");
    p_ += keyword.size();
    p_ = skip_blanks(p_, end_);
    if (iequals(token(), "BINARY")) fail("binary OFF is not supported");
    if (at_line_end()) {
      end_line();
      if (!seek_content()) fail("truncated (missing the vertex and face counts)");
    }
    const int64_t counts_line = line_;
    const int64_t nv = read_count("vertex count");
    const int64_t nf = read_count("face count");
    p_ = skip_blanks(p_, end_);
    if (!at_line_end()) read_count("edge count");  // unused, but must be a number if present
    end_line();

    // Every vertex line holds at least "0 0 0\n", every face line "3 0 0 0\n": a larger
    // claim cannot be true, and believing it would allocate before failing. Compared by
    // division, since nv * 6 + nf * 8 can pass 2^64 for counts near the int64 range.
    const auto remaining = static_cast<uint64_t>(end_ - p_);
    const uint64_t room = remaining + 1;
    const auto unv = static_cast<uint64_t>(nv), unf = static_cast<uint64_t>(nf);
    if (unv > room / 6 || unf > (room - unv * 6) / 8)
      throw_format(path_, counts_line,
                   "truncated (header declares " + std::to_string(nv) + " vertices and " +
                       std::to_string(nf) + " faces, only " + std::to_string(remaining) +
                       " bytes follow; the file of " + std::to_string(end_ - begin_) +
                       " bytes cannot hold them)");
    if (nv > std::numeric_limits<int32_t>::max())
      fail("too many vertices (" + std::to_string(nv) + ")");

    TriMesh mesh;
    mesh.V.resize(nv, 3);
    for (int64_t i = 0; i < nv; ++i) {
      if (!seek_content())
        fail("truncated (expected " + std::to_string(nv) + " vertices, got " + std::to_string(i) +
             ")");
      double* row = mesh.V.data() + 3 * i;
      for (int c = 0; c < 3; ++c) row[c] = read_double();
      // Colours, normals or texture coordinates of the C/N/ST variants.
      end_line();
    }

    TriangleList faces;
    faces.reserve(nf);
    std::vector<int32_t> polygon;
    for (int64_t f = 0; f < nf; ++f) {
      if (!seek_content())
        fail("truncated (expected " + std::to_string(nf) + " faces, got " + std::to_string(f) +
             ")");
      const int64_t n = read_count("face size");
      if (n < 3) fail("face with " + std::to_string(n) + " vertices (at least 3 needed)");
      polygon.clear();
      for (int64_t k = 0; k < n; ++k) {
        p_ = skip_blanks(p_, end_);
        if (at_line_end())
          fail("face declares " + std::to_string(n) + " vertices but lists " + std::to_string(k));
        const int64_t index = read_int("vertex index");
        if (index < 0 || index >= nv)
          fail("vertex index " + std::to_string(index) + " out of range (" + std::to_string(nv) +
               " vertices)");
        polygon.push_back(static_cast<int32_t>(index));
      }
      add_fan(faces, polygon.data(), polygon.size());
      end_line();  // optional face colour
    }
    mesh.F = faces.take();
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw_format(path_, p_ == end_ ? last_line(begin_, end_) : line_, what);
  }

  /// Moves to the first token of the next line that is neither blank nor a comment.
  bool seek_content() {
    while (true) {
      p_ = skip_blanks(p_, end_);
      if (p_ == end_) return false;
      if (*p_ == '\n') {
        ++p_;
        ++line_;
      } else if (*p_ == '#') {
        p_ = find_eol(p_, end_);
      } else {
        return true;
      }
    }
  }

  bool at_line_end() const { return p_ == end_ || *p_ == '\n' || *p_ == '#'; }

  void end_line() {
    p_ = find_eol(p_, end_);
    if (p_ < end_) {
      ++p_;
      ++line_;
    }
  }

  std::string_view token() const {
    const char* q = p_;
    while (q < end_ && !is_space(*q) && *q != '#') ++q;
    return {p_, static_cast<size_t>(q - p_)};
  }

  bool ends_token(const char* q) const { return q == end_ || is_space(*q) || *q == '#'; }

  double read_double() {
    p_ = skip_blanks(p_, end_);
    if (at_line_end()) fail("vertex needs 3 coordinates");
    double value;
    const char* q = parse_double(p_, end_, value);
    if (!q || !ends_token(q)) fail("malformed number '" + printable(token()) + "'");
    p_ = q;
    return value;
  }

  int64_t read_int(const char* what) {
    int64_t value;
    const char* q = parse_int(p_, end_, value);
    if (!q || !ends_token(q))
      fail(std::string("malformed ") + what + " '" + printable(token()) + "'");
    p_ = q;
    return value;
  }

  int64_t read_count(const char* what) {
    p_ = skip_blanks(p_, end_);
    if (at_line_end()) fail(std::string("missing ") + what);
    const int64_t value = read_int(what);
    if (value < 0) fail(std::string("negative ") + what);
    return value;
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  const std::string& path_;
  int64_t line_ = 1;
};

}  // namespace

bool is_off_keyword(std::string_view word) {
  const OffKeyword k = parse_keyword(word);
  return k.valid && !k.four_d && !k.n_dim;
}

TriMesh parse_off(std::string_view data, const std::string& path) {
  return OffParser(data, path).parse();
}

void write_off(AtomicFile& out, const TriMesh& mesh) {
  out.write("OFF\n" + std::to_string(mesh.V.rows()) + " " + std::to_string(mesh.F.rows()) + " 0\n");
  write_text_rows(out, mesh, "", "3 ", 0);
}

}  // namespace asperity::detail
