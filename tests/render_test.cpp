#include "asperity/render/render.h"

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/io/image.h"
#include "asperity/io/mesh_io.h"
#include "cli_runner.h"
#include "shapes.h"

namespace asperity {
namespace {

using test_support::run_cli;

// The unit sphere coloured by height y over [-1, 1], one view, no captions.
struct SphereScene {
  TriMesh mesh = shapes::geodesic_sphere(24);
  std::vector<double> height;
  RenderOptions options;
  SphereScene() {
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) height.push_back(mesh.V(v, 1));
    options.width = options.height = 200;
    options.supersample = 1;
    options.range_low = -1;
    options.range_high = 1;
    options.colour_bar = false;
    options.lighting = false;
  }
};

// The documented fit of a 200 x 200 single view: the referenced vertices' projected
// bounding box, centred, scaled to fill 92 % of the side (4 % margins).
struct Fit {
  double scale, cx, cy;
  Fit(const TriMesh& m, int x_axis, int y_axis) {
    const double lx = m.V.col(x_axis).minCoeff(), hx = m.V.col(x_axis).maxCoeff();
    const double ly = m.V.col(y_axis).minCoeff(), hy = m.V.col(y_axis).maxCoeff();
    scale = std::min(184 / (hx - lx), 184 / (hy - ly));
    cx = (lx + hx) / 2, cy = (ly + hy) / 2;
  }
  int px(double X) const { return static_cast<int>(std::floor(100 + (X - cx) * scale)); }
  int py(double Y) const { return static_cast<int>(std::floor(100 - (Y - cy) * scale)); }
  /// The height seen at the centre of pixel row y.
  double height_at(int y) const { return cy - (y + 0.5 - 100) / scale; }
};

// libpng's own reader (simplified API), to check what encode_png wrote.
Image decode_png(const uint8_t* data, size_t size) {
  png_image decoded{};
  decoded.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&decoded, data, size)) return {};
  decoded.format = PNG_FORMAT_RGB;
  Image out(static_cast<int>(decoded.width), static_cast<int>(decoded.height));
  if (out.rgb.size() != PNG_IMAGE_SIZE(decoded) ||
      !png_image_finish_read(&decoded, nullptr, out.rgb.data(), 0, nullptr))
    return {};
  return out;
}

void expect_near_colour(const Image& image, int x, int y, Rgb want, int tolerance) {
  const uint8_t* p = image.at(x, y);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(p[c], want[c], tolerance) << "pixel (" << x << ", " << y << ") channel " << c;
}

TEST(Render, FrontViewOfSphereColouredByHeight) {
  const SphereScene s;
  const Image image = render_field(s.mesh, s.height, s.options);
  ASSERT_EQ(image.width, 200);
  ASSERT_EQ(image.height, 200);
  // Inside the silhouette the colour is the map at the height seen there: the projection is
  // orthographic, so a pixel sees the height of its own centre, and the height is linear on
  // each face; only the colour map's bends between vertices cost a few units.
  const Fit fit(s.mesh, 0, 1);
  for (const double Y : {-0.8, -0.5, 0.0, 0.3, 0.7}) {
    const int x = fit.px(0.1), y = fit.py(Y);
    expect_near_colour(image, x, y, map_colour((fit.height_at(y) + 1) / 2), 3);
  }
  // Outside the silhouette: exactly the background.
  for (const auto& [x, y] : {std::pair{0, 0}, {199, 199}, {100, 2}, {197, 100}, {30, 30}})
    expect_near_colour(image, x, y, {255, 255, 255}, 0);
}

TEST(Render, TopViewSeesTheNorthPole) {
  SphereScene s;
  s.options.views = {View::Top};
  const Image image = render_field(s.mesh, s.height, s.options);
  // Looking down the y axis, the centre is the top of the sphere: the last colour.
  expect_near_colour(image, 100, 100, map_colour(1.0), 3);
  s.options.views = {View::Bottom};
  expect_near_colour(render_field(s.mesh, s.height, s.options), 100, 100, map_colour(0.0), 3);
}

