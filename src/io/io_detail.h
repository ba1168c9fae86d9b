#pragma once
/// \file io_detail.h
/// \brief Private helpers of the mesh readers and writers: whole-file reading, locale-free
/// number parsing, growable mesh arrays and AtomicFile (write to a temporary, rename into place).

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/io/mesh_io.h"
#include "core/huge_pages.h"
#include "core/parallel.h"
#include "io/temporaries.h"

namespace asperity::detail {

// ---------------------------------------------------------------------------------------------
// Error helpers

/// strerror() is not thread-safe; the generic category gives the same text without the race.
inline std::string errno_message(int err) {
  return std::error_code(err, std::generic_category()).message();
}

/// At most `max_len` characters of `text`, non-printable bytes as \xNN: error messages quote
/// file content, and that content may be binary garbage.
inline std::string printable(std::string_view text, size_t max_len = 24) {
  std::string out;
  for (size_t i = 0; i < text.size() && i < max_len; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (text.size() > max_len) out += "...";
  return out;
}

[[noreturn]] inline void throw_format(const std::string& path, const std::string& what) {
  throw FormatError(path + ": " + what);
}

[[noreturn]] inline void throw_format(const std::string& path, int64_t line,
                                      const std::string& what) {
  throw FormatError(path + ":" + std::to_string(line) + ": " + what);
}

// ---------------------------------------------------------------------------------------------
// Whole-file reading

/// A file's bytes in one heap block, followed by a NUL that no parser relies on but that makes
/// accidental C-string use harmless.
class FileData {
 public:
  FileData() = default;
  const char* begin() const { return buf_.get(); }
  const char* end() const { return buf_.get() + size_; }
  size_t size() const { return size_; }
  std::string_view view() const { return {buf_.get(), size_}; }

  /// Longest input read from a pipe or FIFO (a regular file's size is known up front).
  static constexpr size_t kPipeLimit = size_t{1} << 30;
  /// Regular files from this size on are read in pieces on the process's threads.
  static constexpr size_t kParallelReadBytes = size_t{1} << 20;
  /// How long a FIFO may wait for its writer's first bytes.
  static constexpr int kFifoWaitSeconds = 10;

  /// Reads all of `path`, or only its first `max_bytes` bytes. Regular files, pipes and FIFOs
  /// only: a device (a symlink to /dev/zero would never end), a folder or a socket is refused
  /// before it is opened; a pipe or FIFO is read up to kPipeLimit bytes, and a FIFO whose
  /// writer sends nothing within kFifoWaitSeconds is refused instead of blocking forever.
  /// \throws IoError naming `path`.
  static FileData read(const std::string& path,
                       size_t max_bytes = std::numeric_limits<size_t>::max()) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
      throw IoError("cannot open '" + path + "': " + errno_message(errno));
    refuse_unreadable(path, st);
    const bool pipe = S_ISFIFO(st.st_mode);
    // A FIFO's open() would block until a writer comes: open it without waiting, and wait
    // below for its first bytes with a time limit.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (pipe ? O_NONBLOCK : 0));
    if (fd < 0) throw IoError("cannot open '" + path + "': " + errno_message(errno));
    struct FdCloser {
      int fd;
      ~FdCloser() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0) throw IoError("cannot open '" + path + "': " + errno_message(errno));
    refuse_unreadable(path, st);  // the path may have changed since stat()
    const bool limited = !S_ISREG(st.st_mode) && max_bytes > kPipeLimit;
    if (limited) max_bytes = kPipeLimit + 1;  // one byte more tells "too long" from "just fits"
    if (pipe) {
      pollfd p{fd, POLLIN, 0};
      int ready;
      while ((ready = ::poll(&p, 1, kFifoWaitSeconds * 1000)) < 0 && errno == EINTR) {
      }
      if (ready < 0) throw IoError("cannot read '" + path + "': " + errno_message(errno));
      if (ready == 0)
        throw IoError("cannot read '" + path + "': a FIFO with no data from a writer within " +
                      std::to_string(kFifoWaitSeconds) + " s");
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);  // the writer is there now
    }

    FileData out;
    // A regular file's size is known, so one allocation and (normally) one read() suffice;
    // pipes and devices are read in growing chunks.
    size_t capacity = S_ISREG(st.st_mode) ? static_cast<size_t>(st.st_size) : size_t{1} << 16;
    capacity = std::min(capacity, max_bytes);
    out.buf_ = std::make_unique_for_overwrite<char[]>(capacity + 1);
    advise_huge_pages(out.buf_.get(), capacity + 1);
    size_t used = 0;
    auto read_some = [&](char* into, size_t n) {
      while (true) {
        const ssize_t got = ::read(fd, into, n);
        if (got >= 0) return static_cast<size_t>(got);
        if (errno != EINTR) throw IoError("cannot read '" + path + "': " + errno_message(errno));
      }
    };
    if (S_ISREG(st.st_mode) && capacity >= kParallelReadBytes && Threads{}.resolve() > 1) {
      // A big regular file: pieces read with pread() on the process's threads, which also
      // spreads the page faults of the new buffer. A piece that meets the end early (the
      // file shrank) sends the loop below to read everything again from the start.
      std::atomic<bool> short_read{false};
      parallel_ranges(
          Threads{}, static_cast<int64_t>(capacity),
          [&](int64_t first, int64_t last) {
            auto at = static_cast<size_t>(first);
            while (at < static_cast<size_t>(last)) {
              const ssize_t got = ::pread(fd, out.buf_.get() + at, static_cast<size_t>(last) - at,
                                          static_cast<off_t>(at));
              if (got < 0 && errno == EINTR) continue;
              if (got < 0) throw IoError("cannot read '" + path + "': " + errno_message(errno));
              if (got == 0) {
                short_read.store(true);
                return;
              }
              at += static_cast<size_t>(got);
            }
          },
          kParallelReadBytes / 2);
      // pread() leaves the file offset at 0: move it past what was read for the probe below.
      if (!short_read.load() && ::lseek(fd, static_cast<off_t>(capacity), SEEK_SET) >= 0)
        used = capacity;
    }
    while (used < max_bytes) {
      if (used == capacity) {
        // Usually the end of a regular file: a small probe read confirms it without the
        // cost of growing (and copying) the buffer first.
        char probe[4096];
        const size_t extra = read_some(probe, std::min(sizeof probe, max_bytes - used));
        if (extra == 0) break;
        // The file grew since fstat(), or it is a pipe.
        const size_t grown = std::min(max_bytes, std::max(capacity * 2, used + extra + 65536));
        auto bigger = std::make_unique_for_overwrite<char[]>(grown + 1);
        std::memcpy(bigger.get(), out.buf_.get(), used);
        std::memcpy(bigger.get() + used, probe, extra);
        out.buf_ = std::move(bigger);
        capacity = grown;
        used += extra;
        continue;
      }
      const size_t got = read_some(out.buf_.get() + used, capacity - used);
      if (got == 0) break;
      used += got;
    }
    if (limited && used > kPipeLimit)
      throw IoError("cannot read '" + path + "': more than " + std::to_string(kPipeLimit >> 20) +
                    " MiB from a pipe (save it to a file)");
    out.buf_[used] = '\0';
    out.size_ = used;
    return out;
  }

