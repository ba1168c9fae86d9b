// The connectivity coder alone: the decoder reproduces exactly the faces the encoder reports,
// and those are the input's faces under the reported vertex map, for closed, open, higher
// genus, multi-component and non-manifold inputs; every truncation fails cleanly.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "asperity/core/errors.h"
#include "codec/connectivity.h"
#include "shapes.h"

namespace asperity {
namespace {

using detail::ClosedMesh;
using detail::CodedConnectivity;
using namespace shapes;

TriMesh torus(int around, int tube) {
  TriMesh m;
  m.V.resize(around * tube, 3);
  m.F.resize(2 * around * tube, 3);
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      const double u = 2 * M_PI * i / around, v = 2 * M_PI * j / tube;
      m.V.row(i * tube + j) << (1 + 0.3 * std::cos(v)) * std::cos(u),
          (1 + 0.3 * std::cos(v)) * std::sin(u), 0.3 * std::sin(v);
      const int a = i * tube + j, b = ((i + 1) % around) * tube + j,
                c = ((i + 1) % around) * tube + (j + 1) % tube, d = i * tube + (j + 1) % tube;
      m.F.row(2 * (i * tube + j)) << a, b, c;
      m.F.row(2 * (i * tube + j) + 1) << a, c, d;
    }
  return m;
}

TriMesh concat(const TriMesh& a, const TriMesh& b) {
  TriMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F.topRows(a.F.rows()) = a.F;
  m.F.bottomRows(b.F.rows()) = b.F.array() + static_cast<int32_t>(a.V.rows());
  return m;
}

struct RoundTrip {
  ClosedMesh closed;
  CodedConnectivity coded;
  std::vector<uint8_t> bytes;
};

RoundTrip round_trip(const TriMesh& mesh) {
  RoundTrip rt;
  rt.closed = detail::close_mesh(mesh.F, mesh.V.rows());
  detail::RangeEncoder enc;
  rt.coded = detail::encode_connectivity(rt.closed, enc);
  rt.bytes = enc.finish();
  detail::RangeDecoder dec(rt.bytes);
  const detail::ConnectivityCounts counts{rt.closed.real_vertices, rt.closed.real_faces,
                                          rt.closed.dummy_vertices, rt.coded.components};
  const detail::DecodedConnectivity decoded = detail::decode_connectivity(dec, counts);
  EXPECT_EQ(decoded.faces, rt.coded.faces);
  EXPECT_EQ(decoded.opposite, rt.coded.opposite);
  // The opposite table is the mesh's: across each edge shared by two coded faces (a, b, c) and
  // (b, a, d), corner c sees d and corner d sees c.
  // The third vertices of the faces on each directed edge (b, a), looked up in a table built
  // once (a scan of all faces per corner made this check quadratic: > 600 s in Debug).
  const Triangles& T = rt.coded.faces;
  auto key = [](int32_t from, int32_t to) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(from)) << 32) | static_cast<uint32_t>(to);
  };
  std::unordered_map<uint64_t, std::vector<int32_t>> third;
  for (Eigen::Index g = 0; g < T.rows(); ++g)
    for (int j = 0; j < 3; ++j) third[key(T(g, j), T(g, (j + 1) % 3))].push_back(T(g, (j + 2) % 3));
  for (Eigen::Index f = 0; f < T.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t w = decoded.opposite[static_cast<size_t>(3 * f + k)];
      if (w < 0) continue;
      const int32_t a = T(f, (k + 1) % 3), b = T(f, (k + 2) % 3);
      const auto it = third.find(key(b, a));
      const bool found = it != third.end() &&
                         std::find(it->second.begin(), it->second.end(), w) != it->second.end();
      EXPECT_TRUE(found) << "face " << f << " corner " << k;
    }
  // The coded faces, mapped back to input vertices, are the input's non-degenerate faces.
  std::vector<std::array<int32_t, 3>> expected, got;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const auto a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    if (a != b && b != c && a != c) expected.push_back(shapes::canonical_face(a, b, c));
  }
  auto src = [&](int32_t v) {
    return rt.closed.source[static_cast<size_t>(rt.coded.vertex_of[static_cast<size_t>(v)])];
  };
  for (Eigen::Index f = 0; f < rt.coded.faces.rows(); ++f)
    got.push_back(shapes::canonical_face(src(rt.coded.faces(f, 0)), src(rt.coded.faces(f, 1)),
                                         src(rt.coded.faces(f, 2))));
  std::sort(expected.begin(), expected.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected);
  return rt;
}

