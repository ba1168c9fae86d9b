// Tests of the mesh readers and writers (src/io/).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/core/threads.h"
#include "asperity/io/mesh_io.h"
#include "asperity/io/output_files.h"
#include "io/io_detail.h"

namespace asperity {
namespace {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------------------ helpers

/// A fresh directory removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ =
        fs::temp_directory_path() / ("asperity_io_" + std::to_string(::getpid()) + "_" +
                                     std::to_string(counter++) + "_" + (info ? info->name() : "x"));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }
  /// Names of the entries, to check that no temporary file is left behind.
  std::set<std::string> entries() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(path_))
      names.insert(entry.path().filename().string());
    return names;
  }

 private:
  fs::path path_;
};

std::string data_file(const std::string& name) {
  return std::string(ASPERITY_TEST_DATA) + "/" + name;
}

void write_bytes(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

/// An octahedron subdivided once and projected onto an ellipsoid, shifted and rotated so that
/// no coordinate is a short decimal: 18 vertices, 32 faces, closed.
TriMesh ellipsoid_mesh() {
  TriMesh m;
  m.V.resize(6, 3);
  m.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  std::map<std::pair<int, int>, int> midpoint;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 6; ++i) points.emplace_back(m.V.row(i));
  auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = midpoint.find(key);
    if (it != midpoint.end()) return it->second;
    points.push_back(((points[a] + points[b]) / 2).normalized());
    return midpoint[key] = static_cast<int>(points.size()) - 1;
  };
  std::vector<std::array<int, 3>> faces;
  for (int f = 0; f < 8; ++f) {
    const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    faces.push_back({a, ab, ca});
    faces.push_back({ab, b, bc});
    faces.push_back({ca, bc, c});
    faces.push_back({ab, bc, ca});
  }
  TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  const double angle = 0.3;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i];
    const double x = 1.7 * p.x(), y = 0.9 * p.y(), z = 1.3 * p.z();
    out.V.row(static_cast<Eigen::Index>(i)) << std::cos(angle) * x - std::sin(angle) * y + 0.1,
        std::sin(angle) * x + std::cos(angle) * y - 2.0 / 3.0, z + 1e-7;
  }
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    out.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  return out;
}

Positions float_rounded(const Positions& v) {
  return v.cast<float>().cast<double>();
}

/// Bytes of a binary PLY body in either byte order.
class ByteWriter {
 public:
  explicit ByteWriter(bool big_endian) : big_(big_endian) {}
  template <class T>
  ByteWriter& put(T value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (big_ == detail::kHostLittleEndian) std::reverse(bytes, bytes + sizeof(T));
    out_.append(reinterpret_cast<const char*>(bytes), sizeof(T));
    return *this;
  }
  const std::string& str() const { return out_; }

 private:
  bool big_;
  std::string out_;
};

// --------------------------------------------------------------------------------- round trips

class IoRoundTrip : public ::testing::Test {
 protected:
  TempDir dir_;
  TriMesh mesh_ = ellipsoid_mesh();
};

TEST_F(IoRoundTrip, OffIsExact) {
  const std::string path = dir_.file("m.off");
  write_mesh(path, mesh_);
  const TriMesh back = read_mesh(path);
  EXPECT_EQ(back.V, mesh_.V);
  EXPECT_EQ(back.F, mesh_.F);
}

TEST_F(IoRoundTrip, ObjIsExact) {
  const std::string path = dir_.file("m.obj");
  write_mesh(path, mesh_);
  const TriMesh back = read_mesh(path);
  EXPECT_EQ(back.V, mesh_.V);
  EXPECT_EQ(back.F, mesh_.F);
}

TEST_F(IoRoundTrip, AsciiPlyIsExact) {
  const std::string path = dir_.file("m.ply");
  write_mesh(path, mesh_, /*ascii_ply=*/true);
  EXPECT_NE(read_bytes(path).find("property double x\n"), std::string::npos);
  const TriMesh back = read_mesh(path);
  EXPECT_EQ(back.V, mesh_.V);
  EXPECT_EQ(back.F, mesh_.F);
}

// Binary PLY positions keep the input's precision: double for a double mesh (computed, or
// read from text), float only for a float source whose values are all still floats.
TEST_F(IoRoundTrip, BinaryPlyKeepsInputPrecision) {
  const std::string path = dir_.file("m.ply");
  write_mesh(path, mesh_);
  const std::string bytes = read_bytes(path);
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\ncomment written by asperity\n", 0),
            0u);
  EXPECT_NE(bytes.find("property double x\nproperty double y\nproperty double z\n"),
            std::string::npos);
  const TriMesh back = read_mesh(path);
  EXPECT_EQ(back.V, mesh_.V);
  EXPECT_EQ(back.F, mesh_.F);
  EXPECT_EQ(back.precision, PositionPrecision::Double);

  TriMesh floats = mesh_;
  floats.V = float_rounded(mesh_.V);
  floats.precision = PositionPrecision::Float;
  write_mesh(path, floats);
  EXPECT_NE(read_bytes(path).find("property float x\n"), std::string::npos);
  const TriMesh back_float = read_mesh(path);
  EXPECT_EQ(back_float.V, floats.V);
  EXPECT_EQ(back_float.precision, PositionPrecision::Float);
  // A Float tag on values that are not floats (a mesh moved by an algorithm) still gives double.
  floats.V(3, 1) += 1e-12;
  write_mesh(path, floats);
  EXPECT_EQ(read_mesh(path).V, floats.V);
}