 private:
  static void refuse_unreadable(const std::string& path, const struct stat& st) {
    if (S_ISREG(st.st_mode) || S_ISFIFO(st.st_mode)) return;
    if (S_ISDIR(st.st_mode)) throw IoError("cannot open '" + path + "': " + errno_message(EISDIR));
    throw IoError("cannot read '" + path +
                  "': " + (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device" : "a socket") +
                  ", not a regular file");
  }

  std::unique_ptr<char[]> buf_ = std::make_unique<char[]>(1);
  size_t size_ = 0;
};

/// Size of a file in bytes (follows symlinks). \throws IoError.
inline uint64_t file_size(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw IoError("cannot open '" + path + "': " + errno_message(errno));
  return static_cast<uint64_t>(st.st_size);
}

// ---------------------------------------------------------------------------------------------
// Characters and numbers

/// Separators inside a line. '\r' is one so that CRLF files need no special case.
inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
inline bool is_space(char c) {
  return is_blank(c) || c == '\n';
}

inline char ascii_lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c + 32) : c;
}

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (ascii_lower(a[i]) != ascii_lower(b[i])) return false;
  return true;
}

inline const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  return p;
}

/// End of the line starting at or before p: the '\n' or `end`.
inline const char* find_eol(const char* p, const char* end) {
  const void* nl = std::memchr(p, '\n', static_cast<size_t>(end - p));
  return nl ? static_cast<const char*>(nl) : end;
}

