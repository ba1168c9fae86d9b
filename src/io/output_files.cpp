#include "asperity/io/output_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "asperity/core/errors.h"
#include "io/io_detail.h"
#include "io/temporaries.h"

namespace asperity {
namespace fs = std::filesystem;

namespace {
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}
}  // namespace

std::string OutputFiles::add(const std::string& path) {
  if (path.empty()) throw InvalidInput("empty output path");
  for (const auto& in : inputs_)
    if (same_file(in, path)) throw InvalidInput("output '" + path + "' would overwrite an input");
  for (const auto& [tmp, final_path] : files_)
    if (same_file(final_path, path)) throw InvalidInput("output '" + path + "' given twice");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InvalidInput("output '" + path + "' is a directory");
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw InvalidInput("output directory '" + dir.string() + "' does not exist");
  detail::Temporary t = detail::create_temporary(path, p.extension().string());
  ::close(t.fd);  // the writer opens it again (AtomicFile writes a registered one directly)
  detail::register_output(t.path, path);
  files_.emplace_back(t.path, path);
  return t.path;
}

std::optional<std::string> OutputFiles::add(const std::optional<std::string>& path) {
  if (!path) return std::nullopt;
  return add(*path);
}

namespace {

[[noreturn]] void fail(const std::string& target, int err) {
  throw IoError("cannot replace '" + target + "': " + detail::errno_message(err) +
                " (no output was changed)");
}

struct Backup {
  std::string path;    // "" when there was no file to keep
  bool moved = false;  // the file itself moved there (no hard links on this file system)
};

// A second name for the file at `target`: a hard link, or the file itself moved there where
// links are not supported. \throws IoError naming target (a folder there is refused).
Backup back_up(const std::string& target) {
  struct stat st {};
  if (::lstat(target.c_str(), &st) != 0) {
    if (errno == ENOENT) return {};
    fail(target, errno);
  }
  if (S_ISDIR(st.st_mode)) fail(target, EISDIR);
  for (int attempt = 0; attempt < 16; ++attempt) {
    // A unique name, reserved by creating it, then taken by the link.
    detail::Temporary t = detail::create_temporary(target, ".bak");
    ::close(t.fd);
    detail::forget_temporary(t.path);  // a backup must outlive a signal until restored
    ::unlink(t.path.c_str());
    if (::link(target.c_str(), t.path.c_str()) == 0) return {t.path, false};
    const int err = errno;
    if (err == EEXIST) continue;
    if (::rename(target.c_str(), t.path.c_str()) == 0) return {t.path, true};
    fail(target, err);
  }
  fail(target, EEXIST);
}

void sync_directory(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return;  // the data is in place; only durability of the renames is at stake
  ::fsync(dfd);
  ::close(dfd);
}

}  // namespace

void OutputFiles::commit() {
  // Phase 1 is the writers': each output written, synced and closed under its temporary.
  for (const auto& [tmp, final_path] : files_)
    if (!detail::output_written(tmp))
      throw IoError("output '" + final_path + "' was not written (no output was changed)");
  // Phase 2: each target kept under a second name, then replaced; on a failure the ones
  // replaced are put back. A SIGTERM / SIGINT meanwhile waits for the end of this block.
  const detail::DeferSignals defer;
  struct Replaced {
    std::string target;
    Backup backup;
  };
  std::vector<Replaced> done;
  auto roll_back = [&] {
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      if (it->backup.path.empty())  // there was no file: the output goes
        ::unlink(it->target.c_str());
      else
        ::rename(it->backup.path.c_str(), it->target.c_str());
    }
  };
  for (const auto& [tmp, final_path] : files_) {
    Backup backup;
    try {
      backup = back_up(final_path);
    } catch (...) {
      roll_back();
      throw;
    }
    if (::rename(tmp.c_str(), final_path.c_str()) != 0) {
      const int err = errno;
      if (backup.moved)
        ::rename(backup.path.c_str(), final_path.c_str());
      else if (!backup.path.empty())
        ::unlink(backup.path.c_str());  // a link: the target is as it was
      roll_back();
      fail(final_path, err);
    }
    done.push_back({final_path, std::move(backup)});
  }
  committed_ = true;
  for (const Replaced& r : done)
    if (!r.backup.path.empty()) ::unlink(r.backup.path.c_str());
  for (const auto& [tmp, final_path] : files_) {
    detail::forget_temporary(tmp);
    detail::unregister_output(tmp);
    sync_directory(final_path);
  }
}

OutputFiles::~OutputFiles() {
  if (committed_) return;
  for (const auto& [tmp, final_path] : files_) {
    ::unlink(tmp.c_str());
    detail::forget_temporary(tmp);
    detail::unregister_output(tmp);
  }
}

OutputDir::OutputDir(const std::string& path) : path_(path) {
  std::error_code ec;
  if (fs::exists(path_, ec) && !fs::is_directory(path_, ec))
    throw InvalidInput("output '" + path + "' exists and is not a directory");
  if (!fs::exists(path_, ec)) {
    if (!fs::create_directories(path_, ec) || ec)
      throw IoError("cannot create output directory '" + path + "': " + ec.message());
    created_ = true;
  }
}

OutputDir::~OutputDir() {
  std::error_code ec;
  if (created_ && !kept_ && fs::is_empty(path_, ec)) fs::remove(path_, ec);
}

std::string OutputDir::file(const std::string& name) const {
  return (fs::path(path_) / name).string();
}

}  // namespace asperity
