#include "render/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <string>
#include <vector>

#include "asperity/core/errors.h"

namespace asperity::detail {
namespace {

// Code points of a UTF-8 string; a byte that does not start a well-formed sequence stands
// for itself (Latin-1).
std::vector<char32_t> decode_utf8(std::string_view s) {
  std::vector<char32_t> out;
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const size_t extra = (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : 0;
    char32_t cp = extra == 0 ? c : (c & (0x7fu >> (extra + 1)));
    bool ok = extra > 0 && i + extra < s.size();
    for (size_t k = 1; ok && k <= extra; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      ok = (d & 0xc0) == 0x80;
      cp = (cp << 6) | (d & 0x3fu);
    }
    if (ok) {
      out.push_back(cp);
      i += extra + 1;
    } else {
      out.push_back(c);
      ++i;
    }
  }
  return out;
}

}  // namespace

struct Font::Library {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  ~Library() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

Font::Font(int pixel_size) : lib_(std::make_unique<Library>()) {
  if (FT_Init_FreeType(&lib_->library) != 0) throw IoError("cannot initialise FreeType");
  if (FT_New_Face(lib_->library, ASPERITY_FONT, 0, &lib_->face) != 0)
    throw IoError(std::string("cannot load the font '") + ASPERITY_FONT +
                  "' (Debian package fonts-dejavu-core)");
  FT_Set_Pixel_Sizes(lib_->face, 0, static_cast<FT_UInt>(pixel_size));
  ascent_ = static_cast<int>(lib_->face->size->metrics.ascender >> 6);
}

Font::~Font() = default;

int Font::width(std::string_view utf8) {
  int pen = 0;
  for (const char32_t cp : decode_utf8(utf8)) {
    if (FT_Load_Char(lib_->face, cp, FT_LOAD_DEFAULT) != 0) continue;
    pen += static_cast<int>(lib_->face->glyph->advance.x >> 6);
  }
  return pen;
}

void Font::draw(Image& image, int x, int y, std::string_view utf8, Rgb colour) {
  int pen = x;
  for (const char32_t cp : decode_utf8(utf8)) {
    if (FT_Load_Char(lib_->face, cp, FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = lib_->face->glyph;
    const FT_Bitmap& bm = g->bitmap;
    for (unsigned row = 0; row < bm.rows; ++row) {
      const int py = y - g->bitmap_top + static_cast<int>(row);
      if (py < 0 || py >= image.height) continue;
      for (unsigned col = 0; col < bm.width; ++col) {
        const int px = pen + g->bitmap_left + static_cast<int>(col);
        if (px < 0 || px >= image.width) continue;
        const unsigned a = bm.buffer[row * static_cast<unsigned>(bm.pitch) + col];
        if (a == 0) continue;
        uint8_t* p = image.at(px, py);
        for (int c = 0; c < 3; ++c)
          p[c] = static_cast<uint8_t>((colour[c] * a + p[c] * (255 - a) + 127) / 255);
      }
    }
    pen += static_cast<int>(g->advance.x >> 6);
  }
}

}  // namespace asperity::detail
