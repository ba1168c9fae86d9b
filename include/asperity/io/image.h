#pragma once
/// \file image.h
/// \brief An 8-bit RGB raster and its PNG file (libpng).

#include <cstdint>
#include <string>
#include <vector>

namespace asperity {

/// Row-major, top row first, 3 bytes (R, G, B) per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< width * height * 3 bytes

  Image() = default;
  Image(int w, int h, uint8_t r = 255, uint8_t g = 255, uint8_t b = 255);
  uint8_t* at(int x, int y) { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
  const uint8_t* at(int x, int y) const {
    return rgb.data() + 3 * (static_cast<size_t>(y) * width + x);
  }
};

/// Encodes the image as PNG (8-bit RGB, no time or text chunks, so the same image always
/// gives the same bytes). \throws InvalidInput for an empty or inconsistent image.
std::vector<uint8_t> encode_png(const Image& image);

/// Writes encode_png(image) atomically (temporary file, then rename). \throws IoError.
void write_png(const std::string& path, const Image& image);

}  // namespace asperity