TEST_F(IoRoundTrip, StlRestoresSharedVertices) {
  const std::string path = dir_.file("m.stl");
  write_mesh(path, mesh_);
  EXPECT_EQ(fs::file_size(path), 84u + 50u * static_cast<uint64_t>(mesh_.F.rows()));
  const TriMesh back = read_mesh(path);
  ASSERT_EQ(back.F.rows(), mesh_.F.rows());
  // Every vertex is used and all positions differ, so merging must restore all of them.
  EXPECT_EQ(back.V.rows(), mesh_.V.rows());
  const Positions expected = float_rounded(mesh_.V);
  for (Eigen::Index f = 0; f < mesh_.F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(back.V.row(back.F(f, c)), expected.row(mesh_.F(f, c))) << "face " << f;
  // Numbering follows first appearance: the first face's corners are 0, 1, 2.
  EXPECT_EQ(back.F.row(0), Eigen::RowVector3i(0, 1, 2));
}

// Readers keep inf and nan for require_valid to refuse; writers refuse them (a computed value
// that is not finite is never written).
TEST_F(IoRoundTrip, NonFiniteCoordinatesReadKeptWriteRefused) {
  write_bytes(dir_.file("n.off"), "OFF\n4 1 0\ninf 0 0\n0 -inf 0\n0 0 nan\n1 2 3\n3 0 1 2\n");
  write_bytes(dir_.file("n.obj"), "v inf 0 0\nv 0 -inf 0\nv 0 0 nan\nv 1 2 3\nf 1 2 3\n");
  for (const char* name : {"n.off", "n.obj"}) {
    const TriMesh back = read_mesh(dir_.file(name));
    EXPECT_EQ(back.V(0, 0), std::numeric_limits<double>::infinity()) << name;
    EXPECT_EQ(back.V(1, 1), -std::numeric_limits<double>::infinity()) << name;
    EXPECT_TRUE(std::isnan(back.V(2, 2))) << name;
    EXPECT_EQ(back.V(3, 0), 1.0) << name;
  }
  mesh_.V(2, 2) = std::numeric_limits<double>::quiet_NaN();
  const auto before = dir_.entries();
  for (const char* name : {"w.off", "w.obj", "w.ply", "w.stl"}) {
    try {
      write_mesh(dir_.file(name), mesh_);
      ADD_FAILURE() << name << ": written";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("vertex 2"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(write_ply(dir_.file("w.ply"), mesh_, {}), InvalidInput);
  EXPECT_EQ(dir_.entries(), before);
}

TEST_F(IoRoundTrip, WritePlyFieldsAndColours) {
  const auto n = static_cast<size_t>(mesh_.V.rows());
  std::vector<double> roughness(n), curvature(n);
  std::vector<Rgb> colors(n);
  for (size_t i = 0; i < n; ++i) {
    roughness[i] = 0.001 * static_cast<double>(i);
    curvature[i] = -1.5 * static_cast<double>(i);
    colors[i] = {static_cast<uint8_t>(i), static_cast<uint8_t>(255 - i), 7};
  }
  const ScalarField fields[] = {{"roughness", roughness}, {"curvature", curvature}};
  const std::string path = dir_.file("fields.ply");
  write_ply(path, mesh_, fields, colors);

  const TriMesh back = read_mesh(path);
  EXPECT_EQ(back.V, mesh_.V);
  EXPECT_EQ(back.F, mesh_.F);

  const std::string bytes = read_bytes(path);
  const std::string expected_header =
      "ply\nformat binary_little_endian 1.0\ncomment written by asperity\nelement vertex 18\n"
      "property double x\nproperty double y\nproperty double z\nproperty float scalar_roughness\n"
      "property float scalar_curvature\nproperty uint8 red\nproperty uint8 green\nproperty uint8 "
      "blue\n"
      "element face 32\nproperty list uchar int vertex_indices\nend_header\n";
  ASSERT_EQ(bytes.substr(0, expected_header.size()), expected_header);
  // Record of vertex 5: 3 doubles, 2 floats, then 3 bytes.
  const char* record = bytes.data() + expected_header.size() + 5 * (3 * 8 + 2 * 4 + 3);
  float value;
  std::memcpy(&value, record + 24, 4);
  EXPECT_EQ(value, static_cast<float>(roughness[5]));
  std::memcpy(&value, record + 28, 4);
  EXPECT_EQ(value, static_cast<float>(curvature[5]));
  EXPECT_EQ(static_cast<uint8_t>(record[32]), 5);
  EXPECT_EQ(static_cast<uint8_t>(record[33]), 250);
  EXPECT_EQ(static_cast<uint8_t>(record[34]), 7);
  EXPECT_EQ(bytes.size(), expected_header.size() + n * 35 + 32 * 13);
}

// "Nothing lost" for the geometry: a text coordinate beyond the float range (1e150) and a
// georeferenced one (1e6 m with millimetres) come back exactly from the PLY output; float
// sources (binary STL, float PLY) stay float.
TEST(IoPrecision, OutputPositionsInTheInputPrecision) {
  TempDir dir;
  write_bytes(dir.file("big.obj"),
              "v 3.67 1e150 -1.45\nv 1000000.001 2 3\nv 0 0 1234567.891\nf 1 2 3\n");
  write_bytes(dir.file("big.off"),
              "OFF\n3 1 0\n3.67 1e150 -1.45\n1000000.001 2 3\n0 0 1.5\n3 0 1 2\n");
  for (const char* name : {"big.obj", "big.off"}) {
    const TriMesh in = read_mesh(dir.file(name));
    EXPECT_EQ(in.precision, PositionPrecision::Double) << name;
    const std::vector<double> values(3, 0.5);
    const ScalarField fields[] = {{"roughness", values}};
    write_ply(dir.file("out.ply"), in, fields);
    const TriMesh back = read_mesh(dir.file("out.ply"));
    EXPECT_EQ(back.V, in.V) << name;
    EXPECT_TRUE(back.V.allFinite()) << name;
    EXPECT_EQ(back.V(1, 0), 1000000.001) << name;
  }
  // ASCII PLY is text: double. Binary PLY with double coordinates: double.
  write_bytes(dir.file("a.ply"),
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
              "end_header\n1000000.001 0 0\n0 1 0\n0 0 1\n3 0 1 2\n");
  EXPECT_EQ(read_mesh(dir.file("a.ply")).precision, PositionPrecision::Double);
  ByteWriter body(false);
  for (const double x : {1000000.001, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}) body.put(x);
  body.put(uint8_t{3}).put(int32_t{0}).put(int32_t{1}).put(int32_t{2});
  write_bytes(dir.file("d.ply"),
              "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
              "property double y\nproperty double z\nelement face 1\n"
              "property list uchar int vertex_indices\nend_header\n" +
                  body.str());
  const TriMesh d = read_mesh(dir.file("d.ply"));
  EXPECT_EQ(d.precision, PositionPrecision::Double);
  write_mesh(dir.file("d2.ply"), d);
  EXPECT_EQ(read_mesh(dir.file("d2.ply")).V(0, 0), 1000000.001);
  // Float sources write float positions, bit for bit the same values.
  TriMesh tri;
  tri.V.resize(3, 3);
  tri.V << 0.1, 0.2, 0.3, 1.7, 0, 0, 0, 2.9, 0;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  write_mesh(dir.file("t.stl"), tri);
  const TriMesh stl = read_mesh(dir.file("t.stl"));
  EXPECT_EQ(stl.precision, PositionPrecision::Float);
  write_mesh(dir.file("t.ply"), stl);
  EXPECT_NE(read_bytes(dir.file("t.ply")).find("property float x\n"), std::string::npos);
  const TriMesh from_ply = read_mesh(dir.file("t.ply"));
  EXPECT_EQ(from_ply.V, stl.V);
  EXPECT_EQ(from_ply.precision, PositionPrecision::Float);
}

// Fields: non-finite values are refused (nothing written); finite values beyond the float
// range are stored as double properties rather than turned into inf.
TEST(IoPrecision, FieldsNeverWriteNonFinite) {
  TempDir dir;
  TriMesh tri;
  tri.V.resize(3, 3);
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  const std::vector<double> bad = {0, std::numeric_limits<double>::quiet_NaN(), 1};
  const ScalarField bad_fields[] = {{"kmax", bad}};
  EXPECT_THROW(write_ply(dir.file("f.ply"), tri, bad_fields), InvalidInput);
  EXPECT_THROW(write_csv(dir.file("f.csv"), bad_fields), InvalidInput);
  EXPECT_TRUE(dir.entries().empty());
  const std::vector<double> huge = {1e300, -2e250, 3};
  const ScalarField huge_fields[] = {{"kmax", huge}};
  write_ply(dir.file("h.ply"), tri, huge_fields);
  EXPECT_NE(read_bytes(dir.file("h.ply")).find("property double scalar_kmax\n"), std::string::npos);
  const MeshWithFields back = read_mesh_with_fields(dir.file("h.ply"));
  ASSERT_EQ(back.fields.size(), 1u);
  EXPECT_EQ(back.fields[0].values, huge);
}

// A field's unit is a header comment that other readers skip and read_mesh_with_fields
// reads back; a unit that would break the header is refused.
TEST_F(IoRoundTrip, FieldUnitsAreHeaderComments) {
  std::vector<double> values(static_cast<size_t>(mesh_.V.rows()), 0.25);
  const ScalarField fields[] = {
      {"roughness", values, "1/L"}, {"region", values}, {"speed", values, "mm per s"}};
  write_ply(dir_.file("u.ply"), mesh_, fields);
  const std::string bytes = read_bytes(dir_.file("u.ply"));
  EXPECT_NE(bytes.find("\ncomment unit roughness 1/L\ncomment unit speed mm per s\nelement"),
            std::string::npos);
  const MeshWithFields back = read_mesh_with_fields(dir_.file("u.ply"));
  ASSERT_EQ(back.fields.size(), 3u);
  EXPECT_EQ(back.fields[0].unit, "1/L");
  EXPECT_EQ(back.fields[1].unit, "");
  EXPECT_EQ(back.fields[2].unit, "mm per s");
  EXPECT_EQ(back.fields[2].values, values);
  EXPECT_EQ(read_mesh(dir_.file("u.ply")).V, mesh_.V);
  for (const char* bad : {"1/L\nelement vertex 1", " 1/L", "\xc2\xb5m"}) {
    const ScalarField one[] = {{"r", values, bad}};
    EXPECT_THROW(write_ply(dir_.file("bad.ply"), mesh_, one), InvalidInput) << bad;
  }
}

TEST_F(IoRoundTrip, WritersRefuseBadInput) {
  std::vector<double> short_values(3, 1.0);
  const ScalarField bad_size[] = {{"r", short_values}};
  EXPECT_THROW(write_ply(dir_.file("a.ply"), mesh_, bad_size), InvalidInput);
  std::vector<double> values(static_cast<size_t>(mesh_.V.rows()), 1.0);
  const ScalarField bad_name[] = {{"two words", values}};
  EXPECT_THROW(write_ply(dir_.file("a.ply"), mesh_, bad_name), InvalidInput);
  const ScalarField reserved[] = {{"x", values}};
  EXPECT_THROW(write_ply(dir_.file("a.ply"), mesh_, reserved), InvalidInput);
  std::vector<Rgb> few_colors(2);
  EXPECT_THROW(write_ply(dir_.file("a.ply"), mesh_, {}, few_colors), InvalidInput);
  EXPECT_THROW(write_mesh(dir_.file("a.xyz"), mesh_), InvalidInput);
  TriMesh broken = mesh_;
  broken.F(3, 1) = static_cast<int32_t>(mesh_.V.rows());
  EXPECT_THROW(write_mesh(dir_.file("a.stl"), broken), InvalidInput);
  EXPECT_TRUE(dir_.entries().empty());
}

// ------------------------------------------------------------------------------ tiny test files

TEST(IoTinyFiles, ObjFaceFormsNegativeIndicesPolygons) {
  const TriMesh m = read_mesh(data_file("obj_forms.obj"));
  ASSERT_EQ(m.V.rows(), 6);
  EXPECT_EQ(m.V.row(3), Eigen::RowVector3d(0, 1, 0));            // w ignored
  EXPECT_EQ(m.V.row(4), Eigen::RowVector3d(0.5, 0.5, 1.25));     // colour ignored
  EXPECT_EQ(m.V.row(5), Eigen::RowVector3d(-2.5, 300, -0.125));  // TAB separated
  Triangles expected(10, 3);
  expected << 0, 1, 2,            // a/b
      0, 2, 3,                    // a//c
      0, 1, 4,                    // a/b/c
      0, 1, 4,                    // -5 -4 -1 with 5 vertices so far
      0, 1, 2, 0, 2, 3,           // quad, fan from the first corner
      1, 2, 3, 1, 3, 4, 1, 4, 0,  // TAB-separated pentagon
      5, 4, 3;                    // negative indices after a 6th vertex
  EXPECT_EQ(m.F, expected);
}

TEST(IoTinyFiles, ObjCrlfTabsContinuation) {
  const TriMesh m = read_mesh(data_file("crlf_continuation.obj"));
  ASSERT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.V.row(1), Eigen::RowVector3d(4, 5, 6));
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(7, 8, 9));
  Triangles expected(3, 3);
  expected << 0, 1, 2, 0, 2, 3, 3, 2, 1;
  EXPECT_EQ(m.F, expected);
}

TEST(IoTinyFiles, OffCommentsQuadAndFaceColours) {
  const TriMesh m = read_mesh(data_file("comments.off"));
  ASSERT_EQ(m.V.rows(), 5);
  EXPECT_EQ(m.V.row(1), Eigen::RowVector3d(1, 0, 0));
  EXPECT_EQ(m.V.row(4), Eigen::RowVector3d(0.5, 0.5, 1));
  Triangles expected(4, 3);
  expected << 0, 1, 2, 0, 2, 3, 0, 1, 4, 1, 2, 4;
  EXPECT_EQ(m.F, expected);
}

TEST(IoTinyFiles, OffCrlfCountsOnHeaderLine) {
  const TriMesh m = read_mesh(data_file("crlf_one_line.off"));
  ASSERT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(0, 2.25, 0));
  EXPECT_EQ(m.V.row(3), Eigen::RowVector3d(0, 0, 3));
  Triangles expected(2, 3);
  expected << 0, 1, 2, 0, 2, 3;
  EXPECT_EQ(m.F, expected);
}

TEST(IoTinyFiles, OffVariantsWithExtraVertexValues) {
  const TriMesh c = read_mesh(data_file("colors.off"));
  ASSERT_EQ(c.V.rows(), 3);
  EXPECT_EQ(c.V.row(0), Eigen::RowVector3d(0.25, 0, 0));
  EXPECT_EQ(c.V.row(2), Eigen::RowVector3d(0, 0, 0.75));
  EXPECT_EQ(c.F, Triangles(Eigen::RowVector3i(0, 1, 2)));

  const TriMesh n = read_mesh(data_file("normals.off"));
  ASSERT_EQ(n.V.rows(), 4);
  EXPECT_EQ(n.V.row(3), Eigen::RowVector3d(10, 11, 12));
  Triangles expected(2, 3);
  expected << 3, 2, 1, 3, 1, 0;
  EXPECT_EQ(n.F, expected);
}

TEST(IoTinyFiles, AsciiPlyExtraPropertiesAndElements) {
  const TriMesh m = read_mesh(data_file("extra_props.ply"));
  Positions expected_v(4, 3);
  expected_v << 0.5, 1.25, -2, 1.5, 0.25, 3, -1e-3, 2, 4.5, 7, 8, 9;
  EXPECT_EQ(m.V, expected_v);
  Triangles expected_f(3, 3);
  expected_f << 0, 1, 2, 3, 2, 1, 3, 1, 0;
  EXPECT_EQ(m.F, expected_f);
}

TEST(IoTinyFiles, AsciiPlyIntegerCoordinates) {
  const TriMesh m = read_mesh(data_file("int_coords.ply"));
  Positions expected(3, 3);
  expected << -7, 300, 255, 0, -2, 0, 12, 4, 1;
  EXPECT_EQ(m.V, expected);
  EXPECT_EQ(m.F, Triangles(Eigen::RowVector3i(2, 1, 0)));
}

TEST(IoTinyFiles, AsciiStlMergesCorners) {
  const TriMesh m = read_mesh(data_file("tetra_ascii.stl"));
  Positions expected_v(4, 3);
  expected_v << 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_EQ(m.V, expected_v);
  Triangles expected_f(4, 3);
  expected_f << 0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3;
  EXPECT_EQ(m.F, expected_f);
}

// ------------------------------------------------------------------------ generated binary PLY

/// A binary PLY with x, y, z of different types between extra properties of mixed types, an
/// `edge` element with a list between vertex and face, an extra face property and a trailing
/// element: everything but x y z and the index list must be skipped.
std::string mixed_binary_ply(bool big_endian, bool double_xyz) {
  const char* xt = double_xyz ? "double" : "float";
  const char* yt = double_xyz ? "double" : "short";
  const char* zt = double_xyz ? "double" : "int";
  std::string header =
      std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\ncomment generated\nelement vertex 4\nproperty uchar flags\n" + "property " + xt +
      " x\nproperty short s\nproperty " + yt + " y\nproperty double d\nproperty " + zt +
      " z\nproperty uint8 tail\nelement edge 2\nproperty int vertex1\n"
      "property list ushort float weights\nelement face 2\n"
      "property list uchar uint vertex_indices\nproperty int16 tag\n"
      "element material 1\nproperty list int char name\nend_header\n";
  ByteWriter w(big_endian);
  const double coords[4][3] = {{1.5, -2, 7}, {-0.25, 300, -40000}, {8, 0, 5}, {2, -1, 1}};
  for (int i = 0; i < 4; ++i) {
    w.put<uint8_t>(static_cast<uint8_t>(200 + i));
    if (double_xyz) {
      w.put<double>(coords[i][0]);
    } else {
      w.put<float>(static_cast<float>(coords[i][0]));
    }
    w.put<int16_t>(-1234);
    if (double_xyz) {
      w.put<double>(coords[i][1]);
    } else {
      w.put<int16_t>(static_cast<int16_t>(coords[i][1]));
    }
    w.put<double>(1e300);
    if (double_xyz) {
      w.put<double>(coords[i][2]);
    } else {
      w.put<int32_t>(static_cast<int32_t>(coords[i][2]));
    }
    w.put<uint8_t>(9);
  }
  w.put<int32_t>(0).put<uint16_t>(2).put<float>(0.5f).put<float>(0.25f);
  w.put<int32_t>(1).put<uint16_t>(0);
  w.put<uint8_t>(3).put<uint32_t>(0).put<uint32_t>(1).put<uint32_t>(2).put<int16_t>(-5);
  w.put<uint8_t>(4).put<uint32_t>(3).put<uint32_t>(2).put<uint32_t>(1).put<uint32_t>(0);
  w.put<int16_t>(6);
  w.put<int32_t>(3).put<char>('a').put<char>('b').put<char>('c');
  return header + w.str();
}

TEST(IoBinaryPly, MixedTypesBothByteOrders) {
  TempDir dir;
  for (const bool big : {false, true}) {
    for (const bool double_xyz : {false, true}) {
      const std::string path = dir.file("mixed.ply");
      write_bytes(path, mixed_binary_ply(big, double_xyz));
      const TriMesh m = read_mesh(path);
      Positions expected_v(4, 3);
      expected_v << 1.5, -2, 7, -0.25, 300, -40000, 8, 0, 5, 2, -1, 1;
      EXPECT_EQ(m.V, expected_v) << "big endian " << big << ", double " << double_xyz;
      Triangles expected_f(3, 3);
      expected_f << 0, 1, 2, 3, 2, 1, 3, 1, 0;
      EXPECT_EQ(m.F, expected_f) << "big endian " << big << ", double " << double_xyz;
    }
  }
}

TEST(IoBinaryPly, FaceIndexOutOfRange) {
  TempDir dir;
  std::string bytes = mixed_binary_ply(false, true);
  // The last index of the quad (0) becomes 4, one past the last vertex.
  const size_t quad_last = bytes.size() - (4 + 3) - 2 - 4;
  bytes[quad_last] = 4;
  write_bytes(dir.file("bad.ply"), bytes);
  try {
    read_mesh(dir.file("bad.ply"));
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

// The binary PLY reader's triangle path and the CSV writer run on the process's threads: the
// same mesh, bytes and first error on 1, 2, 3 and 7 threads. Expected values are the mesh the
// test wrote, the CSV's rows as the test prints them, and the first bad face it planted.
// The OFF records are parsed in pieces split at line starts: every split, on every thread
// count, gives the mesh written out below by hand, and the error a reader going line by
// line meets first, with its line number (counted here while the text is built).
TEST(IoThreads, OffInPiecesIsTheWholeFileParse) {
  const std::string text =
      "# header comment\r\nOFF\r\n\r\n# counts next\r\n6 3 0\r\n0 0 0\r\n"
      "# a comment between vertices\n1 0 0 # trailing comment\n\n\t0 1 0\t\n   \n"
      "0.5 0.5 1  0.1 0.2 0.3 1\n-1e0 +2 3.25\n#\n2 2 2\n"
      "4 0 1 2 3 255 0 0\n# c\n3 0 1 4\r\n\n5 0 1 2 3 5\nnot a record, ignored\n";
  Positions V(6, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5, 0.5, 1, -1, 2, 3.25, 2, 2, 2;
  Triangles F(6, 3);
  F << 0, 1, 2, 0, 2, 3, 0, 1, 4, 0, 1, 2, 0, 2, 3, 0, 3, 5;
  const std::string last_unterminated = "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 2 1 0";

  // 200 vertices and 100 faces with comments and blank lines among them; `bad_line` (1-based)
  // replaced by `bad`, or the text cut after `keep_lines` lines.
  const auto numbered = [](int bad_line, const std::string& bad, int keep_lines) {
    std::string out = "OFF\n200 100 0\n";
    int line = 2;
    auto add = [&](const std::string& l) {
      ++line;
      if (line <= keep_lines) out += line == bad_line ? bad + "\n" : l + "\n";
    };
    add("# " + std::string(2000, '-'));  // the size check of the counts passes when cut
    for (int v = 0; v < 200; ++v) {
      if (v % 7 == 3) add("# comment " + std::to_string(v));
      if (v % 11 == 5) add("");
      add(std::to_string(v) + " " + std::to_string(v % 13) + ".5 -" + std::to_string(v % 5));
    }
    for (int f = 0; f < 100; ++f) {
      if (f % 9 == 4) add("  # face comment");
      add("3 " + std::to_string(f) + " " + std::to_string(f + 1) + " " + std::to_string(f + 2));
    }
    return out;
  };
  // Lines of numbered(): the header is 2, a long comment line 3; 29 comments and 18 blank lines
  // among the 200 vertices (v % 7 == 3, v % 11 == 5), so vertex v is on line 4 + v + (comments and
  // blanks at or before v); faces follow, 11 comments among them (f % 9 == 4).
  const auto vertex_line = [](int v) {
    int line = 4;
    for (int u = 0; u <= v; ++u) line += (u % 7 == 3) + (u % 11 == 5) + (u < v);
    return line;
  };
  const int first_face_line = vertex_line(199) + 1;
  const int total_lines = first_face_line + 100 + 11 - 1;
  struct Bad {
    std::string text, message;
  };
  const std::vector<Bad> bad = {
      {numbered(vertex_line(150), "150 zero 0", 1 << 30),
       ":" + std::to_string(vertex_line(150)) + ": malformed number 'zero'"},
      {numbered(vertex_line(40), "1 2", 1 << 30),
       ":" + std::to_string(vertex_line(40)) + ": vertex needs 3 coordinates"},
      {numbered(first_face_line + 60, "3 1 2 200", 1 << 30),
       ":" + std::to_string(first_face_line + 60) +
           ": vertex index 200 out of range (200 vertices)"},
      {numbered(first_face_line + 3, "2 0 1", 1 << 30),
       ":" + std::to_string(first_face_line + 3) + ": face with 2 vertices (at least 3 needed)"},
      {numbered(0, "", vertex_line(120)),
       ":" + std::to_string(vertex_line(120)) + ": truncated (expected 200 vertices, got 121)"},
      {numbered(0, "", total_lines - 1),
       ":" + std::to_string(total_lines - 1) + ": truncated (expected 100 faces, got 99)"},
      {"OFF\n2 0\n0 0 0 # padding\n1 0", ":4: vertex needs 3 coordinates"},
  };
  // Two errors, a malformed vertex near the start and a bad last face: the first is reported.
  std::string two_errors = numbered(vertex_line(10), "1 2 x", 1 << 30);
  two_errors.replace(two_errors.rfind("3 99 100 101"), 12, "3 99 100 999");
  const std::string two_errors_message =
      ":" + std::to_string(vertex_line(10)) + ": malformed number 'x'";

  const int saved = thread_count();
  for (int threads : {1, 2, 3}) {
    set_thread_count(threads);
    for (int pieces : {0, 1, 2, 3, 5, 8, 64, 400, 1000}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + ", pieces " + std::to_string(pieces));
      const TriMesh m = detail::parse_off(text, "t.off", pieces);
      EXPECT_EQ(m.V, V);
      EXPECT_EQ(m.F, F);
      const TriMesh u = detail::parse_off(last_unterminated, "t.off", pieces);
      ASSERT_EQ(u.F.rows(), 1);
      EXPECT_EQ(u.F.row(0), Eigen::RowVector3i(2, 1, 0));
      const TriMesh good = detail::parse_off(numbered(0, "", 1 << 30), "t.off", pieces);
      ASSERT_EQ(good.V.rows(), 200);
      ASSERT_EQ(good.F.rows(), 100);
      EXPECT_EQ(good.V.row(137), Eigen::RowVector3d(137, 137 % 13 + 0.5, -(137 % 5)));
      EXPECT_EQ(good.F.row(99), Eigen::RowVector3i(99, 100, 101));
      for (const Bad& b : bad) {
        try {
          detail::parse_off(b.text, "t.off", pieces);
          ADD_FAILURE() << "no error, expected" << b.message;
        } catch (const FormatError& e) {
          EXPECT_EQ(e.what(), "t.off" + b.message);
        }
      }
      try {
        detail::parse_off(two_errors, "t.off", pieces);
        ADD_FAILURE() << "no error";
      } catch (const FormatError& e) {
        EXPECT_EQ(e.what(), "t.off" + two_errors_message);
      }
    }
  }
  set_thread_count(saved);
}

TEST(IoThreads, TrianglePlyAndCsvAreTheSameOnEveryThreadCount) {
  TempDir dir;
  TriMesh mesh;  // a strip of 30000 triangles (the threaded paths need more than 1024)
  const int n = 15001;
  mesh.V.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    mesh.V.row(2 * i) << i * 0.5, 0, std::sin(i * 0.1);
    mesh.V.row(2 * i + 1) << i * 0.5, 1, std::cos(i * 0.1);
  }
  mesh.F.resize(2 * (n - 1), 3);
  for (int i = 0; i + 1 < n; ++i) {
    mesh.F.row(2 * i) << 2 * i, 2 * i + 2, 2 * i + 1;
    mesh.F.row(2 * i + 1) << 2 * i + 1, 2 * i + 2, 2 * i + 3;
  }
  write_mesh(dir.file("strip.ply"), mesh);
  std::string bytes = read_bytes(dir.file("strip.ply"));
  const size_t faces_at = bytes.size() - 13 * static_cast<size_t>(mesh.F.rows());
  // Two out-of-range indices, the later one planted in a lower corner: the first in file
  // order (face 20000, corner 1) is the one reported.
  std::string bad = bytes;
  const auto plant = [&](size_t face, int corner, int32_t index) {
    std::memcpy(&bad[faces_at + 13 * face + 1 + 4 * static_cast<size_t>(corner)], &index, 4);
  };
  plant(25000, 0, -7);
  plant(20000, 1, 2 * n);
  write_bytes(dir.file("bad.ply"), bad);

  std::vector<double> a(static_cast<size_t>(2 * n)), b(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = std::sqrt(static_cast<double>(i)) / 7;
    b[i] = -1e-300 * static_cast<double>(i);
  }
  std::string csv = "vertex,a,b\n";
  for (size_t i = 0; i < a.size(); ++i) {
    char row[96];
    std::snprintf(row, sizeof row, "%zu,%.9g,%.9g\n", i, a[i], b[i]);
    csv += row;
  }
  const ScalarField columns[] = {{"a", a}, {"b", b}};
  for (const int threads : {1, 2, 3, 7}) {
    set_thread_count(threads);
    const TriMesh back = read_mesh(dir.file("strip.ply"));
    EXPECT_EQ(back.V, mesh.V) << threads << " threads";
    EXPECT_EQ(back.F, mesh.F) << threads << " threads";
    try {
      read_mesh(dir.file("bad.ply"));
      ADD_FAILURE() << "no error on " << threads << " threads";
    } catch (const FormatError& e) {
      EXPECT_EQ(
          std::string(e.what()),
          dir.file("bad.ply") + ": face 20000: vertex index 30002 out of range (30002 vertices)")
          << threads << " threads";
    }
    write_csv(dir.file("out.csv"), columns);
    EXPECT_EQ(read_bytes(dir.file("out.csv")), csv) << threads << " threads";
    set_thread_count(0);
  }
}

// A file of more than kParallelReadBytes is read in pieces on the threads: the same bytes on
// 1, 2, 3 and 7 threads, whatever its size modulo the pieces.
TEST(IoThreads, BigFilesReadInPiecesAreTheirBytes) {
  TempDir dir;
  std::mt19937_64 rng(5);
  for (const size_t size :
       {detail::FileData::kParallelReadBytes, detail::FileData::kParallelReadBytes * 2 + 12345}) {
    std::string bytes(size, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    write_bytes(dir.file("big.bin"), bytes);
    for (const int threads : {1, 2, 3, 7}) {
      set_thread_count(threads);
      EXPECT_TRUE(read_file(dir.file("big.bin")) == bytes) << size << " bytes, " << threads;
      set_thread_count(0);
    }
  }
}

// ------------------------------------------------------------------------------- truncation

TEST(IoTruncation, EveryPrefixOfBinaryPlyThrows) {
  TempDir dir;
  const TriMesh mesh = ellipsoid_mesh();
  std::vector<double> field(static_cast<size_t>(mesh.V.rows()), 0.5);
  std::vector<Rgb> colors(static_cast<size_t>(mesh.V.rows()), Rgb{1, 2, 3});
  const ScalarField fields[] = {{"f", field}};
  const std::string full_path = dir.file("full.ply");
  write_ply(full_path, mesh, fields, colors);
  std::vector<std::string> files = {read_bytes(full_path), mixed_binary_ply(true, false)};
  for (const std::string& full : files) {
    const std::string path = dir.file("prefix.ply");
    write_bytes(path, full);
    EXPECT_NO_THROW(read_mesh(path));
    for (size_t length = 0; length < full.size(); ++length) {
      write_bytes(path, std::string_view(full).substr(0, length));
      EXPECT_THROW(read_mesh(path), FormatError) << "prefix of " << length << " bytes";
    }
  }
}

TEST(IoTruncation, EveryPrefixOfBinaryStlThrows) {
  TempDir dir;
  const std::string path = dir.file("full.stl");
  write_mesh(path, ellipsoid_mesh());
  std::string plain = read_bytes(path);
  // The same file with a header that starts like ASCII STL, which is legal for binary STL.
  std::string solid = plain;
  std::memcpy(solid.data(), "solid binary", 12);
  for (const std::string& full : {plain, solid}) {
    write_bytes(path, full);
    const TriMesh whole = read_mesh(path);
    EXPECT_EQ(whole.F.rows(), 32);
    EXPECT_EQ(whole.V.rows(), 18);
    for (size_t length = 0; length < full.size(); ++length) {
      write_bytes(path, std::string_view(full).substr(0, length));
      EXPECT_THROW(read_mesh(path), FormatError) << "prefix of " << length << " bytes";
    }
  }
}

// -------------------------------------------------------------------------------- robustness

TEST(IoRobustness, RandomBytesAreFormatErrors) {
  TempDir dir;
  std::mt19937 rng(20240607);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const char* ext : {"ply", "obj", "off", "stl"}) {
    for (const size_t size : {64, 100, 256, 1000, 4096, 65536}) {
      for (int round = 0; round < 3; ++round) {
        std::string bytes(size, '\0');
        for (char& c : bytes) c = static_cast<char>(byte(rng));
        const std::string path = dir.file(std::string("random.") + ext);
        write_bytes(path, bytes);
        EXPECT_THROW(read_mesh(path), FormatError) << ext << " " << size << " " << round;
      }
    }
  }
  // Short garbage in the binary formats, and random data after a plausible start.
  for (size_t size = 1; size < 84; size += 7) {
    std::string bytes(size, '\0');
    for (char& c : bytes) c = static_cast<char>(byte(rng));
    for (const char* ext : {"ply", "off", "stl"}) {
      write_bytes(dir.file(std::string("short.") + ext), bytes);
      EXPECT_THROW(read_mesh(dir.file(std::string("short.") + ext)), FormatError) << size;
    }
  }
  for (const char* start : {"ply\nformat binary_little_endian 1.0\n", "OFF\n", "solid x\n"}) {
    std::string bytes = start;
    for (int i = 0; i < 2000; ++i) bytes += static_cast<char>(byte(rng));
    write_bytes(dir.file("start.mesh"), bytes);
    const std::string ext = bytes[0] == 'p' ? "ply" : bytes[0] == 'O' ? "off" : "stl";
    write_bytes(dir.file("start." + ext), bytes);
    EXPECT_THROW(read_mesh(dir.file("start." + ext)), FormatError) << start;
    EXPECT_THROW(read_mesh(dir.file("start.mesh")), FormatError) << start;
  }
}

TEST(IoRobustness, HugeDeclaredCountsFailFast) {
  TempDir dir;
  const auto start = std::chrono::steady_clock::now();
  const std::string cases[][2] = {
      {"huge.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n" +
           std::string(1000, '\1')},
      {"huge_faces.ply",
       "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 4000000000\nproperty list uchar int vertex_indices\n"
       "end_header\n" +
           std::string(100, '\0')},
      {"huge_ascii.ply",
       "ply\nformat ascii 1.0\nelement vertex 999999999\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n1 2 3\n"},
      {"huge_count_overflow.ply",
       "ply\nformat binary_little_endian 1.0\nelement junk 18446744073709551615\n"
       "property double a\nend_header\n"},
      {"huge.off", "OFF\n2000000000 2000000000 0\n0 0 0\n"},
      {"huge.obj", "v 0 0 0\nf 1 2 99999999999\n"},
      {"huge.stl",
       std::string(80, 'x') + std::string("\xff\xff\xff\xff", 4) + std::string(50, 'y')},
  };
  for (const auto& [name, content] : cases) {
    write_bytes(dir.file(name), content);
    try {
      read_mesh(dir.file(name));
      ADD_FAILURE() << name << ": no exception";
    } catch (const FormatError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(dir.file(name)), std::string::npos) << what;
      if (name.ends_with(".ply") || name.ends_with(".stl")) {
        EXPECT_NE(what.find("truncated"), std::string::npos) << what;
      }
    }
  }
  // OFF counts whose byte estimate passes 2^64 (nf * 8 wrapped to 0 before): refused up front
  // with the count and the file size, never an allocation.
  for (const std::string content :
       {"OFF\n3 2305843009213693952 0\n", "OFF\n0 9223372036854775807 0\n",
        "OFF\n9223372036854775807 1 0\n", "OFF\n3074457345618258603 0 0\n0 0 0\n"}) {
    write_bytes(dir.file("wrap.off"), content);
    try {
      read_mesh(dir.file("wrap.off"));
      ADD_FAILURE() << content << ": no exception";
    } catch (const FormatError& e) {
      const std::string what = e.what();
      const std::string counts = content.substr(4, content.find(' ', 4) - 4);
      EXPECT_NE(what.find(counts), std::string::npos) << what;
      EXPECT_NE(what.find("the file of " + std::to_string(content.size()) + " bytes"),
                std::string::npos)
          << what;
    } catch (const std::bad_alloc&) {
      ADD_FAILURE() << content << ": tried to allocate";
    }
  }
  // A property-less element with an absurd count has nothing to read and must not loop.
  write_bytes(dir.file("empty_element.ply"),
              "ply\nformat binary_little_endian 1.0\nelement nothing 18446744073709551615\n"
              "end_header\n");
  EXPECT_EQ(read_mesh(dir.file("empty_element.ply")).V.rows(), 0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

// ----------------------------------------------------------------------------------- errors

/// The FormatError message of reading `content` as `name`, "" when nothing was thrown.
std::string format_error_of(const TempDir& dir, const std::string& name,
                            const std::string& content) {
  write_bytes(dir.file(name), content);
  try {
    read_mesh(dir.file(name));
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(IoErrors, CannotOpen) {
  const std::string path = "/nonexistent_dir_asperity/mesh.ply";
  try {
    read_mesh(path);
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open '" + path + "': No such file or directory");
  }
  TempDir dir;
  EXPECT_THROW(read_mesh(dir.path().string()), IoError);  // a directory
  EXPECT_THROW(detect_format(dir.file("missing")), IoError);
}

TEST(IoErrors, ObjMessagesNameTheLine) {
  TempDir dir;
  const std::string p = dir.file("e.obj");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 0 0\nv 1 0 0\n\nf 1 2\n"),
            p + ":4: face with 2 vertices (at least 3 needed)");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 0 0\nf 0 1 1\n"),
            p + ":2: vertex index 0 (OBJ indices start at 1)");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 0 0\nv 0 0 1\nf -1 -2 -3\n"),
            p + ":3: relative vertex index -3 before the first vertex (2 vertices so far)");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 0 0\r\nv 1 2 3\r\nf 1 2 4\r\n# end\r\n"),
            p + ":3: vertex index 4 out of range (2 vertices)");
  EXPECT_EQ(format_error_of(dir, "e.obj", "# x\nv 0 0x1 0\n"), p + ":2: malformed number '0x1'");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 0\n"), p + ":1: vertex needs 3 coordinates");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 0 0\nf 1 2/x 3\n"),
            p + ":2: malformed vertex reference '2/x'");
  EXPECT_EQ(format_error_of(dir, "e.obj", "v 0 \\\n0 0\n\n!junk\n"),
            p + ":4: unexpected '!junk' (not an OBJ directive)");
  EXPECT_NE(format_error_of(dir, "e.obj", std::string("v 0 0 0\n\0\n", 10)).find(":2: binary data"),
            std::string::npos);
  // No face at all: the file is named (not require_valid's "empty mesh" later).
  EXPECT_EQ(format_error_of(dir, "e.obj", "# made by hand\no thing\nv 0 0 0\n"),
            p + ": no faces ('f' lines): not an OBJ mesh (1 vertices)");
  EXPECT_EQ(format_error_of(dir, "e.obj", "mtllib x.mtl\n"),
            p + ": no faces ('f' lines): not an OBJ mesh (0 vertices)");
  // Forward references are resolved at the end of the file.
  write_bytes(p, "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(read_mesh(p).F, Triangles(Eigen::RowVector3i(0, 1, 2)));
}

