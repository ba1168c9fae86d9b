#include "asperity/render/report.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "cli_runner.h"
#include "shapes.h"

namespace asperity {
namespace {

using test_support::run_cli;

// The page's payload decoded as the viewer does: base64, gunzip, then a section of `size`-byte
// elements un-shuffled.
struct Decoded {
  std::vector<unsigned char> bytes;

  explicit Decoded(const std::string& page) {
    const auto a = page.find("id=\"asperity-data\">");
    const auto b = page.find("</script>", a);
    std::string text = page.substr(a + 19, b - a - 19);
    std::vector<unsigned char> gz;
    uint32_t acc = 0;
    int bits = 0;
    for (char c : text) {
      int v;
      if (c >= 'A' && c <= 'Z')
        v = c - 'A';
      else if (c >= 'a' && c <= 'z')
        v = c - 'a' + 26;
      else if (c >= '0' && c <= '9')
        v = c - '0' + 52;
      else if (c == '+')
        v = 62;
      else if (c == '/')
        v = 63;
      else
        continue;  // newlines and padding
      acc = acc << 6 | static_cast<uint32_t>(v);
      bits += 6;
      if (bits >= 8) gz.push_back(static_cast<unsigned char>(acc >> (bits -= 8)));
    }
    z_stream z{};
    EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
    z.next_in = gz.data();
    z.avail_in = static_cast<uInt>(gz.size());
    unsigned char chunk[65536];
    int status;
    do {
      z.next_out = chunk;
      z.avail_out = sizeof chunk;
      status = inflate(&z, Z_NO_FLUSH);
      bytes.insert(bytes.end(), chunk, chunk + (sizeof chunk - z.avail_out));
    } while (status == Z_OK);
    EXPECT_EQ(status, Z_STREAM_END);
    inflateEnd(&z);
  }

  template <typename T>
  std::vector<T> section(size_t offset, size_t length) const {
    const size_t count = length / sizeof(T);
    std::vector<T> out(count);
    auto* dst = reinterpret_cast<unsigned char*>(out.data());
    for (size_t b = 0; b < sizeof(T); ++b)
      for (size_t i = 0; i < count; ++i) dst[i * sizeof(T) + b] = bytes[offset + b * count + i];
    return out;
  }
};

// The {"offset": O, "length": N} after `key` in the meta block.
std::pair<size_t, size_t> section_of(const std::string& page, const std::string& key) {
  const std::string head = "\"" + key + "\": {\"offset\": ";
  const size_t at = page.find(head);
  EXPECT_NE(at, std::string::npos) << key;
  size_t end = 0;
  const size_t offset = std::stoull(page.substr(at + head.size()), &end);
  const std::string length = "\"length\": ";
  const size_t length_at = page.find(length, at + head.size() + end) + length.size();
  return {offset, std::stoull(page.substr(length_at))};
}

struct Scene {
  TriMesh mesh = shapes::geodesic_sphere(6);
  std::vector<double> height;
  Scene() {
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) height.push_back(mesh.V(i, 1));
  }
  std::string page(const ReportOptions& o = {}) const {
    const ReportMesh m{"sphere", &mesh, {{"height", "", std::nan(""), height}}, ""};
    return report_html(std::span(&m, 1), o);
  }
};

// The maps of a PLY that asperity wrote: colours and normals are not maps, `quality` is
// dropped beside `roughness` (its copy) but kept alone; units and scales come from the names.
TEST(Report, FieldsOfAPlyAreItsMaps) {
  auto fields = [](std::vector<std::string> names) {
    std::vector<VertexField> props;
    for (const std::string& n : names) props.push_back({n, {1.0, 2.0}});
    std::vector<std::string> kept;
    for (const ReportField& f : report_fields(std::move(props))) kept.push_back(f.name);
    return kept;
  };
  using Names = std::vector<std::string>;
  EXPECT_EQ(fields({"red", "green", "blue", "nx", "roughness", "quality", "kmax", "region"}),
            (Names{"roughness", "kmax", "region"}));
  EXPECT_EQ(fields({"quality", "texture_u"}), (Names{"quality"}));
  EXPECT_EQ(field_unit("roughness_0.02"), "1/L");
  EXPECT_EQ(field_unit("kav_smoothed"), "1/L");
  EXPECT_EQ(field_unit("region"), "");
  EXPECT_EQ(field_unit("distortion"), "");
  EXPECT_DOUBLE_EQ(field_scale("roughness_0.02"), 0.02);
  EXPECT_DOUBLE_EQ(field_scale("kav_smoothed_0.005"), 0.005);
  for (const char* none :
       {"roughness", "kav_smoothed", "roughness_0", "roughness_-1", "_0.1", "roughness_0.02x"})
    EXPECT_TRUE(std::isnan(field_scale(none))) << none;
  // kmax is in 1/L or in inverse input units depending on the command: only the file says.
  EXPECT_EQ(field_unit("kmax"), "");
  std::vector<VertexField> named = {
      {"kmax", {1.0}, "1/input unit"}, {"kmin", {1.0}}, {"roughness", {1.0}, "1/L"}};
  const std::vector<ReportField> units = report_fields(std::move(named));
  ASSERT_EQ(units.size(), 3u);
  EXPECT_EQ(units[0].unit, "1/input unit");
  EXPECT_EQ(units[1].unit, "");
  EXPECT_EQ(units[2].unit, "1/L");
  std::vector<VertexField> props = {{"roughness_0.01", {0.5, 1.5}}};
  const std::vector<ReportField> f = report_fields(std::move(props));
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].unit, "1/L");
  EXPECT_DOUBLE_EQ(f[0].scale, 0.01);
  EXPECT_EQ(f[0].values, (std::vector<double>{0.5, 1.5}));
}

