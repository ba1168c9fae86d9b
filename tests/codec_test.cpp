// The whole codec: round trips within half a step, deterministic bytes, the stream's safety
// against truncation and bit flips, and the adaptive modes' size.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/core/errors.h"
#include "asperity/roughness/classes.h"
#include "shapes.h"

namespace asperity {
namespace {

using namespace shapes;

// Decodes and checks: faces are the input's under the reported vertex map, and every
// coordinate is within half the vertex's step of the input.
TriMesh check_round_trip(const TriMesh& mesh, const CodecOptions& options) {
  CodecReport rep;
  const std::vector<uint8_t> bytes = encode_mesh(mesh, options, &rep);
  EXPECT_EQ(static_cast<int64_t>(bytes.size()), rep.bytes);
  const TriMesh out = decode_mesh(bytes);
  EXPECT_EQ(out.V.rows(), rep.vertices);
  EXPECT_EQ(out.F.rows(), rep.faces);
  std::vector<std::array<int32_t, 3>> expected, got;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    expected.push_back(shapes::canonical_face(mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)));
  auto src = [&](int32_t v) { return rep.source_vertex[static_cast<size_t>(v)]; };
  for (Eigen::Index f = 0; f < out.F.rows(); ++f)
    got.push_back(shapes::canonical_face(src(out.F(f, 0)), src(out.F(f, 1)), src(out.F(f, 2))));
  std::sort(expected.begin(), expected.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected);
  if (mesh.F.rows() == 0) return out;
  const double L = bounding_box(mesh).max_side();
  double worst = 0;
  for (Eigen::Index v = 0; v < out.V.rows(); ++v) {
    const double half = 0.5 * rep.step[static_cast<size_t>(v)] * L;
    for (int k = 0; k < 3; ++k) {
      const double err = std::abs(out.V(v, k) - mesh.V(src(static_cast<int32_t>(v)), k));
      worst = std::max(worst, err / half);
    }
  }
  EXPECT_LE(worst, 1.0 + 1e-9);
  return out;
}

TriMesh bumpy_sphere(int n) {
  TriMesh m = geodesic_sphere(n, 0.5);
  // Bumps on one cap only: a rough region next to a smooth one.
  displace(
      m, 0.004, bump_field(0.05, 7), [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0.25; });
  return m;
}

TEST(Codec, StaticRoundTripOnShapes) {
  check_round_trip(geodesic_sphere(12), {});
  check_round_trip(grid(15), {});
  check_round_trip(cylinder(1, 3, 20, 8), {.bits = 8});
  check_round_trip(cube(6), {.bits = 16});
  check_round_trip(geodesic_sphere(6), {.bits = 12, .predictor = Predictor::Previous});
}

// The encoder indexes the half-edges of the closed mesh with int32: holes are closed with
// fans, one face per boundary half-edge, so F input faces give at most 4 F faces and 12 F
// half-edges. 178,956,970 faces is the last count with 12 F <= 2^31 - 1; one more would wrap
// (signed overflow). The decoder reads at most 2^28 faces and vertices, so a closed mesh
// beyond that is refused too rather than written as a stream nothing can read. Arithmetic
// only: no mesh is allocated.
TEST(Codec, RefusesMeshesBeyondItsThirtyTwoBitIndices) {
  EXPECT_EQ(12 * int64_t{178956970}, int64_t{2147483640});
  EXPECT_GT(12 * int64_t{178956971}, int64_t{INT32_MAX});
  EXPECT_NO_THROW(require_codec_fits(1000, 178956970));
  EXPECT_THROW(require_codec_fits(1000, 178956971), InvalidInput);
  EXPECT_NO_THROW(require_codec_fits(int64_t{1} << 28, 10));
  EXPECT_THROW(require_codec_fits((int64_t{1} << 28) + 1, 10), InvalidInput);
  try {
    require_codec_fits(5, 200000000);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("200000000 faces"), std::string::npos) << e.what();
  }
}

TEST(Codec, EmptyAndSingleTriangle) {
  TriMesh empty;
  const TriMesh e = check_round_trip(empty, {});
  EXPECT_EQ(e.V.rows(), 0);
  TriMesh tri;
  tri.V.resize(4, 3);
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5;  // the last vertex is unreferenced
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  CodecReport rep;
  const TriMesh out = decode_mesh(encode_mesh(tri, {}, &rep));
  EXPECT_EQ(out.V.rows(), 3);
  EXPECT_EQ(rep.dropped_vertices, 1);
}