TEST(Render, LightingIsBrightestWhereTheNormalFacesTheLight) {
  // A constant field: only the lighting varies. The key light comes from the viewer's upper
  // left, so the upper-left of the sphere is brighter than its centre and its lower right.
  SphereScene s;
  s.options.lighting = true;
  const std::vector<double> constant(s.height.size(), 0.0);
  const Image image = render_field(s.mesh, constant, s.options);
  const Fit fit(s.mesh, 0, 1);
  auto luminance = [&](double X, double Y) {
    const uint8_t* p = image.at(fit.px(X), fit.py(Y));
    return p[0] + p[1] + p[2];
  };
  EXPECT_GT(luminance(-0.35, 0.4), luminance(0, 0));
  EXPECT_GT(luminance(0, 0), luminance(0.35, -0.4));
  EXPECT_GT(luminance(0.35, -0.4), luminance(0.7, -0.65));
  // Lit colours stay below the unlit ones except for the small specular highlight.
  s.options.lighting = false;
  const Image flat = render_field(s.mesh, constant, s.options);
  const uint8_t* lit = image.at(fit.px(0.6), fit.py(-0.6));
  const uint8_t* unlit = flat.at(fit.px(0.6), fit.py(-0.6));
  for (int c = 0; c < 3; ++c) EXPECT_LT(lit[c], unlit[c]);
}

TEST(Render, SamePngBytesTwiceAndAPngRoundTrip) {
  SphereScene s;
  s.options.lighting = true;
  s.options.colour_bar = true;
  s.options.title = "sphere: height, \u03b5 = 0.01 L";
  s.options.width = 320;
  s.options.supersample = 2;
  const Image image = render_field(s.mesh, s.height, s.options);
  const std::vector<uint8_t> a = encode_png(image);
  const std::vector<uint8_t> b = encode_png(render_field(s.mesh, s.height, s.options));
  EXPECT_EQ(a, b);
  // libpng's own reader gives back every pixel.
  const Image back = decode_png(a.data(), a.size());
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.rgb, image.rgb);
}

TEST(Render, SamePixelsForOneAndTwoThreads) {
#ifndef ASPERITY_WITH_OPENMP
  GTEST_SKIP() << "built without OpenMP: one thread only";
#endif
  SphereScene s;
  s.options.lighting = true;
  s.options.supersample = 2;
  s.options.views = all_views();
  s.options.width = 330;
  s.options.threads = 1;
  const Image one = render_field(s.mesh, s.height, s.options);
  s.options.threads = 2;
  EXPECT_EQ(render_field(s.mesh, s.height, s.options).rgb, one.rgb);
}

TEST(Render, ColourBarAndCaptionAreDrawn) {
  SphereScene s;
  s.options.width = 300;
  s.options.colour_bar = true;
  const Image with = render_field(s.mesh, s.height, s.options);
  // The bar holds the whole map: its top is the last colour, its bottom the first.
  bool found_high = false, found_low = false;
  for (int y = 0; y < with.height; ++y)
    for (int x = 200; x < with.width; ++x) {
      const uint8_t* p = with.at(x, y);
      const Rgb hi = map_colour(1.0), lo = map_colour(0.0);
      found_high |= p[0] == hi[0] && p[1] == hi[1] && p[2] == hi[2];
      found_low |= p[0] == lo[0] && p[1] == lo[1] && p[2] == lo[2];
    }
  EXPECT_TRUE(found_high && found_low);
  // A title darkens pixels of the top band that are background without it.
  s.options.title = "height";
  const Image titled = render_field(s.mesh, s.height, s.options);
  int dark = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 60; ++x) dark += titled.at(x, y)[0] < 128;
  EXPECT_GT(dark, 5);
}

TEST(Render, AllViewsMakeAGrid) {
  SphereScene s;
  s.options.views = all_views();
  s.options.width = 300;
  const Image image = render_field(s.mesh, s.height, s.options);
  // Three columns of 100 pixels: each cell's centre is on its sphere, its corner is not.
  for (int cell = 0; cell < 6; ++cell) {
    const int cx = (cell % 3) * 100 + 50, cy = (cell / 3) * 100 + 50;
    const uint8_t* centre = image.at(cx, cy);
    EXPECT_FALSE(centre[0] == 255 && centre[1] == 255 && centre[2] == 255) << "cell " << cell;
  }
}