// A text mesh named .stl is said to be text, not a binary STL "truncated (expected 942681648
// triangles)" (the count its bytes 80-83 would give).
TEST(IoErrors, TextNamedStlIsNotABinaryStl) {
  TempDir dir;
  std::string obj = "# an OBJ file that was named .stl by mistake, long enough for a header\n";
  for (int i = 0; i < 20; ++i) obj += "v " + std::to_string(i) + " 0.5 1.25\n";
  obj += "f 1 2 3\n";
  const std::string message = format_error_of(dir, "mesh.stl", obj);
  EXPECT_EQ(message.rfind(dir.file("mesh.stl") + ": not an STL file: text", 0), 0u) << message;
  EXPECT_EQ(message.find("truncated"), std::string::npos) << message;
  // A real binary STL cut short still says truncated.
  const std::string cut =
      std::string(80, 'h') + std::string("\x05\0\0\0", 4) + std::string(60, '\0');
  EXPECT_NE(format_error_of(dir, "cut.stl", cut).find("truncated (expected 5 triangles, got 1)"),
            std::string::npos);
}

TEST(IoErrors, OffMessages) {
  TempDir dir;
  const std::string p = dir.file("e.off");
  EXPECT_EQ(format_error_of(dir, "e.off", "OFF BINARY\n"), p + ":1: binary OFF is not supported");
  EXPECT_EQ(format_error_of(dir, "e.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
            p + ":6: vertex index 3 out of range (3 vertices)");
  EXPECT_EQ(format_error_of(dir, "e.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"),
            p + ":4: malformed number 'zero'");
  EXPECT_EQ(format_error_of(dir, "e.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n"),
            p + ":6: face declares 4 vertices but lists 3");
  EXPECT_EQ(
      format_error_of(dir, "e.off", "OFF\n3 2 0\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n3 0 1 2\n"),
      p + ":6: truncated (expected 2 faces, got 1)");
  EXPECT_EQ(format_error_of(dir, "e.off", "OFF\n3 2 0\n0 0 0\n"),
            p + ":2: truncated (header declares 3 vertices and 2 faces, only 6 bytes follow; "
                "the file of 16 bytes cannot hold them)");
  EXPECT_EQ(format_error_of(dir, "e.off", "PLY\n"), p + ":1: not an OFF file (first word 'PLY')");
  EXPECT_EQ(format_error_of(dir, "e.off", "4OFF\n1 0 0\n0 0 0 1\n"),
            p + ":1: '4OFF' (other than 3-D vertices) is not supported");
}

TEST(IoErrors, PlyMessages) {
  TempDir dir;
  const std::string p = dir.file("e.ply");
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  EXPECT_EQ(format_error_of(dir, "e.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
            p + ":13: vertex index 3 out of range (3 vertices)");
  EXPECT_EQ(format_error_of(dir, "e.ply", head + "0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n"),
            p + ":11: more values than the header declares for vertex 1 ('7')");
  EXPECT_EQ(format_error_of(dir, "e.ply", head + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),
            p + ":11: vertex 1: missing value for 'z'");
  EXPECT_EQ(format_error_of(dir, "e.ply", head + "0 0 0\n1 0 0\n"),
            p + ":11: truncated (expected 3 vertices, got 2)");
  EXPECT_EQ(format_error_of(dir, "e.ply", head + "0 0 0\n1 0 0\n0 1 0\n"),
            p + ":12: truncated (expected 1 faces, got 0)");
  EXPECT_EQ(format_error_of(dir, "e.ply",
                            "ply\nformat ascii 1.0\nelement vertex 2\n"
                            "property float x\nend_header\n1\n"),
            p + ":3: vertex element has no 'y' property");
  const std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_EQ(format_error_of(dir, "e.ply", bin + std::string(30, '\0')),
            p + ": truncated (expected 3 vertices, got 2)");
  EXPECT_EQ(format_error_of(dir, "e.ply", "ply\nformat binary_little_endian 1.0\nelement vertex\n"),
            p + ":3: malformed 'element' line");
  EXPECT_EQ(format_error_of(dir, "e.ply", "ply\nformat ascii 1.0\n"),
            p + ": truncated header (no 'end_header' line)");
  EXPECT_EQ(format_error_of(dir, "e.ply",
                            "ply\nformat ascii 1.0\nelement vertex 1\n"
                            "property quad x\nend_header\n"),
            p + ":4: unknown property type 'quad'");
}

TEST(IoErrors, StlMessages) {
  TempDir dir;
  const std::string p = dir.file("e.stl");
  EXPECT_EQ(format_error_of(dir, "e.stl",
                            "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                            "vertex 1 0 0\nendloop\nendfacet\nendsolid s\n"),
            p + ":7: facet with 2 vertices (at least 3 needed)");
  EXPECT_EQ(format_error_of(dir, "e.stl",
                            "solid s\nfacet normal 0 0 1\nouter loop\n"
                            "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"),
            p + ":7: expected 'endfacet', found ''");
  EXPECT_EQ(format_error_of(dir, "e.stl",
                            "solid s\nfacet normal 0 0 1\nouter loop\n"
                            "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                            "endfacet\n"),
            p + ":8: truncated (no 'endsolid')");
  EXPECT_EQ(format_error_of(dir, "e.stl", "hello"),
            p + ": not an STL file (too short for binary STL: 5 bytes, no 'solid')");
}

// ------------------------------------------------------------------------- detection, parsing

TEST(IoDetect, ByExtensionThenContent) {
  TempDir dir;
  EXPECT_EQ(detect_format("x/never/read.PLY"), MeshFormat::Ply);
  EXPECT_EQ(detect_format("mesh.Off"), MeshFormat::Off);
  EXPECT_EQ(detect_format("a.obj"), MeshFormat::Obj);
  EXPECT_EQ(detect_format("a.STL"), MeshFormat::Stl);
  const std::pair<std::string, MeshFormat> contents[] = {
      {"ply\r\nformat ascii 1.0\r\n", MeshFormat::Ply},
      {"# comment\nCOFF\n", MeshFormat::Off},
      {"OFF 1 0 0\n", MeshFormat::Off},
      {"solid cube\n", MeshFormat::Stl},
      {std::string(80, ' ') + std::string("\x01\0\0\0", 4) + std::string(50, 'x'), MeshFormat::Stl},
      {"# OBJ\nmtllib a.mtl\n", MeshFormat::Obj},
      {"\xEF\xBB\xBFv 1 2 3\n", MeshFormat::Obj},
  };
  for (const auto& [content, format] : contents) {
    write_bytes(dir.file("noext"), content);
    EXPECT_EQ(detect_format(dir.file("noext")), format) << content;
  }
  write_bytes(dir.file("noext"), "hello world\n");
  EXPECT_THROW(detect_format(dir.file("noext")), FormatError);
  EXPECT_THROW(read_mesh(dir.file("noext")), FormatError);
  // read_mesh uses the content when the extension says nothing.
  write_bytes(dir.file("tri.mesh"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_mesh(dir.file("tri.mesh")).F.rows(), 1);
}

TEST(IoDetail, NumberParsing) {
  auto parse = [](const char* text) {
    double value = -12345;
    const char* end = text + std::strlen(text);
    EXPECT_EQ(detail::parse_double(text, end, value), end) << text;
    return value;
  };
  EXPECT_EQ(parse("+inf"), std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse("-Inf"), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(parse("-nan")));
  EXPECT_EQ(parse("+2.5e3"), 2500.0);
  EXPECT_EQ(parse("1e400"), std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse("-1000e99999"), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse("1e-400"), 0.0);
  EXPECT_EQ(parse("0.000000000000000000001e-390"), 0.0);
  EXPECT_EQ(parse("1e-310"), 1e-310);  // subnormal, in range
  EXPECT_EQ(parse("0.1"), 0.1);
  double value;
  const char* bad = "+-1";
  EXPECT_EQ(detail::parse_double(bad, bad + 3, value), nullptr);
  int64_t i;
  const char* big = "99999999999999999999";
  EXPECT_EQ(detail::parse_int(big, big + 20, i), nullptr);
}

TEST(IoDetail, CornerMergerFirstAppearanceOrder) {
  detail::CornerMerger merger(1);
  EXPECT_EQ(merger.insert(1, 2, 3), 0);
  EXPECT_EQ(merger.insert(0.0, 1, 1), 1);
  EXPECT_EQ(merger.insert(-0.0, 1, 1), 1);  // equal by value
  EXPECT_EQ(merger.insert(1, 2, 3), 0);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(merger.insert(i, 0.5, -i), i + 2);  // with rehashing
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(merger.insert(i, 0.5, -i), i + 2);
  EXPECT_EQ(merger.vertex_count(), 1002);
}

// ---------------------------------------------------------------------------- atomic writing

TEST(IoAtomic, MissingDirectoryLeavesNothing) {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/m.ply");
  try {
    write_mesh(path, ellipsoid_mesh());
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + path + "'"), std::string::npos);
  }
  EXPECT_TRUE(dir.entries().empty());
  EXPECT_THROW(write_text_file(dir.file("no/x.json"), "{}"), IoError);
}

TEST(IoAtomic, FailedWriteKeepsExistingFile) {
  TempDir dir;
  const std::string path = dir.file("keep.ply");
  write_bytes(path, "old content");
  const TriMesh mesh = ellipsoid_mesh();
  std::vector<double> wrong(5, 0.0);
  const ScalarField fields[] = {{"r", wrong}};
  EXPECT_THROW(write_ply(path, mesh, fields), InvalidInput);
  EXPECT_EQ(read_bytes(path), "old content");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"keep.ply"});

  // An AtomicFile dropped before commit() (as when a writer throws midway) removes its
  // temporary and never touches the target.
  {
    detail::AtomicFile out(path);
    out.write("partial");
    EXPECT_TRUE(fs::exists(out.temp_path()));
    EXPECT_EQ(fs::path(out.temp_path()).parent_path(), dir.path());
  }
  EXPECT_EQ(read_bytes(path), "old content");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"keep.ply"});

  // A rename that fails (the target turned into a directory) leaves no temporary either.
  const std::string late = dir.file("late.txt");
  {
    detail::AtomicFile out(late);
    out.write("data");
    fs::create_directory(late);
    fs::create_directory(late + "/child");  // a non-empty directory cannot be replaced
    EXPECT_THROW(out.commit(), IoError);
  }
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"keep.ply", "late.txt"}));
}