TEST(Codec, AdaptiveModesRoundTripAndShrink) {
  const TriMesh m = bumpy_sphere(40);
  CodecReport st, two, cont;
  const auto b_static = encode_mesh(m, {}, &st);
  check_round_trip(m, {.mode = QuantizationMode::TwoLevel});
  check_round_trip(m, {.mode = QuantizationMode::Continuous});
  encode_mesh(m, {.mode = QuantizationMode::TwoLevel}, &two);
  encode_mesh(m, {.mode = QuantizationMode::Continuous}, &cont);
  EXPECT_GT(two.coarse_vertices, 0);
  EXPECT_LT(two.coarse_vertices, two.vertices / 2);  // only the bumpy cap is coarse
  EXPECT_LT(two.bytes_geometry, st.bytes_geometry);
  EXPECT_GT(two.max_error, st.max_error);
}

// The report's errors are fractions of L computed from per-axis differences in L, so a mesh
// scaled by 1e+-100 or 1e+-300 reports its error at scale 1 (issue 21: at 1e300 the squares
// overflowed and "max error inf L" was printed, null written to the JSON). At scale 1 each
// coordinate is within half a step (L / 2^11) of the input: the error at most sqrt(3) / 2
// steps.
TEST(Codec, ErrorReportSameAtEveryScale) {
  const TriMesh m = bumpy_sphere(20);
  CodecReport one;
  encode_mesh(m, {}, &one);
  EXPECT_GT(one.max_error, 0);
  EXPECT_LE(one.max_error, std::sqrt(3.0) / 2 / 2048 * (1 + 1e-9));
  EXPECT_LE(one.rms_error, one.max_error);
  for (const double k : {1e100, 1e-100, 1e300, 1e-300}) {
    CodecReport rep;
    encode_mesh(TriMesh{m.V * k, m.F}, {}, &rep);
    EXPECT_NEAR(rep.max_error, one.max_error, 1e-6 * one.max_error) << k;
    EXPECT_NEAR(rep.rms_error, one.rms_error, 1e-6 * one.rms_error) << k;
  }
}

// The checked-in seeds of the decoder fuzzer (fuzz/corpus/decode), checksum off as the
// fuzzer runs: a mesh whose indices are in range, or a FormatError.
TEST(CorpusReplay, DecoderSeeds) {
  namespace fs = std::filesystem;
  const fs::path corpus = fs::path(ASPERITY_TEST_DATA) / ".." / ".." / "fuzz" / "corpus" / "decode";
  ASSERT_TRUE(fs::is_directory(corpus)) << corpus;
  int seeds = 0, decoded = 0;
  for (const auto& e : fs::directory_iterator(corpus)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    ++seeds;
    try {
      const TriMesh m = decode_mesh(bytes, {.verify_checksum = false});
      EXPECT_TRUE(m.F.size() == 0 || (m.F.minCoeff() >= 0 && m.F.maxCoeff() < m.V.rows()))
          << e.path();
      ++decoded;
    } catch (const FormatError&) {
    }
  }
  EXPECT_GE(seeds, 10);
  EXPECT_GE(decoded, 8);  // the streams of every mode decode
}

TEST(Codec, Deterministic) {
  const TriMesh m = bumpy_sphere(20);
  for (const auto mode :
       {QuantizationMode::Static, QuantizationMode::TwoLevel, QuantizationMode::Continuous}) {
    const auto a = encode_mesh(m, {.mode = mode, .threads = 1});
    const auto b = encode_mesh(m, {.mode = mode, .threads = 2});
    EXPECT_EQ(a, b);
  }
}

TEST(Codec, EveryTruncationFails) {
  const TriMesh m = geodesic_sphere(5);
  const auto bytes = encode_mesh(m, {.mode = QuantizationMode::TwoLevel});
  for (size_t n = 0; n < bytes.size(); ++n) {
    // A fresh allocation of exactly n bytes, so that ASan sees any read past the cut.
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW(decode_mesh(cut), FormatError) << n;
    EXPECT_THROW(decode_mesh(cut, {.verify_checksum = false}), FormatError) << n;
  }
}

