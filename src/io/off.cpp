// OFF (Geomview Object File Format), ASCII only.
#include <algorithm>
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

// The vertex and face records: after the header, content line k (neither blank nor a
// comment) is vertex k for k < nv, face k - nv below nv + nf; each record is one line, the rest
// of the line (colours, normals) is skipped, content after the last face is ignored.
// So the record part splits at any line start into pieces parsed independently, once each
// piece knows its first record number and first line number (a count of content lines and of
// newlines before it): the pieces are parsed on the threads, each by the code that a single
// piece runs, and the error of the lowest piece is the one a serial parse meets first.
class OffParser {
 public:
  /// A parser of [p, end) of the file [begin, file_end), whose line `line` starts at p.
  OffParser(const char* begin, const char* p, const char* end, const char* file_end,
            const std::string& path, int64_t line)
      : begin_(begin), p_(p), end_(end), file_end_(file_end), path_(path), line_(line) {}

  TriMesh parse(int pieces) {
    p_ = skip_bom(p_, end_);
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
    return parse_records(nv, nf, pieces);
  }

 private:
  struct Piece {
    const char* first;
    const char* last;
    int64_t records = 0, newlines = 0;  // in the piece; then, by prefix sums, before it
    TriangleList faces;
  };

  TriMesh parse_records(int64_t nv, int64_t nf, int pieces) {
    // Piece boundaries: evenly spaced, each moved to the start of the line holding it.
    std::vector<Piece> piece;
    const auto bytes = static_cast<int64_t>(end_ - p_);
    const char* from = p_;
    for (int64_t k = 1; k <= pieces && from < end_; ++k) {
      const char* to = end_;
      if (k < pieces) {
        to = p_ + bytes * k / pieces;
        if (to < from) to = from;
        to = find_eol(to, end_);
        if (to < end_) ++to;
      }
      if (to > from) piece.push_back({from, to, 0, 0, {}});
      from = to;
    }
    const auto count = static_cast<int64_t>(piece.size());
    const Threads threads{};
    // The counts of the last piece are not needed (nothing follows it).
    parallel_for(
        threads, count - 1,
        [&](int64_t k) {
          Piece& q = piece[static_cast<size_t>(k)];
          for (const char* at = q.first; at < q.last;) {
            const char* c = skip_blanks(at, q.last);
            q.records += c < q.last && *c != '\n' && *c != '#';
            at = find_eol(c, q.last);
            if (at < q.last) {
              ++at;
              ++q.newlines;
            }
          }
        },
        int64_t{1});
    int64_t records = 0, line = line_;
    for (Piece& q : piece) {
      const int64_t r = q.records, n = q.newlines;
      q.records = records, q.newlines = line;
      records += r, line += n;
    }

    TriMesh mesh;
    mesh.V.resize(nv, 3);
    // All records unless the last piece ends before the last face (or nothing follows the
    // header, which its size check lets pass only for 0 vertices and 0 faces).
    records = count == 0 ? 0 : nv + nf;
    parallel_for(
        threads, count,
        [&](int64_t k) {
          Piece& q = piece[static_cast<size_t>(k)];
          if (q.records >= nv + nf) return;
          OffParser part(begin_, q.first, q.last, file_end_, path_, q.newlines);
          const int64_t reached = part.read_records(q.records, nv, nf, mesh.V, q.faces, count == 1);
          if (k == count - 1) records = reached;
        },
        int64_t{1});
    // Every record present is well formed: their count decides (at the end of the file).
    p_ = end_;
    if (records < nv)
      fail("truncated (expected " + std::to_string(nv) + " vertices, got " +
           std::to_string(records) + ")");
    if (records < nv + nf)
      fail("truncated (expected " + std::to_string(nf) + " faces, got " +
           std::to_string(records - nv) + ")");

    if (count <= 1) {
      mesh.F = count == 1 ? piece[0].faces.take() : Triangles(0, 3);
      return mesh;
    }
    std::vector<Eigen::Index> start(piece.size() + 1, 0);
    for (size_t k = 0; k < piece.size(); ++k) start[k + 1] = start[k] + piece[k].faces.size();
    mesh.F.resize(start.back(), 3);
    parallel_for(
        threads, count,
        [&](int64_t k) {
          const TriangleList& faces = piece[static_cast<size_t>(k)].faces;
          if (faces.size() > 0)
            std::copy_n(faces.row(0), 3 * faces.size(), mesh.F.data() + 3 * start[k]);
        },
        int64_t{1});
    return mesh;
  }

  /// Parses the records of this piece, numbered from `record`, up to the last face; returns
  /// the number after the last one parsed. `only` (the only piece) reserves for triangles.
  int64_t read_records(int64_t record, int64_t nv, int64_t nf, Positions& V, TriangleList& faces,
                       bool only) {
    std::vector<int32_t> polygon;
    for (; record < nv && seek_content(); ++record) {
      double* row = V.data() + 3 * record;
      for (int c = 0; c < 3; ++c) row[c] = read_double();
      // Colours, normals or texture coordinates of the C/N/ST variants.
      end_line();
    }
    if (record < nv) return record;
    if (only) faces.reserve(nf);
    for (; record < nv + nf && seek_content(); ++record) {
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
    return record;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw_format(path_, p_ == file_end_ ? last_line(begin_, file_end_) : line_, what);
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
  const char* file_end_;
  const std::string& path_;
  int64_t line_;
};

}  // namespace

bool is_off_keyword(std::string_view word) {
  const OffKeyword k = parse_keyword(word);
  return k.valid && !k.four_d && !k.n_dim;
}

TriMesh parse_off(std::string_view data, const std::string& path, int pieces) {
  // Pieces of at least 256 KiB, a few a thread so that the dynamic schedule balances them;
  // one thread parses the whole in one piece (no counting pass, no copy of the faces).
  const int threads = Threads{}.resolve();
  if (pieces <= 0)
    pieces = threads == 1 ? 1
                          : static_cast<int>(std::clamp<int64_t>(
                                static_cast<int64_t>(data.size() >> 18), 1, int64_t{4} * threads));
  const char* begin = data.data();
  const char* end = begin + data.size();
  return OffParser(begin, begin, end, end, path, 1).parse(pieces);
}

void write_off(AtomicFile& out, const TriMesh& mesh) {
  out.write("OFF\n" + std::to_string(mesh.V.rows()) + " " + std::to_string(mesh.F.rows()) + " 0\n");
  write_text_rows(out, mesh, "", "3 ", 0);
}

}  // namespace asperity::detail