/// The value strtod() would give for a literal that std::from_chars rejected as out of range
/// (from_chars then leaves its output untouched): +-inf on overflow, +-0 on underflow. The
/// decimal exponent of the first significant digit tells which.
inline double out_of_range_value(const char* first, const char* last) {
  const bool negative = first < last && *first == '-';
  if (first < last && (*first == '-' || *first == '+')) ++first;
  int64_t int_digits = 0;     // significant digits before the point
  int64_t leading_zeros = 0;  // zeros after the point before the first significant digit
  bool in_fraction = false, significant = false;
  const char* q = first;
  for (; q < last && ((*q >= '0' && *q <= '9') || *q == '.'); ++q) {
    if (*q == '.') {
      in_fraction = true;
    } else if (significant || *q != '0') {
      significant = true;
      if (!in_fraction) ++int_digits;
    } else if (in_fraction) {
      ++leading_zeros;
    }
  }
  int64_t exponent = 0;
  if (q < last && (*q == 'e' || *q == 'E')) {
    ++q;
    const bool negative_exponent = q < last && *q == '-';
    if (q < last && (*q == '-' || *q == '+')) ++q;
    for (; q < last && *q >= '0' && *q <= '9'; ++q)
      exponent = std::min<int64_t>(exponent * 10 + (*q - '0'), int64_t{1} << 40);
    if (negative_exponent) exponent = -exponent;
  }
  const int64_t magnitude = (int_digits > 0 ? int_digits : -leading_zeros) + exponent;
  const double value = magnitude > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return negative ? -value : value;
}

/// Parses a floating-point number starting exactly at p ("1", "-2.5e3", "+4", "inf", "nan",
/// "-NaN"; never locale-dependent). Returns the first character after it, or nullptr when p
/// does not start a number. The caller checks what follows.
inline const char* parse_double(const char* p, const char* end, double& out) {
  const char* first = p;
  // from_chars, unlike strtod, refuses a leading '+', which some writers emit ("+inf").
  if (p < end && *p == '+') {
    ++p;
    if (p < end && (*p == '-' || *p == '+')) return nullptr;
  }
  const auto result = std::from_chars(p, end, out, std::chars_format::general);
  if (result.ec == std::errc()) return result.ptr;
  if (result.ec == std::errc::result_out_of_range) {
    out = out_of_range_value(first, result.ptr);
    return result.ptr;
  }
  return nullptr;
}

/// Parses a decimal integer starting exactly at p (optional sign). nullptr when there is none
/// or it does not fit in int64.
inline const char* parse_int(const char* p, const char* end, int64_t& out) {
  if (p < end && *p == '+') {
    ++p;
    if (p < end && *p == '-') return nullptr;
  }
  const auto result = std::from_chars(p, end, out, 10);
  return result.ec == std::errc() ? result.ptr : nullptr;
}

/// True when the whole of `token` is one floating-point number.
inline bool parse_double_token(std::string_view token, double& out) {
  const char* end = token.data() + token.size();
  return !token.empty() && parse_double(token.data(), end, out) == end;
}

/// Skips a UTF-8 byte order mark, which some Windows tools put before text formats.
inline const char* skip_bom(const char* p, const char* end) {
  if (end - p >= 3 && static_cast<unsigned char>(p[0]) == 0xEF &&
      static_cast<unsigned char>(p[1]) == 0xBB && static_cast<unsigned char>(p[2]) == 0xBF)
    return p + 3;
  return p;
}

/// 1-based number of the line holding `at`: computed only when an error is reported.
inline int64_t line_of(const char* begin, const char* at) {
  return 1 + std::count(begin, at, '\n');
}

/// Number of the last line of [begin, end) (a final newline does not start another line):
/// errors found at the end of the file name it rather than a line that does not exist.
inline int64_t last_line(const char* begin, const char* end) {
  const int64_t newlines = std::count(begin, end, '\n');
  return std::max<int64_t>(1, 1 + newlines - (end > begin && end[-1] == '\n' ? 1 : 0));
}

/// Writes `value` in %.17g form (exact round trip), returns the end.
inline char* format_double17(char* out, double value) {
  return std::to_chars(out, out + 32, value, std::chars_format::general, 17).ptr;
}

// ---------------------------------------------------------------------------------------------
// Byte order