TEST(Codec, BitFlipsAreDetectedOrHarmless) {
  const TriMesh m = cube(5);
  const auto bytes = encode_mesh(m, {});
  const TriMesh clean = decode_mesh(bytes);
  const size_t crc_at = bytes.size() - 4;  // the CRC-32 is the last field
  uint64_t state = 99;
  int crc_flips = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    auto corrupt = bytes;
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const size_t pos = (state >> 33) % corrupt.size();
    corrupt[pos] ^= static_cast<uint8_t>(1u << ((state >> 20) & 7));
    // With the checksum every flip is caught.
    EXPECT_THROW(decode_mesh(corrupt), FormatError);
    // Without it the inner decoders must still fail cleanly or return a well-formed mesh:
    // every index in range, every coordinate finite. A flip in the checksum field alone
    // leaves the payload intact, so it must decode to exactly the clean mesh.
    try {
      const TriMesh d = decode_mesh(corrupt, {.verify_checksum = false});
      EXPECT_TRUE(d.V.allFinite()) << "flip at byte " << pos;
      if (d.F.rows() > 0) {
        EXPECT_GE(d.F.minCoeff(), 0) << "flip at byte " << pos;
        EXPECT_LT(d.F.maxCoeff(), d.V.rows()) << "flip at byte " << pos;
      }
      if (pos >= crc_at) {
        ++crc_flips;
        const bool same_size = d.V.rows() == clean.V.rows() && d.F.rows() == clean.F.rows();
        EXPECT_TRUE(same_size && d.V == clean.V && d.F == clean.F) << "flip at byte " << pos;
      }
    } catch (const FormatError& e) {
      EXPECT_LT(pos, crc_at) << "a flip in the unchecked checksum failed: " << e.what();
    }
  }
  EXPECT_GT(crc_flips, 0);  // the draws reach the checksum field
}

TEST(Codec, ForgedCountsFailWithoutHugeAllocations) {
  const TriMesh m = geodesic_sphere(6);
  const auto bytes = encode_mesh(m, {});
  // Static stream: one level, so V is at offset 48 and F at 52 (docs/bitstream.md).
  auto put = [](std::vector<uint8_t>& b, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
  };
  for (const uint32_t faces : {1u << 27, 1u << 20, 5000u}) {
    auto forged = bytes;
    put(forged, 52, faces);
    put(forged, 48, faces / 2 + 2);
    EXPECT_THROW(decode_mesh(forged, {.verify_checksum = false}), FormatError) << faces;
  }
}