TEST(IoAtomic, SuccessReplacesAndLeavesNoTemporary) {
  TempDir dir;
  const std::string path = dir.file("m.off");
  write_bytes(path, "old");
  ::chmod(path.c_str(), 0640);
  write_mesh(path, ellipsoid_mesh());
  EXPECT_EQ(read_mesh(path).V.rows(), 18);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);  // a replaced file keeps its mode
  for (const char* name : {"m.obj", "m.ply", "m.stl", "r.json", "v.csv"}) {
    if (std::string(name) == "r.json") {
      write_text_file(dir.file(name), "{\"a\": 1}\n");
      EXPECT_EQ(read_bytes(dir.file(name)), "{\"a\": 1}\n");
    } else if (std::string(name) == "v.csv") {
      write_csv(dir.file(name), {});
    } else {
      write_mesh(dir.file(name), ellipsoid_mesh());
    }
  }
  EXPECT_EQ(dir.entries(),
            (std::set<std::string>{"m.off", "m.obj", "m.ply", "m.stl", "r.json", "v.csv"}));
  const mode_t old_mask = ::umask(022);
  write_text_file(dir.file("new.txt"), "x");
  ::umask(old_mask);
  ASSERT_EQ(::stat(dir.file("new.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);  // not mkstemp's 0600
}

TEST(IoAtomic, DirectoryAsOutputPath) {
  TempDir dir;
  fs::create_directory(dir.file("out.ply"));
  EXPECT_THROW(write_mesh(dir.file("out.ply"), ellipsoid_mesh()), IoError);
  EXPECT_THROW(write_text_file(dir.path().string(), "x"), IoError);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.ply"});
}

TEST(IoReadFile, BytesAsWrittenAndErrors) {
  TempDir dir;
  const std::string bytes("a\0b\r\n\xff", 6);  // a NUL, CR LF and a high byte kept as they are
  write_text_file(dir.file("x.bin"), bytes);
  EXPECT_EQ(read_file(dir.file("x.bin")), bytes);
  write_text_file(dir.file("empty"), "");
  EXPECT_EQ(read_file(dir.file("empty")), "");
  EXPECT_THROW(read_file(dir.file("missing")), IoError);
  EXPECT_THROW(read_file(dir.path().string()), IoError);  // a folder
}

// The outputs of a run: nothing visible before commit(), all of them after; an output that is
// an input or given twice is refused; without commit() no file is left.
TEST(IoOutputFiles, CommitRenamesAllAndAbandonLeavesNothing) {
  TempDir dir;
  write_text_file(dir.file("in.off"), "input");
  {
    OutputFiles out({dir.file("in.off")});
    const std::string a = out.add(dir.file("a.ply")), b = out.add(dir.file("b.json"));
    EXPECT_EQ(out.add(std::optional<std::string>()), std::nullopt);
    EXPECT_THROW(out.add(dir.file("in.off")), InvalidInput);
    EXPECT_THROW(out.add(dir.file("a.ply")), InvalidInput);
    EXPECT_THROW(out.add(dir.file("no/such/folder.ply")), InvalidInput);
    write_text_file(a, "A");
    write_text_file(b, "B");
    EXPECT_EQ(dir.entries().count("a.ply"), 0u);
    out.commit();
  }
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.ply", "b.json", "in.off"}));
  EXPECT_EQ(read_file(dir.file("a.ply")), "A");
  {
    OutputFiles out({});
    write_text_file(out.add(dir.file("c.ply")), "C");
  }  // no commit: a failed run
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.ply", "b.json", "in.off"}));
}

// Temporaries of the transaction (any name of asperity's own: ".NAME.asperity-PID...").
std::set<std::string> temporaries(const TempDir& dir) {
  std::set<std::string> out;
  for (const std::string& name : dir.entries())
    if (name.find(".asperity-") != std::string::npos) out.insert(name);
  return out;
}

// Two phases (issue 19): a commit whose second target cannot be replaced (it turned into a
// non-empty folder after add()) leaves both old files as they were, the folder untouched and
// no temporary; the error names the user's path. Before, the first target had been replaced.
TEST(IoOutputFiles, FailedSecondRenameRestoresTheFirstTarget) {
  TempDir dir;
  write_text_file(dir.file("out.ply"), "old map");
  write_text_file(dir.file("out.csv"), "old csv");
  {
    OutputFiles out({});
    const std::string a = out.add(dir.file("out.ply")), b = out.add(dir.file("out.csv"));
    write_text_file(a, "new map");
    write_text_file(b, "new csv");
    fs::remove(dir.file("out.csv"));
    fs::create_directory(dir.file("out.csv"));
    write_text_file(dir.file("out.csv/keep"), "x");
    try {
      out.commit();
      ADD_FAILURE() << "commit succeeded";
    } catch (const IoError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + dir.file("out.csv") + "'"), std::string::npos) << what;
      EXPECT_EQ(what.find(".asperity-"), std::string::npos) << what;
    }
  }
  EXPECT_EQ(read_file(dir.file("out.ply")), "old map");
  EXPECT_EQ(read_file(dir.file("out.csv/keep")), "x");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"out.csv", "out.ply"}));
  // And where the first target did not exist, it is removed again.
  fs::remove(dir.file("out.ply"));
  fs::remove_all(dir.file("out.csv"));
  {
    OutputFiles out({});
    write_text_file(out.add(dir.file("out.ply")), "new map");
    write_text_file(out.add(dir.file("out.csv")), "new csv");
    fs::create_directory(dir.file("out.csv"));
    EXPECT_THROW(out.commit(), IoError);
  }
  EXPECT_EQ(dir.entries(), std::set<std::string>{"out.csv"});
  EXPECT_TRUE(fs::is_directory(dir.file("out.csv")));
}