inline constexpr bool kHostLittleEndian = std::endian::native == std::endian::little;

template <class T>
T byte_swapped(T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  std::reverse(bytes, bytes + sizeof(T));
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

/// Loads a T from unaligned memory, swapping bytes when the file's byte order is not the host's.
template <class T>
T load_unaligned(const char* p, bool swap) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return swap ? byte_swapped(value) : value;
}

/// Stores a T little-endian into unaligned memory.
template <class T>
void store_le(char* p, T value) {
  if constexpr (!kHostLittleEndian) value = byte_swapped(value);
  std::memcpy(p, &value, sizeof(T));
}

/// Stores a T big-endian (legacy VTK's binary byte order) into unaligned memory.
template <class T>
void store_be(char* p, T value) {
  if constexpr (kHostLittleEndian) value = byte_swapped(value);
  std::memcpy(p, &value, sizeof(T));
}

// ---------------------------------------------------------------------------------------------
// Growable mesh arrays

/// Rows appended one by one with amortised doubling; Eigen's conservativeResize of a row-major
/// matrix keeps the rows in place, so no second copy is needed when the final size is known.
template <class Matrix>
class RowList {
 public:
  using Scalar = typename Matrix::Scalar;
  void reserve(Eigen::Index rows) {
    if (rows <= m_.rows()) return;
    m_.conservativeResize(rows, 3);
    // The rows beyond n_ are not written yet: advised before the parse faults them in.
    advise_huge_pages(m_.data() + 3 * n_, static_cast<size_t>(rows - n_) * 3 * sizeof(Scalar));
  }
  void add(Scalar a, Scalar b, Scalar c) {
    if (n_ == m_.rows()) m_.conservativeResize(std::max<Eigen::Index>(64, 2 * m_.rows()), 3);
    Scalar* row = m_.data() + 3 * n_;
    row[0] = a;
    row[1] = b;
    row[2] = c;
    ++n_;
  }
  /// Appends `rows` rows left for the caller to fill (by any thread) and returns the first.
  Scalar* append(Eigen::Index rows) {
    if (n_ + rows > m_.rows()) m_.conservativeResize(n_ + rows, 3);
    Scalar* first = m_.data() + 3 * n_;
    n_ += rows;
    return first;
  }
  Eigen::Index size() const { return n_; }
  const Scalar* row(Eigen::Index i) const { return m_.data() + 3 * i; }
  Matrix take() {
    m_.conservativeResize(n_, 3);
    n_ = 0;
    return std::move(m_);
  }

 private:
  Matrix m_;
  Eigen::Index n_ = 0;
};

using PositionList = RowList<Positions>;
using TriangleList = RowList<Triangles>;

/// Fan triangulation (i0 i1 i2), (i0 i2 i3), ... of a polygon with at least 3 corners.
inline void add_fan(TriangleList& faces, const int32_t* corners, size_t count) {
  for (size_t k = 2; k < count; ++k) faces.add(corners[0], corners[k - 1], corners[k]);
}

/// Merges corners with equal positions into one vertex, numbered in order of first appearance.
/// Coordinates compare by value for zeros (+0 == -0) and by bit pattern otherwise, so equal
/// NaNs merge too and the result is deterministic. Open addressing on the coordinate bits.
class CornerMerger {
 public:
  explicit CornerMerger(size_t expected_vertices) {
    size_t capacity = 64;
    while (capacity < 2 * expected_vertices) capacity *= 2;
    table_.assign(capacity, -1);
    vertices_.reserve(static_cast<Eigen::Index>(expected_vertices));
  }

  /// Index of the vertex at (x, y, z), created when new. The caller keeps vertex_count()
  /// within the int32 range.
  int32_t insert(double x, double y, double z) {
    const uint64_t kx = key(x), ky = key(y), kz = key(z);
    size_t slot = hash(kx, ky, kz) & (table_.size() - 1);
    while (true) {
      const int32_t id = table_[slot];
      if (id < 0) break;
      const double* p = vertices_.row(id);
      if (key(p[0]) == kx && key(p[1]) == ky && key(p[2]) == kz) return id;
      slot = (slot + 1) & (table_.size() - 1);
    }
    const auto id = static_cast<int32_t>(vertices_.size());
    vertices_.add(x, y, z);
    table_[slot] = id;
    if (2 * static_cast<size_t>(vertices_.size()) > table_.size()) rehash();
    return id;
  }