TEST(Report, PayloadRoundTripsWithinQuantization) {
  if (!report_viewer_available()) GTEST_SKIP() << "built without node/npm";
  const Scene s;
  const std::string page = s.page();
  const Decoded d(page);
  const auto [po, pl] = section_of(page, "positions");
  const auto [io, il] = section_of(page, "indices");
  const auto [fo, fl] = section_of(page, "data");
  const auto q = d.section<uint16_t>(po, pl);
  const auto zz = d.section<uint32_t>(io, il);
  const auto field = d.section<uint16_t>(fo, fl);
  const Eigen::Index n = s.mesh.V.rows();
  ASSERT_EQ(static_cast<Eigen::Index>(q.size()), 3 * n);
  ASSERT_EQ(static_cast<Eigen::Index>(field.size()), n);
  ASSERT_EQ(static_cast<Eigen::Index>(zz.size()), s.mesh.F.size());
  // Positions: the unit sphere's box is [-1, 1]^3, so a step is 2 / 65535; rounding is at
  // most half of it.
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(-1.0 + q[3 * i + k] * (2.0 / 65535), s.mesh.V(i, k), 1.0 / 65535 + 1e-12);
  // The corner stream is exact after undoing the zigzag deltas.
  int32_t previous = 0;
  for (size_t c = 0; c < zz.size(); ++c) {
    const auto delta = static_cast<int32_t>((zz[c] >> 1) ^ (0u - (zz[c] & 1u)));
    previous = static_cast<int32_t>(static_cast<uint32_t>(previous) + static_cast<uint32_t>(delta));
    ASSERT_EQ(previous, s.mesh.F.data()[c]) << c;
  }
  // The field is quantized over its own [min, max] = [-1, 1].
  for (Eigen::Index i = 0; i < n; ++i)
    EXPECT_NEAR(-1.0 + field[i] * (2.0 / 65535), s.height[i], 1.0 / 65535 + 1e-12);
}

TEST(Report, StatisticsAreOfTheExactValues) {
  if (!report_viewer_available()) GTEST_SKIP() << "built without node/npm";
  Scene s;
  // A value that 16 bits cannot hold exactly: the statistics must still show it.
  s.height[3] = 0.123456789012;
  double mean = 0;
  for (double h : s.height) mean += h;
  mean /= static_cast<double>(s.height.size());
  const std::string page = s.page();
  EXPECT_NE(page.find("\"max\": 1,"), std::string::npos);
  char buf[40];
  std::snprintf(buf, sizeof buf, "\"mean\": %.9g", mean);
  EXPECT_NE(page.find(buf), std::string::npos) << buf;
}

TEST(Report, SameInputSameBytes) {
  if (!report_viewer_available()) GTEST_SKIP() << "built without node/npm";
  const Scene s;
  EXPECT_EQ(s.page(), s.page());
}

TEST(Report, NothingClosesTheScriptElements) {
  if (!report_viewer_available()) GTEST_SKIP() << "built without node/npm";
  Scene s;
  ReportOptions o;
  o.title = "</script><b>";
  const ReportMesh m{"</script>name",
                     &s.mesh,
                     {{"height", "</script>", std::nan(""), s.height}},
                     "{\"note\": \"</script>\"}"};
  const std::string page = report_html(std::span(&m, 1), o);
  // Four script elements: meta, data, viewer (and the title escaped as text).
  size_t closes = 0;
  for (size_t at = page.find("</script"); at != std::string::npos;
       at = page.find("</script", at + 1))
    ++closes;
  EXPECT_EQ(closes, 3u);
  EXPECT_NE(page.find("<title>&lt;/script&gt;&lt;b&gt;</title>"), std::string::npos);
}