// Two transactions for the same target in one process (Python threads with the GIL released)
// get distinct temporaries: both commit, the last one wins, nothing is left.
TEST(IoOutputFiles, SameTargetTwiceInOneProcess) {
  TempDir dir;
  OutputFiles first({}), second({});
  const std::string a = first.add(dir.file("x.json")), b = second.add(dir.file("x.json"));
  EXPECT_NE(a, b);
  EXPECT_EQ(fs::path(a).extension(), ".json");  // writers choose the format by it
  write_text_file(a, "first");
  write_text_file(b, "second");
  first.commit();
  EXPECT_EQ(read_file(dir.file("x.json")), "first");
  second.commit();
  EXPECT_EQ(read_file(dir.file("x.json")), "second");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"x.json"});
}

// A writer's error names the user's path, not the temporary (issue 21: "cannot write
// 'ro/.x.ply.asperity-PID.ply'"); an output never written is an error, not an empty file.
TEST(IoOutputFiles, MessagesNameTheUsersPath) {
  TempDir dir;
  OutputFiles out({});
  const std::string tmp = out.add(dir.file("x.ply"));
  fs::remove(tmp);  // the writer cannot open it now
  try {
    write_text_file(tmp, "data");
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'" + dir.file("x.ply") + "'"), std::string::npos) << what;
    EXPECT_EQ(what.find(".asperity-"), std::string::npos) << what;
  }
  OutputFiles unwritten({});
  unwritten.add(dir.file("y.ply"));
  EXPECT_THROW(unwritten.commit(), IoError);
  EXPECT_FALSE(fs::exists(dir.file("y.ply")));
}

