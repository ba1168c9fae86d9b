#pragma once
// The tiles' files (tile_files.cpp, tile_split.cpp): raw little-endian records, the program's
// own, read back by the same build; every file written under another name and renamed.

#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "asperity/core/errors.h"

namespace asperity::tiles::detail {

inline std::string tile_path(const std::string& dir, int k) {
  return dir + "/tile_" + std::to_string(k) + ".bin";
}
inline std::string result_path(const std::string& dir, int k) {
  return dir + "/result_" + std::to_string(k) + ".bin";
}

template <class T>
void put(std::ostream& out, const T* data, size_t n) {
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(sizeof(T) * n));
}
template <class T>
void get(std::istream& in, T* data, size_t n, const std::string& path) {
  in.read(reinterpret_cast<char*>(data), static_cast<std::streamsize>(sizeof(T) * n));
  if (!in) throw IoError("tiles: " + path + " is truncated");
}

inline std::ifstream open_in(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("tiles: cannot read " + path);
  return in;
}

// Writes through a temporary renamed at the end: a killed writer leaves no partial file.
template <class Write>
void write_atomically(const std::string& path, Write write) {
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("tiles: cannot write " + tmp);
    write(out);
    out.flush();
    if (!out) throw IoError("tiles: cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw IoError("tiles: cannot rename " + tmp);
}

inline bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// The layout of the tile files, the manifest's `tile_format`: 2 since the rows carry their
// depth (Tile::depth); format 1 had a core flag there, which reads as a wrong depth.
inline constexpr const char* kTileFormat = "2";

// The manifest: "key value" lines (also read by python/asperity/tiles.py). \throws
// InvalidInput for the files of another tile format.
inline std::map<std::string, std::string> read_manifest(const std::string& dir) {
  std::ifstream in(dir + "/manifest.txt");
  if (!in) throw IoError("tiles: no manifest in " + dir + " (run `asperity tile split` first)");
  std::map<std::string, std::string> m;
  std::string key, value;
  while (in >> key && std::getline(in >> std::ws, value)) m[key] = value;
  const auto format = m.find("tile_format");
  const std::string found = format == m.end() ? "1" : format->second;
  if (found != kTileFormat)
    throw InvalidInput("tiles: " + dir + " holds tiles of format " + found + ", this asperity " +
                       "reads format " + kTileFormat + "; split the mesh again");
  return m;
}

}  // namespace asperity::tiles::detail
