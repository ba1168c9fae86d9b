// The field tables of RenderOptions and ReportOptions, and the parsers of --size and --range.

#include <algorithm>
#include <cmath>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/render/render.h"
#include "asperity/render/report.h"

namespace asperity {

std::span<const Field<RenderOptions>> option_fields(std::type_identity<RenderOptions>) {
  using O = RenderOptions;
  static const Field<O> table[] = {
      // The CLI gives both as --size WxH (parse_picture_size).
      field<O, &O::width>({"width", "", "", "px", kMinPicture, kMaxPicture,
                           "width of the whole picture (views, colour bar, captions)"}),
      field<O, &O::height>(
          {"height", "", "", "px", kMinPicture, kMaxPicture, "height of the whole picture"}),
      field<O, &O::colormap>({"colormap", "--colormap", "M", "", 0, 0, "colour map"}),
      field<O, &O::supersample>({"supersample", "--supersample", "S", "", 1, 4,
                                 "samples per pixel and axis (antialiasing)"}),
  };
  return table;
}

std::span<const Field<ReportOptions>> option_fields(std::type_identity<ReportOptions>) {
  using O = ReportOptions;
  static const Field<O> table[] = {
      field<O, &O::colormap>({"colormap", "--colormap", "M", "", 0, 0, "initial colour map"}),
  };
  return table;
}

void parse_picture_size(std::string_view text, RenderOptions& o) {
  const auto x = text.find('x');
  auto number = [&](std::string_view s) {
    double v = 0;
    if (!detail::parse_number(s, v) ||
        !(v >= kMinPicture && v <= kMaxPicture && v == std::floor(v)))
      throw InvalidInput("--size must be W or WxH with whole W, H in [" +
                         detail::format_number(kMinPicture) + ", " +
                         detail::format_number(kMaxPicture) + "], got '" + std::string(text) + "'");
    return static_cast<int>(v);
  };
  if (x == std::string_view::npos) {
    const int w = number(text);
    o.height = std::max(kMinPicture, static_cast<int>(static_cast<long>(w) * o.height / o.width));
    o.width = w;
  } else {
    o.width = number(text.substr(0, x));
    o.height = number(text.substr(x + 1));
  }
}

void parse_value_range(std::string_view text, RenderOptions& o) {
  if (text == "auto") return;
  const auto comma = text.find(',');
  double lo = 0, hi = 0;
  if (comma == std::string_view::npos || !detail::parse_number(text.substr(0, comma), lo) ||
      !detail::parse_number(text.substr(comma + 1), hi) || !(lo < hi))
    throw InvalidInput("--range must be auto or LO,HI with finite LO < HI, got '" +
                       std::string(text) + "'");
  o.range_low = lo;
  o.range_high = hi;
}

}  // namespace asperity