TEST(Render, RefusesBadInput) {
  const SphereScene s;
  EXPECT_THROW(render_field(s.mesh, std::vector<double>(3, 0.0), s.options), InvalidInput);
  TriMesh no_faces{s.mesh.V, Triangles(0, 3)};
  EXPECT_THROW(render_field(no_faces, s.height, s.options), InvalidInput);
  RenderOptions bad = s.options;
  bad.supersample = 9;
  EXPECT_THROW(render_field(s.mesh, s.height, bad), InvalidInput);
  bad = s.options;
  bad.range_low = 2;
  bad.range_high = 1;
  EXPECT_THROW(render_field(s.mesh, s.height, bad), InvalidInput);
}

TEST(Render, PlyFieldsAreReadBack) {
  const TriMesh m = shapes::geodesic_sphere(3);
  std::vector<double> a(static_cast<size_t>(m.V.rows())), b(a.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = 0.25 * static_cast<double>(i), b[i] = -1.0;
  const std::string path =
      (std::filesystem::temp_directory_path() / "asperity_render_fields.ply").string();
  const ScalarField fields[] = {{"roughness", a}, {"other", b}};
  write_ply(path, m, fields, std::vector<Rgb>(a.size(), Rgb{1, 2, 3}));
  const MeshWithFields in = read_mesh_with_fields(path);
  ASSERT_EQ(in.fields.size(), 5u);  // roughness, other, red, green, blue
  EXPECT_EQ(in.fields[0].name, "roughness");
  EXPECT_EQ(in.fields[0].values, a);  // quarter steps are exact in float
  EXPECT_EQ(in.fields[1].values, b);
  EXPECT_EQ(in.fields[3].name, "green");
  EXPECT_EQ(in.fields[3].values, std::vector<double>(a.size(), 2.0));
  EXPECT_EQ(in.mesh.F, m.F);
  std::filesystem::remove(path);
}

TEST(RenderCli, PictureOfAComputedOrStoredMap) {
  const auto dir = std::filesystem::temp_directory_path() / "asperity_cli_render";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string mesh = (dir / "sphere.off").string();
  TriMesh m = shapes::geodesic_sphere(12);
  shapes::jitter(m, 0.01, 3);
  write_mesh(mesh, m);
  const std::string map = (dir / "map.ply").string(), png = (dir / "map.png").string();
  ASSERT_EQ(run_cli("roughness " + mesh + " -o " + map + " --quiet").code, 0);
  // From the PLY's own property, and computed from the mesh: the same picture.
  auto r = run_cli("render " + map + " -o " + png + " --size 240x180 --title t --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string from_ply = test_support::slurp(png);
  r = run_cli("render " + mesh + " -o " + png + " --size 240x180 --title t --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string from_mesh = test_support::slurp(png);
  const Image a = decode_png(reinterpret_cast<const uint8_t*>(from_ply.data()), from_ply.size());
  const Image b = decode_png(reinterpret_cast<const uint8_t*>(from_mesh.data()), from_mesh.size());
  ASSERT_EQ(a.width, 240);
  ASSERT_EQ(a.height, 180);
  ASSERT_EQ(b.rgb.size(), a.rgb.size());
  // The PLY stores float values: the pictures may differ only by the colour steps that a
  // float rounding can move.
  int worst = 0, not_background = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    worst = std::max(worst, std::abs(int{a.rgb[i]} - int{b.rgb[i]}));
    not_background += a.rgb[i] != 255;
  }
  EXPECT_LE(worst, 2);
  EXPECT_GT(not_background, 240 * 180 / 10);
  r = run_cli("render " + map + " -o " + png + " --field nope --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("it has: roughness, quality"), std::string::npos) << r.out;
  EXPECT_EQ(run_cli("render " + map + " -o " + (dir / "x.jpg").string()).code, 2);
  EXPECT_EQ(run_cli("render " + map + " -o " + png + " --view sideways").code, 2);
  EXPECT_EQ(run_cli("render " + map + " -o " + png + " --range 3,1").code, 2);
  EXPECT_EQ(run_cli("render " + map + " -o " + png + " --size 10x10").code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.jpg"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace asperity