// The decompression bomb of issue 12: a forged 16 KB stream (real header, zero payload)
// declaring 2^26 vertices and faces. Zero connectivity bytes decode as one cheap "new vertex"
// operation after another, so before the bound the decoder built tens of millions of faces
// (3.3 GB, over a minute). Each vertex costs its geometry stream >= 0.0034 bits, so 8 KB of
// geometry cannot carry 2^26 of them: refused before anything is decoded.
TEST(Codec, ForgedVertexCountBeyondTheGeometryStreamIsRefusedAtOnce) {
  const auto real = encode_mesh(geodesic_sphere(2), {});
  auto put = [](std::vector<uint8_t>& b, uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  // Static stream: the counts start at byte 48 (docs/bitstream.md).
  std::vector<uint8_t> forged(real.begin(), real.begin() + 48);
  const uint32_t len = 8192;
  for (const uint32_t v : {1u << 26, 1u << 26, 0u, 1u, len, 0u, len}) put(forged, v);
  forged.resize(forged.size() + 2 * len + 4, 0);
  const auto start = std::chrono::steady_clock::now();
  try {
    decode_mesh(forged, {.verify_checksum = false, .max_vertices = 0});
    ADD_FAILURE() << "decoded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("geometry stream can encode"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

// DecodeOptions::max_vertices (the CLI's --max-vertices): refused before decoding; 0 lifts it.
TEST(Codec, MaxVerticesCeiling) {
  const TriMesh m = geodesic_sphere(4);
  const auto bytes = encode_mesh(m, {});
  EXPECT_GT(DecodeOptions{}.max_vertices, 1'000'000);
  EXPECT_EQ(decode_mesh(bytes).V.rows(), m.V.rows());
  EXPECT_EQ(decode_mesh(bytes, {.max_vertices = 0}).V.rows(), m.V.rows());
  EXPECT_EQ(decode_mesh(bytes, {.max_vertices = m.V.rows()}).V.rows(), m.V.rows());
  try {
    decode_mesh(bytes, {.max_vertices = m.V.rows() - 1});
    ADD_FAILURE() << "decoded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("limit of " + std::to_string(m.V.rows() - 1)),
              std::string::npos)
        << e.what();
  }
}

// Forged origin and L, each finite, whose grid points overflow: refused, never inf or NaN.
TEST(Codec, ForgedGridNeverDecodesToNonFinite) {
  const auto bytes = encode_mesh(geodesic_sphere(3), {});
  auto put_f64 = [](std::vector<uint8_t>& b, size_t at, double x) {
    const auto bits = std::bit_cast<uint64_t>(x);
    for (int i = 0; i < 8; ++i)
      b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(bits >> (8 * i));
  };
  // Static stream: origin at bytes 16, 24, 32, L at 40.
  for (const auto& [origin, L] :
       {std::pair{1.7e308, 1.7e308}, std::pair{-1.7e308, 1e308}, std::pair{0.0, 1.79e308}}) {
    auto forged = bytes;
    for (int k = 0; k < 3; ++k) put_f64(forged, 16 + 8 * static_cast<size_t>(k), origin);
    put_f64(forged, 40, L);
    try {
      const TriMesh out = decode_mesh(forged, {.verify_checksum = false});
      EXPECT_TRUE(out.V.allFinite()) << origin << " " << L;
    } catch (const FormatError&) {
    }
  }
}

TEST(Codec, RejectsBadOptionsAndInput) {
  const TriMesh m = geodesic_sphere(2);
  EXPECT_THROW(encode_mesh(m, {.bits = 3}), InvalidInput);
  EXPECT_THROW(encode_mesh(m, {.bits = 11, .mode = QuantizationMode::TwoLevel, .rough_bits = 12}),
               InvalidInput);
  TriMesh nan = m;
  nan.V(0, 0) = std::nan("");
  EXPECT_THROW(encode_mesh(nan, {}), InvalidInput);
  const std::vector<uint8_t> junk = {'A', 'S', 'P', 'M', 9, 9, 9};
  EXPECT_THROW(decode_mesh(junk), FormatError);
}

TEST(Clustering, MrfMakesClassesCoherent) {
  // A noisy step field on a grid: K-means labels follow the noise, the MRF the step.
  TriMesh g = grid(40);
  std::vector<double> y(static_cast<size_t>(g.V.rows()));
  uint64_t s = 5;
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const double noise = (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5) * 1.6;
    y[static_cast<size_t>(v)] = (g.V(v, 0) > 0.5 ? 1.0 : 0.0) + noise;
  }
  auto wrong = [&](const TwoClasses& c) {
    int64_t n = 0;
    for (Eigen::Index v = 0; v < g.V.rows(); ++v)
      n += c.rough[static_cast<size_t>(v)] != (g.V(v, 0) > 0.5 ? 1 : 0);
    return n;
  };
  const TwoClasses km = two_means(y);
  const TwoClasses mrf = mrf_two_classes(g, y);
  EXPECT_LT(wrong(mrf), wrong(km) / 3) << wrong(km);
  EXPECT_EQ(wrong(mrf_two_classes(g, y, {.beta = 0})), wrong(km));
}

// The report says, in words, what the coder changed; nothing when it changed nothing. The
// numbers come from an encode: two unreferenced vertices and one face repeating an index.
TEST(Codec, ReportWarningsSayWhatChanged) {
  TriMesh m = shapes::geodesic_sphere(4, 1.0);
  CodecReport clean;
  encode_mesh(m, {}, &clean);
  EXPECT_TRUE(clean.warnings().empty());
  const auto nv = m.V.rows();
  m.V.conservativeResize(nv + 2, 3);
  m.V.row(nv) << 2, 0, 0;
  m.V.row(nv + 1) << 0, 2, 0;
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << 0, 0, 1;
  CodecReport changed;
  encode_mesh(m, {}, &changed);
  const std::vector<std::string> w = changed.warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "dropped 2 unreferenced vertices and 1 faces with a repeated vertex");
  CodecReport cut;
  cut.cut_edges = 3;
  cut.split_vertices = 1;
  cut.vertices = 10;
  ASSERT_EQ(cut.warnings().size(), 1u);
  EXPECT_EQ(cut.warnings()[0],
            "cut 3 non-manifold or inconsistently oriented edges open and split 1 non-manifold "
            "vertices; the decoded mesh has 10 vertices");
}

}  // namespace
}  // namespace asperity