  Eigen::Index vertex_count() const { return vertices_.size(); }
  Positions take() { return vertices_.take(); }

 private:
  static uint64_t key(double v) { return std::bit_cast<uint64_t>(v == 0.0 ? 0.0 : v); }
  static uint64_t hash(uint64_t a, uint64_t b, uint64_t c) {
    uint64_t h = a * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) ^ (b * 0xC2B2AE3D27D4EB4Full);
    h ^= (h >> 31) ^ (c * 0x165667B19E3779F9ull);
    h ^= h >> 32;
    return h * 0xD6E8FEB86659FD93ull;
  }
  void rehash() {
    std::vector<int32_t> bigger(table_.size() * 2, -1);
    const size_t mask = bigger.size() - 1;
    for (Eigen::Index i = 0; i < vertices_.size(); ++i) {
      const double* p = vertices_.row(i);
      size_t slot = hash(key(p[0]), key(p[1]), key(p[2])) & mask;
      while (bigger[slot] >= 0) slot = (slot + 1) & mask;
      bigger[slot] = static_cast<int32_t>(i);
    }
    table_ = std::move(bigger);
  }

  std::vector<int32_t> table_;
  PositionList vertices_;
};

// ---------------------------------------------------------------------------------------------
// Atomic writing

/// Writes to a temporary file beside `path` (same directory, hence same file system, so the
/// final rename is atomic) and renames it over `path` in commit(). Until then an existing file
/// at `path` is untouched; if commit() is never reached (exception, early return) the
/// destructor deletes the temporary, so a failed write leaves nothing behind. When `path` is
/// itself a temporary of an output transaction (OutputFiles::add), it is written directly and
/// synced, and the transaction renames it; errors name the transaction's target, the user's
/// path, never a temporary.
class AtomicFile {
 public:
  /// \throws IoError when `path` is a directory or the temporary cannot be created (missing
  /// directory, no permission).
  explicit AtomicFile(std::string path) : path_(std::move(path)) {
    if (path_.empty()) throw IoError("cannot write '': empty path");
    shown_ = output_target(path_);
    direct_ = !shown_.empty();
    if (!direct_) shown_ = path_;
    // The mode comes from the file the output replaces.
    struct stat st {};
    bool exists = ::stat(shown_.c_str(), &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
      if (!direct_) fail(EISDIR);
      exists = false;  // the transaction's commit will refuse to replace it
    }
    // Allocated before the temporary exists: a constructor that throws runs no destructor.
    buffer_ = std::make_unique_for_overwrite<char[]>(capacity_);
    if (direct_) {
      fd_ = ::open(path_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
      if (fd_ < 0) fail(errno);
    } else {
      Temporary t = create_temporary(path_);
      fd_ = t.fd;
      temp_path_ = std::move(t.path);
    }
    // mkstemp creates mode 0600; a replaced file keeps its mode, a new one gets what
    // open(O_CREAT, 0666) would have given.
    const mode_t mode = exists ? (st.st_mode & 07777) : (0666 & ~current_umask());
    if (::fchmod(fd_, mode) != 0) {
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      if (!direct_) {
        ::unlink(temp_path_.c_str());
        forget_temporary(temp_path_);
      }
      fail(err);
    }
  }

  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  ~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_ && !temp_path_.empty()) {
      ::unlink(temp_path_.c_str());
      forget_temporary(temp_path_);
    }
  }

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_path_; }

  void write(const void* data, size_t n) {
    if (n >= capacity_) {
      flush();
      write_all(static_cast<const char*>(data), n);
      return;
    }
    if (used_ + n > capacity_) flush();
    std::memcpy(buffer_.get() + used_, data, n);
    used_ += n;
  }
  void write(std::string_view text) { write(text.data(), text.size()); }

  /// At least n writable bytes; mark the filled ones with advance_to(). Lets formatters
  /// print straight into the buffer.
  char* reserve(size_t n) {
    if (used_ + n > capacity_) {
      flush();
      if (n > capacity_) {
        capacity_ = n;
        buffer_ = std::make_unique_for_overwrite<char[]>(capacity_);
      }
    }
    return buffer_.get() + used_;
  }
  /// Marks the bytes from the reserve()d pointer up to `end` as written.
  void advance_to(const char* end) { used_ = static_cast<size_t>(end - buffer_.get()); }

  /// Flushes, optionally fsyncs (for data that must survive a power cut, at the cost of a
  /// disk round trip), closes and renames into place. \throws IoError.
  /// A transaction's temporary is always synced, and left for the transaction to rename.
  void commit(bool sync = false) {
    flush();
    if ((sync || direct_) && ::fsync(fd_) != 0) fail(errno);
    const int fd = fd_;
    fd_ = -1;
    // close() is where NFS and quota errors may surface.
    if (::close(fd) != 0) fail(errno);
    if (direct_) {
      mark_output_written(path_);
      committed_ = true;
      return;
    }
    if (::rename(temp_path_.c_str(), path_.c_str()) != 0) fail(errno);
    forget_temporary(temp_path_);
    committed_ = true;
    if (sync) sync_directory();
  }

 private:
  [[noreturn]] void fail(int err) const {
    throw IoError("cannot write '" + shown_ + "': " + errno_message(err));
  }

  void flush() {
    write_all(buffer_.get(), used_);
    used_ = 0;
  }

  void write_all(const char* p, size_t n) {
    while (n > 0) {
      const ssize_t done = ::write(fd_, p, n);
      if (done < 0) {
        if (errno == EINTR) continue;
        fail(errno);
      }
      p += done;
      n -= static_cast<size_t>(done);
    }
  }

  void sync_directory() const {
    // A path rather than `dir = "."`: GCC 12 -O3 warns (-Wrestrict) on that string assignment.
    std::filesystem::path dir = std::filesystem::path(path_).parent_path();
    if (dir.empty()) dir = std::filesystem::path(".");
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) return;  // the data is in place; only durability of the rename is at stake
    ::fsync(dfd);
    ::close(dfd);
  }

  /// umask() can only be read by setting it, which races with other threads creating files;
  /// Linux reports it in /proc/self/status instead.
  static mode_t current_umask() {
    std::FILE* f = std::fopen("/proc/self/status", "re");
    mode_t mask = 022;
    if (!f) return mask;
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      if (std::strncmp(line, "Umask:", 6) == 0) {
        mask = static_cast<mode_t>(std::strtoul(line + 6, nullptr, 8) & 0777);
        break;
      }
    }
    std::fclose(f);
    return mask;
  }

  std::string path_;
  std::string temp_path_;  // empty when writing a transaction's temporary directly
  std::string shown_;      // the path errors name
  bool direct_ = false;
  int fd_ = -1;
  bool committed_ = false;
  std::unique_ptr<char[]> buffer_;
  size_t capacity_ = size_t{1} << 20;
  size_t used_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Per-format entry points (read_mesh.cpp and write.cpp dispatch to these)