TEST(CodecConnectivity, ClosedSphere) {
  const TriMesh m = geodesic_sphere(40);
  const RoundTrip rt = round_trip(m);
  EXPECT_EQ(rt.coded.components, 1);
  EXPECT_EQ(rt.closed.dummy_vertices, 0);
  const double bpv = 8.0 * static_cast<double>(rt.bytes.size()) / static_cast<double>(m.V.rows());
  // A regular closed mesh costs well under the 3 bits per vertex of a plain label string.
  EXPECT_LT(bpv, 2.0) << rt.bytes.size() << " bytes for " << m.V.rows() << " vertices";
}

TEST(CodecConnectivity, SingleTriangle) {
  TriMesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  const RoundTrip rt = round_trip(m);
  EXPECT_EQ(rt.closed.dummy_vertices, 1);
}

TEST(CodecConnectivity, OpenGridAndCylinder) {
  const RoundTrip g = round_trip(grid(20));
  EXPECT_EQ(g.closed.dummy_vertices, 1);
  const RoundTrip c = round_trip(cylinder(1.0, 2.0, 24, 10));
  EXPECT_EQ(c.closed.dummy_vertices, 2);
}

TEST(CodecConnectivity, HigherGenusAndComponents) {
  const RoundTrip t = round_trip(torus(30, 12));
  EXPECT_EQ(t.closed.dummy_vertices, 0);
  const TriMesh two = concat(concat(torus(12, 8), geodesic_sphere(2)), grid(5));
  const RoundTrip rt = round_trip(two);
  EXPECT_EQ(rt.coded.components, 3);
  // Two tori glued side by side in one component: genus 2 needs merges too.
  TriMesh t2 = concat(torus(16, 8), torus(16, 8));
  const RoundTrip rt2 = round_trip(t2);
  EXPECT_EQ(rt2.coded.components, 2);
}

TEST(CodecConnectivity, NonManifoldInputIsCut) {
  // Three faces on one edge (a fin), a bow-tie vertex and a face of opposite orientation.
  TriMesh m;
  m.V.resize(9, 3);
  m.V.setRandom();
  m.F.resize(6, 3);
  m.F << 0, 1, 2,  //
      1, 0, 3,     //
      0, 1, 4,     // third face on edge 0-1
      2, 5, 6,     // bow-tie at vertex 2 (shares only the vertex)
      5, 7, 6,     //
      6, 7, 8;
  const RoundTrip rt = round_trip(m);
  EXPECT_GT(rt.closed.cut_edges, 0);
  EXPECT_GT(rt.closed.split_vertices, 0);
}

TEST(CodecConnectivity, DegenerateFacesDropped) {
  TriMesh m = geodesic_sphere(1);
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << 0, 0, 1;
  const RoundTrip rt = round_trip(m);
  EXPECT_EQ(rt.closed.dropped_faces, 1);
}

TEST(CodecConnectivity, EveryTruncationFailsCleanly) {
  const TriMesh m = concat(torus(10, 6), grid(4));
  const RoundTrip rt = round_trip(m);
  const detail::ConnectivityCounts counts{rt.closed.real_vertices, rt.closed.real_faces,
                                          rt.closed.dummy_vertices, rt.coded.components};
  int failures = 0;
  for (size_t n = 0; n < rt.bytes.size(); ++n) {
    std::vector<uint8_t> cut(rt.bytes.begin(), rt.bytes.begin() + static_cast<std::ptrdiff_t>(n));
    detail::RangeDecoder dec(cut);
    try {
      const Triangles t = detail::decode_connectivity(dec, counts).faces;
      // A prefix may still decode (the flush bytes carry little); it must then be the mesh.
      EXPECT_EQ(t, rt.coded.faces);
    } catch (const FormatError&) {
      ++failures;
    }
  }
  EXPECT_GT(failures, static_cast<int>(rt.bytes.size()) / 2);
}

TEST(CodecConnectivity, RandomBytesNeverCrash) {
  uint64_t state = 12345;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> bytes(64 + trial % 200);
    for (auto& b : bytes) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      b = static_cast<uint8_t>(state >> 56);
    }
    detail::RangeDecoder dec(bytes);
    try {
      detail::decode_connectivity(dec, {50, 90, 2, 3});
    } catch (const FormatError&) {
    }
  }
}

}  // namespace
}  // namespace asperity
