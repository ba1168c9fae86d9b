// Golden .asp streams: one per codec mode and one with the `previous` predictor, encoded from
// the small in-repo mesh tests/data/golden_input.off. Re-encoding must reproduce each file
// byte for byte, and decoding each file must give the input mesh within half a step.
//
// A change to the bitstream must be deliberate: bump the version byte (docs/bitstream.md §1,
// kVersion in src/codec/codec.cpp), then regenerate the files with
//   ASPERITY_UPDATE_GOLDEN=1 build-ci/bin/asperity_tests --gtest_filter='*CodecGolden*'
// and commit them with the change. A change that moves bytes without that is a regression.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/io/mesh_io.h"
#include "shapes.h"

namespace asperity {
namespace {
namespace fs = std::filesystem;

const fs::path kData = ASPERITY_TEST_DATA;
const fs::path kInput = kData / "golden_input.off";

bool updating() {
  const char* v = std::getenv("ASPERITY_UPDATE_GOLDEN");
  return v && *v && std::string(v) != "0";
}

struct Golden {
  const char* file;
  CodecOptions options;
};

// Scale 0.1: the input is coarse (mean edge about 0.17 L), so the adaptive modes need windows
// past the 1-ring to see its noisy half as rough.
const std::vector<Golden> kGolden = {
    {"golden_static.asp", {.bits = 10}},
    {"golden_two_level.asp",
     {.bits = 10, .mode = QuantizationMode::TwoLevel, .rough_bits = 7, .scale = 0.1}},
    {"golden_continuous.asp",
     {.bits = 10, .mode = QuantizationMode::Continuous, .rough_bits = 7, .scale = 0.1}},
    {"golden_previous.asp", {.bits = 10, .predictor = Predictor::Previous}},
};

// The input: a sphere of 92 vertices, its upper half jittered, coordinates rounded to 1e-4 so
// that the file is short and read back exactly as written. Written only when absent.
void write_input() {
  TriMesh m = shapes::geodesic_sphere(3, 0.5);
  TriMesh noisy = m;
  shapes::jitter(noisy, 0.03, 11);
  std::ofstream out(kInput);
  out << "OFF\n" << m.V.rows() << ' ' << m.F.rows() << " 0\n";
  char line[96];
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const auto& p = m.V(v, 2) > 0 ? noisy.V : m.V;
    std::snprintf(line, sizeof line, "%.4f %.4f %.4f\n", p(v, 0), p(v, 1), p(v, 2));
    out << line;
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    out << "3 " << m.F(f, 0) << ' ' << m.F(f, 1) << ' ' << m.F(f, 2) << '\n';
}

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// For the test names ctest lists (the default prints the raw bytes, a pointer included).
void PrintTo(const Golden& g, std::ostream* os) {
  *os << g.file;
}

class CodecGolden : public ::testing::TestWithParam<Golden> {};

TEST_P(CodecGolden, ReencodesByteForByteAndDecodesToTheInput) {
  const Golden& g = GetParam();
  if (updating() && !fs::exists(kInput)) write_input();
  ASSERT_TRUE(fs::exists(kInput)) << kInput;
  const TriMesh input = read_mesh(kInput.string());
  ASSERT_EQ(input.V.rows(), 92);

  CodecReport rep;
  const std::vector<uint8_t> bytes = encode_mesh(input, g.options, &rep);
  const fs::path file = kData / g.file;
  if (updating()) {
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
  }
  const std::vector<uint8_t> golden = read_bytes(file);
  ASSERT_FALSE(golden.empty()) << file;
  EXPECT_EQ(bytes.size(), golden.size()) << g.file;
  EXPECT_TRUE(bytes == golden) << g.file << ": the encoder no longer writes the golden stream; "
                               << "if the bitstream changed on purpose, bump its version and "
                               << "regenerate (see the top of this file)";

  // The stream pins the mode's features: the adaptive modes have coarse vertices (and side
  // information), the static ones none.
  const bool adaptive = g.options.mode != QuantizationMode::Static;
  EXPECT_EQ(rep.coarse_vertices > 0, adaptive) << g.file;
  EXPECT_LT(rep.coarse_vertices, rep.vertices) << g.file;
  EXPECT_EQ(rep.bytes_side_info > 0, adaptive) << g.file;
  EXPECT_EQ(golden[5], static_cast<uint8_t>(g.options.mode)) << g.file;
  EXPECT_EQ(golden[6], static_cast<uint8_t>(g.options.predictor)) << g.file;

  // Decoding the golden file gives the input: the same faces under the vertex map, every
  // coordinate within half its vertex's step.
  const TriMesh out = decode_mesh(golden);
  ASSERT_EQ(out.V.rows(), input.V.rows());
  ASSERT_EQ(out.F.rows(), input.F.rows());
  ASSERT_EQ(rep.source_vertex.size(), static_cast<size_t>(out.V.rows()));
  auto src = [&](int32_t v) { return rep.source_vertex[static_cast<size_t>(v)]; };
  std::vector<std::array<int32_t, 3>> expected, got;
  for (Eigen::Index f = 0; f < input.F.rows(); ++f)
    expected.push_back(shapes::canonical_face(input.F(f, 0), input.F(f, 1), input.F(f, 2)));
  for (Eigen::Index f = 0; f < out.F.rows(); ++f)
    got.push_back(shapes::canonical_face(src(out.F(f, 0)), src(out.F(f, 1)), src(out.F(f, 2))));
  std::sort(expected.begin(), expected.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected) << g.file;
  const double L = bounding_box(input).max_side();
  double worst = 0;
  for (Eigen::Index v = 0; v < out.V.rows(); ++v) {
    const double half = 0.5 * rep.step[static_cast<size_t>(v)] * L;
    for (int k = 0; k < 3; ++k)
      worst =
          std::max(worst, std::abs(out.V(v, k) - input.V(src(static_cast<int32_t>(v)), k)) / half);
  }
  EXPECT_LE(worst, 1.0 + 1e-9) << g.file;
  EXPECT_GT(worst, 0.0) << g.file;  // a lossy codec: not the input's exact coordinates
}

INSTANTIATE_TEST_SUITE_P(Modes, CodecGolden, ::testing::ValuesIn(kGolden),
                         [](const ::testing::TestParamInfo<Golden>& p) {
                           std::string name = p.param.file;
                           name = name.substr(7, name.size() - 11);  // golden_X.asp -> X
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace asperity
