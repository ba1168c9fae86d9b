#include "asperity/render/render.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/core/toolkit.h"
#include "core/parallel.h"
#include "render/text.h"

namespace asperity {
namespace {

using Vec = Eigen::Vector3d;

constexpr std::array<std::pair<std::string_view, View>, 7> kViews = {{
    {"front", View::Front},
    {"back", View::Back},
    {"left", View::Left},
    {"right", View::Right},
    {"top", View::Top},
    {"bottom", View::Bottom},
    {"iso", View::Iso},
}};

// Camera frame of a view: `toward` points from the mesh to the viewer, `up` is the screen's
// up, right = up x toward.
struct Camera {
  Vec right, up, toward;
};

Camera camera_of(View view) {
  Vec toward(0, 0, 1), up(0, 1, 0);
  switch (view) {
    case View::Front:
      toward = {0, 0, 1};
      break;
    case View::Back:
      toward = {0, 0, -1};
      break;
    case View::Left:
      toward = {-1, 0, 0};
      break;
    case View::Right:
      toward = {1, 0, 0};
      break;
    case View::Top:
      toward = {0, 1, 0};
      up = {0, 0, -1};
      break;
    case View::Bottom:
      toward = {0, -1, 0};
      up = {0, 0, 1};
      break;
    case View::Iso:
      toward = Vec(1, 1, 1).normalized();
      up = (up - up.dot(toward) * toward).normalized();
      break;
  }
  return {up.cross(toward), up, toward};
}

// Area-weighted vertex normals (zero for unreferenced vertices and degenerate fans).
Positions vertex_normals(const TriMesh& m) {
  Positions n = Positions::Zero(m.V.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Vec fn = (b - a).cross(c - a);  // |fn| = twice the area
    for (int k = 0; k < 3; ++k) n.row(m.F(f, k)) += fn.transpose();
  }
  for (Eigen::Index v = 0; v < n.rows(); ++v) {
    const double len = n.row(v).norm();
    if (len > 0) n.row(v) /= len;
  }
  return n;
}

// One view rasterized at supersampled resolution into a rectangle of the picture.
class ViewRenderer {
 public:
  ViewRenderer(const TriMesh& mesh, const Positions& normals, const std::vector<Rgb>& colours,
               const std::vector<uint8_t>& referenced, const RenderOptions& o)
      : mesh_(mesh), normals_(normals), colours_(colours), referenced_(referenced), o_(o) {}

