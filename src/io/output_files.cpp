#include "asperity/io/output_files.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "asperity/core/errors.h"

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
  std::string name = ".";  // built piecewise: GCC 12 warns (-Wrestrict) on "." + string at -O3
  name += p.filename().string();
  name += ".asperity-" + std::to_string(getpid());
  name += p.extension().string();
  const std::string tmp = (dir / name).string();
  files_.emplace_back(tmp, path);
  return tmp;
}

std::optional<std::string> OutputFiles::add(const std::optional<std::string>& path) {
  if (!path) return std::nullopt;
  return add(*path);
}

void OutputFiles::commit() {
  for (const auto& [tmp, final_path] : files_) {
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    if (ec) throw IoError("cannot rename to '" + final_path + "': " + ec.message());
  }
  committed_ = true;
}

OutputFiles::~OutputFiles() {
  if (committed_) return;
  for (const auto& [tmp, final_path] : files_) {
    std::error_code ec;
    fs::remove(tmp, ec);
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