// Temporaries that a killed run left behind (its PID gone) are removed by the next run into
// that folder, in the current naming and in the earlier ones; those of a live process (here
// PID 1 and this one) and the user's own hidden files stay.
TEST(IoOutputFiles, NextRunRemovesStaleTemporariesOfDeadRuns) {
  TempDir dir;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // a PID that is gone
  const std::string dead = std::to_string(child), self = std::to_string(::getpid());
  const std::vector<std::string> stale = {
      ".r.ply.asperity-" + dead + "-a1B2c3.ply",       // this version
      ".r.ply.asperity-" + dead + "-a1B2c3.bak",       // a backup of a commit killed
      ".r.ply.asperity-" + dead + ".ply",              // earlier OutputFiles
      "..r.ply.asperity-" + dead + ".ply.tmp-Xy12Zw",  // earlier writer inside it
      ".summary.csv.asperity-" + dead + "-QQQQQQ"};    // a writer's own
  const std::vector<std::string> kept = {".r.ply.asperity-1-a1B2c3.ply",
                                         ".r.ply.asperity-" + self + "-a1B2c3.ply", ".notes",
                                         ".asperity-batch", "r.ply.asperity-" + dead + ".ply"};
  // Made without the library's writers: its first temporary in a folder is what scans it.
  for (const auto& n : stale) std::ofstream(dir.file(n)) << "left over";
  for (const auto& n : kept) std::ofstream(dir.file(n)) << "keep";
  OutputFiles out({});
  write_text_file(out.add(dir.file("r.ply")), "map");
  out.commit();
  std::set<std::string> expected(kept.begin(), kept.end());
  expected.insert("r.ply");
  EXPECT_EQ(dir.entries(), expected);
}

