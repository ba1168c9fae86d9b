#pragma once
/// \file render.h
/// \brief Pictures of a per-vertex field on a mesh: a small deterministic software
/// rasterizer (orthographic views, z-buffer, Phong-lit smooth shading of interpolated
/// per-vertex colours, supersampled antialiasing) with a colour bar and captions drawn with
/// FreeType. No GPU, no display: the same input gives the same pixels on every machine.

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "asperity/core/fields.h"
#include "asperity/core/mesh.h"
#include "asperity/io/colormap.h"
#include "asperity/io/image.h"

namespace asperity {

/// Where the camera looks from (the mesh's own axes, y up). Iso looks from (+1, +1, +1).
enum class View { Front, Back, Left, Right, Top, Bottom, Iso };

/// The names "front", "back", "left", "right", "top", "bottom", "iso", in enum order.
std::span<const std::pair<std::string_view, View>> view_names();
/// The names of core/fields.h's name_of / parse.
inline auto enum_names(View) {
  return view_names();
}
/// The six views of `--view all`: front, back, left, right, top, iso.
std::vector<View> all_views();
/// The view of a name of view_names(). \throws InvalidInput naming the valid names.
View parse_view(std::string_view name);
/// Views by name (the CLI's comma list, the Python module's list): "all" alone is
/// all_views(); with other names it is refused (it would repeat them).
/// \throws InvalidInput for "all" among others or an unknown name.
std::vector<View> parse_views(std::span<const std::string> names);

/// The range of RenderOptions::width and height, pixels. Below 128 the colour bar (with its
/// label) alone takes the width; a picture in range can still be too small for its views (each
/// needs 16 x 16 pixels beside the bar and below the title), which render_field() says.
inline constexpr int kMinPicture = 128, kMaxPicture = 8192;

struct RenderOptions {
  /// Size of the whole picture in pixels (views, colour bar and captions). Default
  /// 1200 x 900; range [kMinPicture, kMaxPicture] each.
  int width = 1200, height = 900;
  /// The views, laid out in a near-square grid (3 x 2 for six). Default: front only.
  std::vector<View> views = {View::Front};
  /// Antialiasing: every pixel is the mean of supersample^2 samples. Default 3; range 1-4.
  int supersample = 3;
  Colormap colormap = Colormap::Viridis;
  /// Values mapped to the ends of the colour map, finite, low < high when both are given;
  /// NaN (default) takes the 1st and 99th percentile of the finite values, as the PLY
  /// colours do. Values outside are clamped; NaN and +-inf values get kNonFiniteColour.
  double range_low = std::numeric_limits<double>::quiet_NaN();
  double range_high = std::numeric_limits<double>::quiet_NaN();
  /// Colour bar label: "<field> (<unit>)"; title line above the views. Plain UTF-8 text.
  std::string field = "roughness";
  std::string unit = "1/L";
  std::string title;
  /// Phong lighting (a key light from the upper left of the viewer, ambient, a little
  /// specular). false gives the colour map's colours exactly (flat, for checks).
  bool lighting = true;
  bool colour_bar = true;
  Rgb background = {255, 255, 255};
  /// Threads (0 = the process setting); the picture does not depend on it.
  int threads = 0;
};

/// \throws InvalidInput naming the option: width and height outside [kMinPicture,
/// kMaxPicture], supersample outside [1, 4], 0 or more than 16 views, an infinite range end or
/// low >= high, threads outside [0, kMaxThreads]. render_field() calls it.
void validate(const RenderOptions& options);

/// Renders `values` (one per vertex of `mesh`) coloured by options.colormap.
/// Unreferenced vertices are ignored; faces are drawn from both sides.
/// \pre require_valid(mesh).
/// \throws InvalidInput when values.size() != #V, the mesh has no face, or an option is out
/// of range; IoError when the font file is missing.
Image render_field(const TriMesh& mesh, std::span<const double> values,
                   const RenderOptions& options = {});

/// The caption of a picture when none is given (`asperity render` without --title, Python's
/// render without title): "NAME: FIELD, ε = E L", NAME the input's file name (left out
/// with its colon when empty), the ε part only for a finite `scale`, the map's own eps.
std::string default_title(std::string_view name, std::string_view field, double scale);

/// The field table of RenderOptions (core/fields.h): the options that are one value
/// (--size, --range, --view have their parsers below).
std::span<const Field<RenderOptions>> option_fields(std::type_identity<RenderOptions>);
/// --size "W" or "WxH" into `o`: W alone keeps the default aspect ratio, its height at least
/// kMinPicture. \throws InvalidInput.
void parse_picture_size(std::string_view text, RenderOptions& o);
/// --range "auto" or "LO,HI" (finite, LO < HI) into `o`. \throws InvalidInput.
void parse_value_range(std::string_view text, RenderOptions& o);

}  // namespace asperity
