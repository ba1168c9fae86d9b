#pragma once
// Text for pictures: one TrueType face rendered by FreeType into antialiased coverage masks
// and blended onto an Image. The font is DejaVu Sans from Debian's fonts-dejavu-core (its
// path is found at configure time; see src/CMakeLists.txt).

#include <memory>
#include <string_view>

#include "asperity/io/colormap.h"
#include "asperity/io/image.h"

namespace asperity::detail {

class Font {
 public:
  /// \throws IoError when the font file cannot be loaded.
  explicit Font(int pixel_size);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// Advance width of `utf8` in pixels.
  int width(std::string_view utf8);
  /// Height from the baseline to the top of capitals, pixels.
  int ascent() const { return ascent_; }
  /// Draws `utf8` with its baseline at y, starting at x; pixels outside the image are cut.
  void draw(Image& image, int x, int y, std::string_view utf8, Rgb colour);

 private:
  struct Library;
  std::unique_ptr<Library> lib_;
  int ascent_ = 0;
};

}  // namespace asperity::detail