// SIGTERM / SIGINT while outputs are being written removes the temporaries (signal-safe
// handler, then the default action). The child is this test binary, run with only the
// helper test below: it registers two outputs, writes one partially through a writer's own
// temporary, says so on stdout, and waits to be killed.
TEST(IoOutputFiles, HelperHoldsTemporariesUntilKilled) {
  const char* where = std::getenv("ASPERITY_TEST_HOLD_DIR");
  if (!where) GTEST_SKIP() << "run by SignalRemovesTemporaries only";
  OutputFiles out({});
  const std::string a = out.add(std::string(where) + "/a.ply");
  out.add(std::string(where) + "/b.csv");
  detail::AtomicFile partial(std::string(where) + "/c.txt");
  partial.write(std::string(1 << 20, 'x'));
  detail::AtomicFile into(a);
  into.write(std::string(1 << 21, 'y'));
  std::printf("ready\n");
  std::fflush(stdout);
  for (;;) ::pause();
}

TEST(IoOutputFiles, SignalRemovesTemporaries) {
  for (const int sig : {SIGTERM, SIGINT}) {
    TempDir dir;
    write_text_file(dir.file("b.csv"), "old");
    int pipefd[2];
    ASSERT_EQ(::pipe(pipefd), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::dup2(pipefd[1], 1);
      ::close(pipefd[0]);
      ::setenv("ASPERITY_TEST_HOLD_DIR", dir.path().c_str(), 1);
      // An ignored signal stays ignored across exec (a background shell ignores SIGINT).
      ::signal(SIGINT, SIG_DFL);
      ::signal(SIGTERM, SIG_DFL);
      ::execl("/proc/self/exe", "asperity_tests",
              "--gtest_filter=IoOutputFiles.HelperHoldsTemporariesUntilKilled", nullptr);
      ::_exit(127);
    }
    ::close(pipefd[1]);
    std::string said;
    char c;
    while (said.find("ready\n") == std::string::npos && ::read(pipefd[0], &c, 1) == 1) said += c;
    ::close(pipefd[0]);
    ASSERT_NE(said.find("ready"), std::string::npos) << said;
    EXPECT_EQ(temporaries(dir).size(), 3u);  // a.ply, b.csv (empty) and c.txt's
    ASSERT_EQ(::kill(child, sig), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
    EXPECT_EQ(dir.entries(), std::set<std::string>{"b.csv"}) << sig;
    EXPECT_EQ(read_file(dir.file("b.csv")), "old");
  }
}

// Inputs that are not regular files (issue 21): a symlink to /dev/zero was read until out of
// memory, a FIFO without a writer blocked forever; a folder. Each is refused with one line
// naming the user's path; a FIFO whose writer sends the mesh is read.
TEST(IoInput, NonRegularInputsAreRefusedNotReadForever) {
  TempDir dir;
  fs::create_symlink("/dev/zero", dir.file("zero.off"));
  fs::create_directory(dir.file("folder.off"));
  ASSERT_EQ(::mkfifo(dir.file("fifo.off").c_str(), 0600), 0);
  for (const char* name : {"zero.off", "folder.off", "fifo.off"}) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      read_mesh(dir.file(name));
      ADD_FAILURE() << name << " was read";
    } catch (const IoError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + dir.file(name) + "'"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(s, detail::FileData::kFifoWaitSeconds + 20.0) << name;
  }
  // A FIFO with a writer: the writer opens it once the reader has it open, then sends.
  const std::string mesh = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int fd = -1;
    for (int i = 0; i < 2000 && fd < 0; ++i) {
      fd = ::open(dir.file("fifo.off").c_str(), O_WRONLY | O_NONBLOCK);
      if (fd < 0) ::usleep(5000);
    }
    if (fd < 0) ::_exit(1);
    ::fcntl(fd, F_SETFL, 0);
    const bool ok = ::write(fd, mesh.data(), mesh.size()) == static_cast<ssize_t>(mesh.size());
    ::_exit(ok ? 0 : 1);
  }
  const TriMesh m = read_mesh(dir.file("fifo.off"));
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_EQ(m.F.rows(), 1);
}

// The checked-in seeds of the reader fuzzer (fuzz/corpus/read: first byte the format), among
// them the minimised input of every finding: each gives a mesh or a FormatError /
// InvalidInput, never a crash, in the ordinary suite too.
TEST(CorpusReplay, ReaderSeeds) {
  const fs::path corpus = fs::path(ASPERITY_TEST_DATA) / ".." / ".." / "fuzz" / "corpus" / "read";
  ASSERT_TRUE(fs::is_directory(corpus)) << corpus;
  TempDir dir;
  static const char* const ext[] = {".off", ".ply", ".obj", ".stl"};
  int seeds = 0;
  for (const auto& e : fs::directory_iterator(corpus)) {
    const std::string bytes = read_file(e.path().string());
    ASSERT_FALSE(bytes.empty()) << e.path();
    const std::string path = dir.file(std::string("seed") + ext[bytes[0] % 4]);
    write_text_file(path, bytes.substr(1));
    try {
      read_mesh(path);
    } catch (const FormatError&) {
    } catch (const InvalidInput&) {
    }
    ++seeds;
  }
  EXPECT_GE(seeds, 20);
}

// An experiment's folder: created, removed again when the run fails and it is still empty,
// kept once the run succeeded; a file in its place is refused.
TEST(IoOutputDir, CreatedRemovedOnFailureKeptOnSuccess) {
  TempDir dir;
  { const OutputDir failed(dir.file("failed")); }
  EXPECT_FALSE(fs::exists(dir.file("failed")));
  {
    OutputDir ok(dir.file("ok/deeper"));
    EXPECT_TRUE(fs::is_directory(dir.file("ok/deeper")));
    EXPECT_EQ(ok.file("report.md"), dir.file("ok/deeper/report.md"));
    ok.keep();
  }
  EXPECT_TRUE(fs::is_directory(dir.file("ok/deeper")));
  fs::create_directory(dir.file("existing"));
  write_text_file(dir.file("existing/old.txt"), "x");
  { const OutputDir existing(dir.file("existing")); }  // it was there: never removed
  EXPECT_TRUE(fs::exists(dir.file("existing/old.txt")));
  fs::create_directory(dir.file("empty"));
  { const OutputDir empty(dir.file("empty")); }  // not even when empty: it is not ours
  EXPECT_TRUE(fs::is_directory(dir.file("empty")));
  write_text_file(dir.file("file"), "x");
  EXPECT_THROW(OutputDir(dir.file("file")), InvalidInput);
}

// ------------------------------------------------------------------------------------- CSV

TEST(IoCsv, HeaderAndRows) {
  TempDir dir;
  const std::vector<double> a = {1.0, 0.1, 1.0 / 3.0};
  const std::vector<double> b = {2.5, 1e-10, -7e20};
  const ScalarField fields[] = {{"roughness", a}, {"curv,mean", b}};
  write_csv(dir.file("v.csv"), fields);
  EXPECT_EQ(read_bytes(dir.file("v.csv")),
            "vertex,roughness,\"curv,mean\"\n0,1,2.5\n1,0.1,1e-10\n2,0.333333333,-7e+20\n");
  const std::vector<double> shorter = {1.0};
  const ScalarField mismatched[] = {{"a", a}, {"b", shorter}};
  EXPECT_THROW(write_csv(dir.file("w.csv"), mismatched), InvalidInput);
  EXPECT_FALSE(fs::exists(dir.file("w.csv")));
}

// ------------------------------------------------------------------------------- shared data

std::string shared_dir(const std::string& sub) {
  return std::string(ASPERITY_SHARED_DIR) + "/data/" + sub;
}