TEST(Report, RefusesBadInput) {
  if (!report_viewer_available()) GTEST_SKIP() << "built without node/npm";
  Scene s;
  EXPECT_THROW(report_html({}), InvalidInput);
  std::vector<double> short_field(s.height.begin(), s.height.end() - 1);
  const ReportMesh wrong_size{"s", &s.mesh, {{"h", "", std::nan(""), short_field}}, ""};
  EXPECT_THROW(report_html(std::span(&wrong_size, 1)), InvalidInput);
  std::vector<double> with_nan = s.height;
  with_nan[5] = std::nan("");
  const ReportMesh nan_field{"s", &s.mesh, {{"h", "", std::nan(""), with_nan}}, ""};
  EXPECT_THROW(report_html(std::span(&nan_field, 1)), InvalidInput);
  const ReportMesh no_field{"s", &s.mesh, {}, ""};
  EXPECT_THROW(report_html(std::span(&no_field, 1)), InvalidInput);
  TriMesh bad = s.mesh;
  bad.V(2, 0) = INFINITY;
  const ReportMesh bad_mesh{"s", &bad, {{"h", "", std::nan(""), s.height}}, ""};
  EXPECT_THROW(report_html(std::span(&bad_mesh, 1)), InvalidInput);
}

// A map's eps travels in its PLY header (`comment scale NAME E`), so render and report
// caption a PLY with the eps it was computed at, not with an option of their own run.
TEST(ReportCli, MapsCarryTheirOwnScale) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "asperity_report_scale";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string off = (dir / "s.off").string(), one = (dir / "one.ply").string(),
                    two = (dir / "two.ply").string();
  write_mesh(off, shapes::geodesic_sphere(2));
  ASSERT_EQ(run_cli("roughness " + off + " -o " + one + " --scale 0.03 --all-fields --quiet").code,
            0);
  ASSERT_EQ(run_cli("roughness " + off + " -o " + two + " --scale 0.02,0.05 --quiet").code, 0);
  auto scales = [](const std::string& ply) {
    std::vector<std::pair<std::string, double>> out;
    for (const ReportField& f : report_fields(read_mesh_with_fields(ply).fields))
      out.emplace_back(f.name, f.scale);
    return out;
  };
  for (const auto& [name, scale] : scales(one)) EXPECT_EQ(scale, 0.03) << name;
  EXPECT_EQ(scales(one).size(), 5u);  // roughness, kmax, kav, kmax_smoothed, kav_smoothed
  const MeshWithFields in = read_mesh_with_fields(two);
  for (const VertexField& f : in.fields) {
    if (f.name == "roughness_0.02" || f.name == "quality") {
      EXPECT_EQ(f.scale, 0.02) << f.name;
    } else if (f.name == "roughness_0.05") {
      EXPECT_EQ(f.scale, 0.05);
    } else if (f.name == "red") {
      EXPECT_TRUE(std::isnan(f.scale));
    }
  }
  // A comment that is not a positive number is only a comment.
  const std::string hand = (dir / "hand.ply").string();
  std::ofstream(hand) << "ply\nformat ascii 1.0\ncomment scale roughness -1\n"
                         "comment scale kmax abc\nelement vertex 3\nproperty float x\n"
                         "property float y\nproperty float z\nproperty float roughness\n"
                         "property float kmax\nelement face 1\nproperty list uchar int "
                         "vertex_indices\nend_header\n0 0 0 1 1\n1 0 0 1 1\n0 1 0 1 1\n3 0 1 2\n";
  for (const VertexField& f : read_mesh_with_fields(hand).fields)
    EXPECT_TRUE(std::isnan(f.scale)) << f.name;
  fs::remove_all(dir);
}

TEST(ReportCli, WritesOnePageOrNothing) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "asperity_report_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string off = (dir / "bad.off").string();
  std::ofstream(off) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n";  // truncated vertex
  const std::string out = (dir / "r.html").string();
  EXPECT_EQ(run_cli("report " + off + " -o " + out).code, 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run_cli("report " + off + " -o " + (dir / "r.png").string()).code, 2);
  if (!report_viewer_available()) return;
  const std::string good = (dir / "sphere.off").string();
  {
    const TriMesh m = shapes::geodesic_sphere(4);
    std::ofstream f(good);
    f << "OFF\n" << m.V.rows() << " " << m.F.rows() << " 0\n";
    for (Eigen::Index i = 0; i < m.V.rows(); ++i)
      f << m.V(i, 0) << " " << m.V(i, 1) << " " << m.V(i, 2) << "\n";
    for (Eigen::Index i = 0; i < m.F.rows(); ++i)
      f << "3 " << m.F(i, 0) << " " << m.F(i, 1) << " " << m.F(i, 2) << "\n";
  }
  const auto r = run_cli("report " + good + " -o " + out + " --scale 0.05,0.1 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string page = test_support::slurp(out);
  EXPECT_NE(page.find("\"name\": \"roughness_0.05\""), std::string::npos);
  EXPECT_NE(page.find("\"name\": \"roughness_0.1\""), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace asperity