/// Extension of `path`, if it names one of the four formats (case-insensitive).
std::optional<MeshFormat> format_from_extension(const std::string& path);
/// Format from the first bytes of a file of `size` bytes, if recognisable.
std::optional<MeshFormat> format_from_content(std::string_view head, uint64_t size);

/// Content tests used by format_from_content.
bool is_off_keyword(std::string_view word);  ///< OFF, COFF, NOFF, STCNOFF, ... (3-D only)
bool stl_is_ascii(std::string_view data);    ///< starts with the word "solid"

/// `pieces` > 0: the records are parsed in that many pieces (tests); 0: a count by the size
/// and the threads. The result and the errors are the same for every count.
TriMesh parse_off(std::string_view data, const std::string& path, int pieces = 0);
/// `fields`, when given, receives the scalar vertex properties other than x, y, z.
TriMesh parse_ply(std::string_view data, const std::string& path,
                  std::vector<VertexField>* fields = nullptr);
TriMesh parse_obj(std::string_view data, const std::string& path);
TriMesh parse_stl(std::string_view data, const std::string& path);

/// \throws InvalidInput when a face index is outside [0, #V): writers must never emit a file
/// that its own reader would refuse, and the STL writer would read out of bounds.
void check_faces_for_writing(const TriMesh& mesh, const char* function);
/// \throws InvalidInput naming the first vertex with an inf or NaN coordinate.
void check_finite_for_writing(const TriMesh& mesh, const char* function);