  void draw(View view, Image& image, int x0, int y0, int w, int h) {
    const int s = o_.supersample;
    const int sw = w * s, sh = h * s;
    const Camera cam = camera_of(view);
    // Orthographic fit of the referenced vertices into the cell, with a margin.
    double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
    const auto nv = mesh_.V.rows();
    std::vector<float> sx(static_cast<size_t>(nv)), sy(sx.size()), sz(sx.size());
    for (Eigen::Index v = 0; v < nv; ++v) {
      if (!referenced_[static_cast<size_t>(v)]) continue;
      const Vec p = mesh_.V.row(v);
      const double x = p.dot(cam.right), y = p.dot(cam.up);
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
      lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
    const double margin = 0.04;
    const double span_x = std::max(hi_x - lo_x, 1e-300), span_y = std::max(hi_y - lo_y, 1e-300);
    const double scale = std::min(sw * (1 - 2 * margin) / span_x, sh * (1 - 2 * margin) / span_y);
    const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
    for (Eigen::Index v = 0; v < nv; ++v) {
      const Vec p = mesh_.V.row(v);
      const auto i = static_cast<size_t>(v);
      sx[i] = static_cast<float>((p.dot(cam.right) - cx) * scale + 0.5 * sw);
      sy[i] = static_cast<float>(0.5 * sh - (p.dot(cam.up) - cy) * scale);
      sz[i] = static_cast<float>(p.dot(cam.toward));
    }

    // Visibility pass: nearest face per sample (deferred shading: each sample is shaded
    // once, however many faces cover it).
    const size_t samples = static_cast<size_t>(sw) * static_cast<size_t>(sh);
    depth_.assign(samples, -INFINITY);
    face_.assign(samples, -1);
    // Parallel over bands of rows: the faces are binned by the bands their rows touch (a
    // counting sort that keeps face order), each band rasterizes its faces in that order
    // and writes only its own rows, so the result is the serial one for any thread count.
    const int bands = std::max(1, std::min(sh / 8, 64));
    // Band b holds rows [row0(b), row0(b + 1)); band_of(y) inverts it exactly.
    auto row0 = [&](int64_t b) { return static_cast<int>(b * sh / bands); };
    auto band_of = [&](int y) {
      auto b = static_cast<int32_t>(static_cast<int64_t>(y) * bands / sh);
      while (b + 1 < bands && row0(b + 1) <= y) ++b;
      while (row0(b) > y) --b;
      return b;
    };
    const auto nf = static_cast<size_t>(mesh_.F.rows());
    std::vector<int32_t> first(nf), last(nf), start(static_cast<size_t>(bands) + 1, 0);
    for (size_t f = 0; f < nf; ++f) {
      float lo = INFINITY, hi = -INFINITY;
      for (int k = 0; k < 3; ++k) {
        const float y = sy[static_cast<size_t>(mesh_.F(static_cast<Eigen::Index>(f), k))];
        lo = std::min(lo, y), hi = std::max(hi, y);
      }
      if (!(lo <= hi) || hi < 0 || lo > static_cast<float>(sh)) {  // off screen or NaN
        first[f] = 1, last[f] = 0;
        continue;
      }
      first[f] = band_of(std::clamp(static_cast<int>(std::floor(lo)), 0, sh - 1));
      last[f] = band_of(std::clamp(static_cast<int>(std::ceil(hi)), 0, sh - 1));
      for (int32_t b = first[f]; b <= last[f]; ++b) ++start[static_cast<size_t>(b) + 1];
    }
    for (int b = 0; b < bands; ++b) start[b + 1] += start[b];
    std::vector<int32_t> binned(static_cast<size_t>(start[bands]));
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (size_t f = 0; f < nf; ++f)
      for (int32_t b = first[f]; b <= last[f]; ++b)
        binned[static_cast<size_t>(fill[static_cast<size_t>(b)]++)] = static_cast<int32_t>(f);
    detail::parallel_for(
        detail::Threads{o_.threads}, bands, [] { return 0; },
        [&](int64_t band, int&) {
          const int band_y0 = row0(band), band_y1 = row0(band + 1) - 1;
          const std::span<const int32_t> faces(binned.data() + start[band],
                                               binned.data() + start[band + 1]);
          rasterize_band(faces, sx, sy, sz, sw, band_y0, band_y1);
        },
        1);

    // Shading and resolve: each pixel is the mean of its s x s samples.
    const Vec light = (-0.45 * cam.right + 0.55 * cam.up + 0.70 * cam.toward).normalized();
    const Vec half = (light + cam.toward).normalized();
    detail::parallel_for(
        detail::Threads{o_.threads}, h, [] { return 0; },
        [&](int64_t row, int&) {
          const int y = static_cast<int>(row);
          for (int x = 0; x < w; ++x) {
            double sum[3] = {0, 0, 0};
            bool any = false;
            for (int j = 0; j < s; ++j) {
              for (int i = 0; i < s; ++i) {
                const int X = x * s + i, Y = y * s + j;
                const size_t k = static_cast<size_t>(Y) * static_cast<size_t>(sw) + X;
                if (face_[k] < 0) {
                  for (int ch = 0; ch < 3; ++ch) sum[ch] += o_.background[ch];
                  continue;
                }
                double rgb[3];
                shade(face_[k], X, Y, sx, sy, cam, light, half, rgb);
                for (int ch = 0; ch < 3; ++ch) sum[ch] += rgb[ch];
                any = true;
              }
            }
            if (!any) continue;  // the picture already holds the background there
            uint8_t* p = image.at(x0 + x, y0 + y);
            for (int ch = 0; ch < 3; ++ch)
              p[ch] = static_cast<uint8_t>(std::clamp(std::lround(sum[ch] / (s * s)), 0L, 255L));
          }
        },
        4);
  }

 private:
  // Nearest face per sample of rows [y0, y1]. Sample centres at (i + 0.5, j + 0.5); a sample
  // on a shared edge goes to either face, the first in face order at equal depth.
  void rasterize_band(std::span<const int32_t> faces, const std::vector<float>& sx,
                      const std::vector<float>& sy, const std::vector<float>& sz, int sw,
                      int band_y0, int band_y1) {
    for (const int32_t f : faces) {
      const auto a = static_cast<size_t>(mesh_.F(f, 0)), b = static_cast<size_t>(mesh_.F(f, 1)),
                 c = static_cast<size_t>(mesh_.F(f, 2));
      const float ax = sx[a], ay = sy[a], bx = sx[b], by = sy[b], qx = sx[c], qy = sy[c];
      const int y_min = std::max(band_y0, static_cast<int>(std::floor(std::min({ay, by, qy}))));
      const int y_max = std::min(band_y1, static_cast<int>(std::ceil(std::max({ay, by, qy}))));
      if (y_min > y_max) continue;
      const float area = (bx - ax) * (qy - ay) - (by - ay) * (qx - ax);
      if (!(area != 0) || !std::isfinite(area)) continue;
      const float inv = 1.0f / area;
      const int x_min = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, qx}))));
      const int x_max = std::min(sw - 1, static_cast<int>(std::ceil(std::max({ax, bx, qx}))));
      for (int y = y_min; y <= y_max; ++y) {
        const float py = static_cast<float>(y) + 0.5f;
        for (int x = x_min; x <= x_max; ++x) {
          const float px = static_cast<float>(x) + 0.5f;
          // Barycentric weights of a, b, c (signed areas over the face's, any winding).
          const float wa = ((bx - px) * (qy - py) - (by - py) * (qx - px)) * inv;
          const float wb = ((qx - px) * (ay - py) - (qy - py) * (ax - px)) * inv;
          const float wc = 1.0f - wa - wb;
          if (wa < 0 || wb < 0 || wc < 0) continue;
          const float z = wa * sz[a] + wb * sz[b] + wc * sz[c];
          const size_t k = static_cast<size_t>(y) * static_cast<size_t>(sw) + x;
          if (z > depth_[k]) {
            depth_[k] = z;
            face_[k] = static_cast<int32_t>(f);
          }
        }
      }
    }
  }

  void shade(int32_t f, int X, int Y, const std::vector<float>& sx, const std::vector<float>& sy,
             const Camera& cam, const Vec& light, const Vec& half, double rgb[3]) const {
    const size_t v[3] = {static_cast<size_t>(mesh_.F(f, 0)), static_cast<size_t>(mesh_.F(f, 1)),
                         static_cast<size_t>(mesh_.F(f, 2))};
    const double px = X + 0.5, py = Y + 0.5;
    const double ax = sx[v[0]], ay = sy[v[0]], bx = sx[v[1]], by = sy[v[1]], cx = sx[v[2]],
                 cy = sy[v[2]];
    const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    double w[3];
    w[0] = std::clamp(((bx - px) * (cy - py) - (by - py) * (cx - px)) / area, 0.0, 1.0);
    w[1] = std::clamp(((cx - px) * (ay - py) - (cy - py) * (ax - px)) / area, 0.0, 1.0);
    w[2] = std::max(0.0, 1.0 - w[0] - w[1]);
    double albedo[3] = {0, 0, 0};
    Vec n = Vec::Zero();
    for (int k = 0; k < 3; ++k) {
      for (int ch = 0; ch < 3; ++ch) albedo[ch] += w[k] * colours_[v[k]][ch];
      n += w[k] * normals_.row(static_cast<Eigen::Index>(v[k])).transpose();
    }
    if (!o_.lighting) {
      for (int ch = 0; ch < 3; ++ch) rgb[ch] = albedo[ch];
      return;
    }
    if (n.squaredNorm() == 0) {  // no usable vertex normal: the face's own
      const Vec a = mesh_.V.row(static_cast<Eigen::Index>(v[0])),
                b = mesh_.V.row(static_cast<Eigen::Index>(v[1])),
                c = mesh_.V.row(static_cast<Eigen::Index>(v[2]));
      n = (b - a).cross(c - a);
    }
    n.normalize();
    if (n.dot(cam.toward) < 0) n = -n;  // two-sided: back faces seen through holes
    const double diffuse = std::max(0.0, n.dot(light));
    const double c1 = std::max(0.0, n.dot(half)), c2 = c1 * c1, c4 = c2 * c2, c8 = c4 * c4;
    const double specular = 0.12 * (c8 * c8 * c8 * c8) * c8;  // Blinn-Phong exponent 40
    for (int ch = 0; ch < 3; ++ch)
      rgb[ch] = albedo[ch] * (0.32 + 0.68 * diffuse) + 255.0 * specular;
  }

  const TriMesh& mesh_;
  const Positions& normals_;
  const std::vector<Rgb>& colours_;
  const std::vector<uint8_t>& referenced_;
  const RenderOptions& o_;
  std::vector<float> depth_;
  std::vector<int32_t> face_;
};