TEST(IoSharedData, BadFiles) {
  const std::string dir = shared_dir("bad/");
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not present";
  struct Expected {
    const char* name;
    Eigen::Index v, f;
  };
  // All of these are readable: their defects are for require_valid() and analyze().
  const Expected expected[] = {{"inf_nan.obj", 3, 1},
                               {"degenerate_mesh.obj", 3, 1},
                               {"deg_faces.obj", 6, 4},
                               {"extra_vertex.obj", 10, 3},
                               {"multiple_isolated_triangles.obj", 15, 5},
                               {"non_manifold_wrap.obj", 10, 12},
                               {"test_nm.obj", 114, 170}};
  for (const Expected& e : expected) {
    const TriMesh m = read_mesh(dir + e.name);
    EXPECT_EQ(m.V.rows(), e.v) << e.name;
    EXPECT_EQ(m.F.rows(), e.f) << e.name;
  }
  const TriMesh m = read_mesh(dir + "inf_nan.obj");
  EXPECT_EQ(m.V(0, 0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(m.V(0, 1)));
  EXPECT_EQ(m.V(0, 2), std::numeric_limits<double>::infinity());  // "+inf"
  EXPECT_EQ(m.V(1, 2), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.V(2, 0), 3.0);
  EXPECT_TRUE(std::isnan(m.V(2, 2)));
  EXPECT_EQ(m.F, Triangles(Eigen::RowVector3i(0, 1, 2)));
  EXPECT_EQ(read_mesh(dir + "degenerate_mesh.obj").F, Triangles(Eigen::RowVector3i(2, 1, 0)));
  const TriMesh extra = read_mesh(dir + "extra_vertex.obj");
  EXPECT_EQ(extra.F.row(2), Eigen::RowVector3i(6, 7, 8));  // 7//7 8//8 9//9
}

TEST(IoSharedData, RealMeshCounts) {
  const std::string dir = shared_dir("meshes/");
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not present";
  const std::pair<const char*, std::array<Eigen::Index, 2>> table[] = {
      {"armadillo_40k.obj", {40002, 80000}},     {"bimba_8k.off", {8857, 17710}},
      {"bimba_8k_deformed.obj", {8857, 17710}},  {"lion_vase_39k.off", {38728, 77452}},
      {"lion_head_39k.obj", {39845, 79093}},     {"venus_50k.off", {49666, 99328}},
      {"venus_50k_noise6.off", {49666, 99328}},  {"venus_50k_noise9.off", {49666, 99328}},
      {"venus_50k_noise12.off", {49666, 99328}}, {"bunny_bun_zipper_36k.ply", {35947, 69451}},
      {"nefertiti_50k.obj", {49971, 99938}},     {"horse_48k.ply", {48485, 96966}},
      {"ogre_62k.obj", {62194, 124008}},         {"amo_90k.ply", {90112, 180220}},
      {"laurana_28k.ply", {27861, 49954}},       {"lionstatue_32k.obj", {31825, 63338}},
      {"koala_50k.obj", {49999, 99994}},         {"skull_50k.obj", {49999, 100002}},
      {"falconstatue_26k.obj", {25839, 51674}},  {"demosthenes_8k.obj", {8394, 16719}},
      {"gargoyle_48k.obj", {47882, 95739}},      {"chinese_dragon_10k.off", {10000, 19994}},
      {"max_planck_5k.obj", {5272, 10540}},      {"camelhead_11k.off", {11381, 22704}},
      {"fertility_4k.off", {4494, 9000}},        {"bumpy_cube_20k.obj", {19970, 39936}},
      {"fandisk_6k.obj", {6475, 12946}},         {"rocker_arm_10k.obj", {10044, 20088}},
      {"casting_5k.off", {5096, 10224}},
  };
  int read = 0;
  for (const auto& [name, counts] : table) {
    if (!fs::exists(dir + name)) continue;
    const TriMesh m = read_mesh(dir + name);
    EXPECT_EQ(m.V.rows(), counts[0]) << name;
    EXPECT_EQ(m.F.rows(), counts[1]) << name;
    // The table says every index is in range and the coordinates are ordinary numbers.
    EXPECT_TRUE(m.V.allFinite()) << name;
    if (m.F.size() > 0) {
      EXPECT_GE(m.F.minCoeff(), 0) << name;
      EXPECT_LT(m.F.maxCoeff(), m.V.rows()) << name;
    }
    ++read;
  }
  EXPECT_GT(read, 0);
}

// ------------------------------------------------------------------------------- legacy VTK

/// A plain reader of the legacy VTK that write_vtk promises, written from the format's
/// description (big-endian binary blocks, each ended by a newline), not from the writer.
struct VtkFile {
  std::string version, points_type;
  std::vector<double> points;
  std::vector<int32_t> cells, types;
  std::map<std::string, std::pair<std::string, std::vector<double>>> scalars;  // type, values
  std::vector<uint8_t> rgb;
};

VtkFile parse_vtk(const std::string& bytes) {
  VtkFile v;
  size_t at = 0;
  const auto line = [&] {
    const size_t end = bytes.find('\n', at);
    EXPECT_NE(end, std::string::npos);
    std::string text = bytes.substr(at, end - at);
    at = end + 1;
    return text;
  };
  // `count` big-endian values of `size` bytes each, then the block's newline.
  const auto block = [&](size_t count, size_t size, auto convert) {
    EXPECT_LE(at + count * size, bytes.size());
    for (size_t i = 0; i < count; ++i, at += size) {
      uint64_t raw = 0;
      for (size_t b = 0; b < size; ++b) raw = raw << 8 | static_cast<uint8_t>(bytes[at + b]);
      convert(raw);
    }
    EXPECT_EQ(bytes[at], '\n');
    ++at;
  };
  const auto real = [](const std::string& type, uint64_t raw) {
    if (type == "double") return std::bit_cast<double>(raw);
    return static_cast<double>(std::bit_cast<float>(static_cast<uint32_t>(raw)));
  };
  v.version = line();
  EXPECT_EQ(line(), "written by asperity");
  EXPECT_EQ(line(), "BINARY");
  EXPECT_EQ(line(), "DATASET UNSTRUCTURED_GRID");
  size_t n = 0;
  while (at < bytes.size()) {
    std::istringstream words(line());
    std::string key;
    words >> key;
    if (key == "POINTS") {
      words >> n >> v.points_type;
      const size_t size = v.points_type == "double" ? 8 : 4;
      block(3 * n, size, [&](uint64_t r) { v.points.push_back(real(v.points_type, r)); });
    } else if (key == "CELLS" || key == "CELL_TYPES") {
      size_t count = 0, items = 0;
      words >> count;
      if (key == "CELLS") words >> items;
      auto& out = key == "CELLS" ? v.cells : v.types;
      block(key == "CELLS" ? items : count, 4,
            [&](uint64_t r) { out.push_back(static_cast<int32_t>(static_cast<uint32_t>(r))); });
    } else if (key == "POINT_DATA") {
      size_t m = 0;
      words >> m;
      EXPECT_EQ(m, n);
    } else if (key == "SCALARS") {
      std::string name, type;
      int components = 0;
      words >> name >> type >> components;
      EXPECT_EQ(components, 1);
      EXPECT_EQ(line(), "LOOKUP_TABLE default");
      auto& [t, values] = v.scalars[name];
      t = type;
      block(n, type == "double" ? 8 : 4, [&](uint64_t r) { values.push_back(real(type, r)); });
    } else if (key == "COLOR_SCALARS") {
      std::string name;
      int components = 0;
      words >> name >> components;
      EXPECT_EQ(name, "RGB");
      EXPECT_EQ(components, 3);
      block(3 * n, 1, [&](uint64_t r) { v.rgb.push_back(static_cast<uint8_t>(r)); });
    } else {
      ADD_FAILURE() << "unexpected section '" << key << "'";
      break;
    }
  }
  return v;
}

// ParaView's PLY reader drops every field (docs/interop.md): the VTK carries them all, with
// the PLY's precision rules, and the bytes read back as what was given.
TEST(IoVtk, CarriesPositionsTrianglesFieldsAndColours) {
  TempDir dir;
  TriMesh mesh;
  mesh.V.resize(4, 3);
  mesh.V << 0.1, 0.2, 0.3, 1.0 / 3.0, 0, 0, 0, 2.9, 0, 0, 0, 7;
  mesh.F.resize(2, 3);
  mesh.F << 0, 1, 2, 0, 2, 3;
  const std::vector<double> r = {0.5, 1.0 / 3.0, 2, 4}, huge = {1e300, 0, -1, 2};
  const ScalarField fields[] = {{"roughness", r, "1/L", 0.01}, {"wide", huge}};
  const std::vector<Rgb> colours = {{1, 2, 3}, {255, 0, 128}, {7, 8, 9}, {10, 11, 12}};
  write_vtk(dir.file("m.vtk"), mesh, fields, colours);
  const VtkFile v = parse_vtk(read_bytes(dir.file("m.vtk")));
  EXPECT_EQ(v.version, "# vtk DataFile Version 4.2");
  EXPECT_EQ(v.points_type, "double");  // a double mesh keeps its bits
  ASSERT_EQ(v.points.size(), 12u);
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(v.points[3 * i + c], mesh.V(i, c));
  EXPECT_EQ(v.cells, (std::vector<int32_t>{3, 0, 1, 2, 3, 0, 2, 3}));
  EXPECT_EQ(v.types, (std::vector<int32_t>{5, 5}));  // VTK_TRIANGLE
  ASSERT_EQ(v.scalars.size(), 2u);
  EXPECT_EQ(v.scalars.at("roughness").first, "float");
  for (size_t i = 0; i < r.size(); ++i)
    EXPECT_EQ(v.scalars.at("roughness").second[i], static_cast<double>(static_cast<float>(r[i])));
  EXPECT_EQ(v.scalars.at("wide").first, "double");  // beyond the float range
  EXPECT_EQ(v.scalars.at("wide").second, huge);
  EXPECT_EQ(v.rgb, (std::vector<uint8_t>{1, 2, 3, 255, 0, 128, 7, 8, 9, 10, 11, 12}));

  // A float source writes float positions, and a mesh alone has no POINT_DATA.
  write_mesh(dir.file("m.stl"), mesh);
  const TriMesh stl = read_mesh(dir.file("m.stl"));
  write_vtk(dir.file("f.vtk"), stl, {});
  const VtkFile f = parse_vtk(read_bytes(dir.file("f.vtk")));
  EXPECT_EQ(f.points_type, "float");
  EXPECT_EQ(f.points.size(), 3 * static_cast<size_t>(stl.V.rows()));
  EXPECT_TRUE(f.scalars.empty());
  EXPECT_TRUE(f.rgb.empty());
}

TEST(IoVtk, RefusesWhatItCannotWriteAndLeavesNothing) {
  TempDir dir;
  TriMesh mesh;
  mesh.V.resize(3, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  const std::vector<double> ok = {1, 2, 3}, nan = {1, std::nan(""), 3}, short_field = {1};
  const ScalarField rgb_name[] = {{"RGB", ok}}, blank[] = {{"a b", ok}},
                    twice[] = {{"k", ok}, {"k", ok}}, non_finite[] = {{"k", nan}},
                    wrong_size[] = {{"k", short_field}};
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), mesh, rgb_name), InvalidInput);
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), mesh, blank), InvalidInput);
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), mesh, twice), InvalidInput);
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), mesh, non_finite), InvalidInput);
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), mesh, wrong_size), InvalidInput);
  const std::vector<Rgb> two_colours(2);
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), mesh, {}, two_colours), InvalidInput);
  TriMesh bad = mesh;
  bad.F(0, 2) = 3;
  EXPECT_THROW(write_vtk(dir.file("a.vtk"), bad, {}), InvalidInput);
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace asperity