void write_off(AtomicFile& out, const TriMesh& mesh);
void write_obj(AtomicFile& out, const TriMesh& mesh);
void write_stl(AtomicFile& out, const TriMesh& mesh);
void write_ply_ascii(AtomicFile& out, const TriMesh& mesh);
/// True when the positions are written as float without loss: a float source whose values are
/// all floats still (PLY and VTK outputs keep the input's precision).
bool positions_fit_float(const TriMesh& mesh);
/// Legacy VTK 4.2, binary (big-endian), an unstructured grid of triangles with the fields as
/// point-data SCALARS and the colours as COLOR_SCALARS `RGB`; input checked by the caller.
void write_vtk_binary(AtomicFile& out, const TriMesh& mesh, std::span<const ScalarField> fields,
                      std::span<const Rgb> colors);
void write_ply_binary(AtomicFile& out, const TriMesh& mesh, std::span<const ScalarField> fields,
                      std::span<const Rgb> colors);

/// The PLY property that holds field `name`, and back. CloudCompare's command line (-SILENT)
/// loads a vertex property as a scalar field only when its name starts with "scalar_" (it
/// shows the rest) and drops the others; so every field is written with that prefix.
/// "quality" is the exception: MeshLab reads its per-vertex scalar from a property of exactly
/// that name. The reader strips the prefix, so a field keeps its name through a round trip and
/// files written before the prefix read the same.
inline constexpr std::string_view kPlyFieldPrefix = "scalar_";
inline std::string ply_property_of_field(const std::string& name) {
  return name == "quality" ? name : std::string(kPlyFieldPrefix) + name;
}
inline std::string field_of_ply_property(std::string_view property) {
  if (property.size() > kPlyFieldPrefix.size() && property.starts_with(kPlyFieldPrefix))
    property.remove_prefix(kPlyFieldPrefix.size());
  return std::string(property);
}

/// The body of the text formats: one row "<vertex_prefix>x y z" per vertex (17 significant
/// digits, so a round trip is exact), then one row "<face_prefix>i j k" per face with indices
/// starting at index_base (1 for OBJ).
inline void write_text_rows(AtomicFile& out, const TriMesh& mesh, std::string_view vertex_prefix,
                            std::string_view face_prefix, int64_t index_base) {
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    char* p = out.reserve(vertex_prefix.size() + 3 * 32);
    p = std::copy(vertex_prefix.begin(), vertex_prefix.end(), p);
    for (int c = 0; c < 3; ++c) {
      p = format_double17(p, mesh.V(i, c));
      *p++ = c < 2 ? ' ' : '\n';
    }
    out.advance_to(p);
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    char* p = out.reserve(face_prefix.size() + 3 * 12);
    p = std::copy(face_prefix.begin(), face_prefix.end(), p);
    for (int c = 0; c < 3; ++c) {
      p = std::to_chars(p, p + 11, int64_t{mesh.F(f, c)} + index_base).ptr;
      *p++ = c < 2 ? ' ' : '\n';
    }
    out.advance_to(p);
  }
}

/// Writes `rows` records to `out` in index order, formatted on the process's threads: rounds
/// of one block of rows per thread, each block printed into its own buffer by
/// format(p, row) (which returns the end and writes at most `max_record` bytes; its text may
/// depend on its row only), then the buffers written one after the other.
template <class Format>
void write_records(AtomicFile& out, size_t rows, size_t max_record, Format&& format) {
  constexpr size_t kBlockRows = 16384;
  const Threads threads{};
  const auto t = static_cast<size_t>(threads.resolve());
  std::vector<std::unique_ptr<char[]>> buffers(t);
  std::vector<size_t> used(t, 0);
  for (size_t round = 0; round < rows; round += t * kBlockRows) {
    const size_t blocks = std::min(t, (rows - round + kBlockRows - 1) / kBlockRows);
    parallel_for(
        threads, static_cast<int64_t>(blocks),
        [&](int64_t b) {
          const size_t first = round + static_cast<size_t>(b) * kBlockRows;
          const size_t last = std::min(rows, first + kBlockRows);
          auto& buffer = buffers[static_cast<size_t>(b)];
          if (!buffer) buffer = std::make_unique_for_overwrite<char[]>(kBlockRows * max_record);
          char* p = buffer.get();
          for (size_t row = first; row < last; ++row) p = format(p, row);
          used[static_cast<size_t>(b)] = static_cast<size_t>(p - buffer.get());
        },
        int64_t{1});
    for (size_t b = 0; b < blocks; ++b) out.write(buffers[b].get(), used[b]);
  }
}

}  // namespace asperity::detail