// Round tick values inside [lo, hi]: steps of 1, 2 or 5 times a power of ten, about four.
std::vector<double> nice_ticks(double lo, double hi) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / 4;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / p < 1.5 ? p : raw / p < 3.5 ? 2 * p : raw / p < 7.5 ? 5 * p : 10 * p;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1)
    out.push_back(std::abs(k) < 1e-9 ? 0.0 : k * step);
  return out;
}

std::string tick_label(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

void fill_rect(Image& image, int x0, int y0, int w, int h, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(image.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x0 + w); ++x) {
      uint8_t* p = image.at(x, y);
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
}

}  // namespace

std::span<const std::pair<std::string_view, View>> view_names() {
  return kViews;
}

std::vector<View> all_views() {
  return {View::Front, View::Back, View::Left, View::Right, View::Top, View::Iso};
}

View parse_view(std::string_view name) {
  std::string list;
  for (const auto& [n, view] : kViews) {
    if (n == name) return view;
    list += std::string(n) + ", ";
  }
  throw InvalidInput("unknown view '" + std::string(name) + "' (" + list + "or all)");
}

std::vector<View> parse_views(std::span<const std::string> names) {
  if (names.size() == 1 && names[0] == "all") return all_views();
  std::vector<View> out;
  for (const std::string& name : names) {
    if (name == "all")
      throw InvalidInput(
          "views: 'all' stands alone (it is front, back, left, right, top and iso); give it "
          "alone or list the views");
    out.push_back(parse_view(name));
  }
  return out;
}

void validate(const RenderOptions& o) {
  check_fields(o, "render");  // width, height, supersample, colormap: the field table's
  if (o.views.empty() || o.views.size() > 16) throw InvalidInput("render: need 1 to 16 views");
  for (const View v : o.views)
    if (static_cast<size_t>(v) >= kViews.size()) throw InvalidInput("render: unknown view");
  // NaN means "the percentile"; anything else must be a finite end, low below high.
  for (const double end : {o.range_low, o.range_high})
    if (std::isinf(end)) throw InvalidInput("render: the colour range must be finite");
  if (!std::isnan(o.range_low) && !std::isnan(o.range_high) && !(o.range_low < o.range_high))
    throw InvalidInput("render: the colour range needs low < high, got " +
                       detail::format_number(o.range_low) + ", " +
                       detail::format_number(o.range_high));
  validate_threads(o.threads, "render");
}

Image render_field(const TriMesh& mesh, std::span<const double> values, const RenderOptions& o) {
  if (static_cast<Eigen::Index>(values.size()) != mesh.V.rows())
    throw InvalidInput("render: need one value per vertex (" + std::to_string(mesh.V.rows()) +
                       "), got " + std::to_string(values.size()));
  if (mesh.F.rows() == 0) throw InvalidInput("render: the mesh has no face");
  validate(o);

  // Colour range: the options' or the 1st-99th percentiles of the finite values (colorize()'s
  // rule, as the PLY colours); non-finite values get kNonFiniteColour.
  double lo = o.range_low, hi = o.range_high;
  if (std::isnan(lo) || std::isnan(hi)) {
    const auto [plo, phi] = colour_range(values);
    if (std::isnan(lo)) lo = plo;
    if (std::isnan(hi)) hi = phi;
  }
  if (lo > hi)
    throw InvalidInput("render: the colour range needs low <= high, got " +
                       detail::format_number(lo) + ", " + detail::format_number(hi) +
                       " (one end given, the other from the percentiles)");
  std::vector<Rgb> colours(values.size());
  for (size_t i = 0; i < values.size(); ++i)
    colours[i] = std::isfinite(values[i])
                     ? map_colour(hi > lo ? (values[i] - lo) / (hi - lo) : 0.0, o.colormap)
                     : kNonFiniteColour;
  const std::vector<uint8_t> referenced = referenced_mask(mesh);
  const Positions normals = vertex_normals(mesh);

  Image image(o.width, o.height, o.background[0], o.background[1], o.background[2]);
  const int font_px = std::clamp(o.height / 40, 11, 48);
  detail::Font font(font_px), small(std::max(10, font_px * 5 / 6));
  const Rgb ink = {30, 30, 30};
  const int pad = font_px / 2 + 2;
  const int title_h = o.title.empty() ? 0 : font_px * 2;
  std::string bar_label = o.field;
  if (!o.unit.empty()) bar_label += " (" + o.unit + ")";
  const int bar_w =
      o.colour_bar ? std::max({font_px * 7, o.width / 9, small.width(bar_label) + 2 * pad}) : 0;

  // Views in a grid of near-square shape.
  const int n = static_cast<int>(o.views.size());
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) - 1e-9));
  const int rows = (n + cols - 1) / cols;
  const int area_w = o.width - bar_w, area_h = o.height - title_h;
  const int cell_w = area_w / cols, cell_h = area_h / rows;
  if (cell_w < 16 || cell_h < 16)
    throw InvalidInput("render: at " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                       " each of the " + std::to_string(n) + " views gets " +
                       std::to_string(std::max(cell_w, 0)) + "x" +
                       std::to_string(std::max(cell_h, 0)) +
                       " pixels beside the colour bar and below the title, less than 16x16: "
                       "make the picture larger or show fewer views");
  ViewRenderer renderer(mesh, normals, colours, referenced, o);
  for (int i = 0; i < n; ++i) {
    const int cx = (i % cols) * cell_w, cy = title_h + (i / cols) * cell_h;
    renderer.draw(o.views[static_cast<size_t>(i)], image, cx, cy, cell_w, cell_h);
    if (n > 1)
      small.draw(image, cx + pad, cy + small.ascent() + 2,
                 std::string(kViews[static_cast<size_t>(o.views[static_cast<size_t>(i)])].first),
                 ink);
  }
  if (!o.title.empty()) font.draw(image, pad, pad + font.ascent(), o.title, ink);

  if (o.colour_bar) {
    // A vertical bar, high values on top, five labelled ticks.
    const int bx = area_w + pad, bw = std::max(12, bar_w / 6);
    const int label_y = title_h + font_px;
    const int by0 = label_y + font_px, by1 = o.height - 2 * font_px;
    small.draw(image, std::min(bx, o.width - small.width(bar_label) - pad), label_y, bar_label,
               ink);
    if (by1 - by0 > 10) {
      for (int y = by0; y <= by1; ++y) {
        const double t = 1.0 - static_cast<double>(y - by0) / (by1 - by0);
        fill_rect(image, bx, y, bw, 1, map_colour(t, o.colormap));
      }
      fill_rect(image, bx - 1, by0 - 1, bw + 2, 1, ink);
      fill_rect(image, bx - 1, by1 + 1, bw + 2, 1, ink);
      fill_rect(image, bx - 1, by0 - 1, 1, by1 - by0 + 3, ink);
      fill_rect(image, bx + bw, by0 - 1, 1, by1 - by0 + 3, ink);
      // Round ticks, plus the two ends when no tick is near them; an end beyond which
      // values were clamped says so.
      auto y_of = [&](double v) {
        return hi > lo ? by1 - static_cast<int>(std::lround((v - lo) / (hi - lo) * (by1 - by0)))
                       : by1;
      };
      double vmin = hi, vmax = lo;  // the finite values' ends
      for (const double v : values)
        if (std::isfinite(v)) vmin = std::min(vmin, v), vmax = std::max(vmax, v);
      const int gap = small.ascent() + 4;
      std::vector<std::pair<int, std::string>> labels;
      for (const double t : nice_ticks(lo, hi)) labels.push_back({y_of(t), tick_label(t)});
      auto add_end = [&](double v, bool clamped) {
        const int y = y_of(v);
        for (auto it = labels.begin(); it != labels.end();)
          it = std::abs(it->first - y) < gap ? labels.erase(it) : it + 1;
        labels.push_back({y, (clamped ? (v == hi ? "\u2265 " : "\u2264 ") : "") + tick_label(v)});
      };
      if (hi > lo) {
        add_end(hi, vmax > hi);
        add_end(lo, vmin < lo);
      }
      for (const auto& [y, text] : labels) {
        fill_rect(image, bx + bw, y, 4, 1, ink);
        small.draw(image, bx + bw + 6, y + small.ascent() / 2, text, ink);
      }
    }
  }
  return image;
}

std::string default_title(std::string_view name, std::string_view field, double scale) {
  std::string title =
      name.empty() ? std::string(field) : std::string(name) + ": " + std::string(field);
  if (std::isfinite(scale)) title += ", \u03b5 = " + detail::format_number(scale) + " L";
  return title;
}

}  // namespace asperity
