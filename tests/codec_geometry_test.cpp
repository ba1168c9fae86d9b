#include "codec/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <queue>
#include <random>
#include <utility>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "shapes.h"

namespace asperity::detail {
namespace {

// A mesh as the geometry coder sees it: faces in a traversal order (breadth-first over shared
// edges, as a connectivity decoder produces them), vertices numbered by first appearance, and
// positions in grid units of a `bits`-bit grid over the largest bounding-box side.
struct Coded {
  Triangles F;
  Positions U;
};

Coded decoding_order(const TriMesh& mesh, int bits, double offset = 0.0) {
  const auto nf = static_cast<int32_t>(mesh.F.rows());
  std::map<std::pair<int32_t, int32_t>, std::vector<int32_t>> edge_faces;
  for (int32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<int32_t> order;
  std::vector<char> seen(static_cast<size_t>(nf), 0);
  for (int32_t root = 0; root < nf; ++root) {
    if (seen[static_cast<size_t>(root)]) continue;
    std::queue<int32_t> queue;
    queue.push(root);
    seen[static_cast<size_t>(root)] = 1;
    while (!queue.empty()) {
      const int32_t f = queue.front();
      queue.pop();
      order.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int32_t a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
        for (const int32_t g : edge_faces[{std::min(a, b), std::max(a, b)}])
          if (!seen[static_cast<size_t>(g)]) {
            seen[static_cast<size_t>(g)] = 1;
            queue.push(g);
          }
      }
    }
  }
  std::vector<int32_t> label(static_cast<size_t>(mesh.V.rows()), -1);
  Coded c;
  c.F.resize(nf, 3);
  int32_t next = 0;
  std::vector<int32_t> source;
  for (int32_t i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k) {
      const int32_t u = mesh.F(order[static_cast<size_t>(i)], k);
      if (label[static_cast<size_t>(u)] < 0) {
        label[static_cast<size_t>(u)] = next++;
        source.push_back(u);
      }
      c.F(i, k) = label[static_cast<size_t>(u)];
    }
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff();
  const double L = (mesh.V.colwise().maxCoeff() - lo).maxCoeff();
  const double unit = L / std::ldexp(1.0, bits);
  c.U.resize(next, 3);
  for (int32_t v = 0; v < next; ++v)
    for (int x = 0; x < 3; ++x)
      c.U(v, x) = (mesh.V(source[static_cast<size_t>(v)], x) - lo(x)) / unit - offset;
  return c;
}

struct Encoded {
  IntPositions Q;
  std::vector<uint8_t> geom, side;
};

Encoded encode(const Coded& c, const std::vector<uint8_t>& level, const GeometryParams& params) {
  RangeEncoder geom, side;
  Encoded e;
  e.Q = encode_geometry(c.F, c.U, level, params, geom, side);
  e.geom = geom.finish();
  e.side = side.finish();
  return e;
}

IntPositions decode(const Coded& c, const Encoded& e, const GeometryParams& params,
                    std::vector<uint8_t>* levels = nullptr) {
  RangeDecoder geom(e.geom), side(e.side);
  return decode_geometry(c.F, static_cast<int32_t>(c.U.rows()), params, geom, side, levels);
}

GeometryParams make_params(std::vector<int32_t> steps,
                           Predictor predictor = Predictor::Parallelogram) {
  GeometryParams p;
  p.steps = std::move(steps);
  p.predictor = predictor;
  return p;
}

std::vector<uint8_t> random_levels(Eigen::Index n, int num_levels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> level(static_cast<size_t>(n));
  for (auto& l : level) l = static_cast<uint8_t>(rng() % static_cast<uint32_t>(num_levels));
  return level;
}

// Round trip, level map, error bound and grid membership.
void expect_round_trip(const Coded& c, const std::vector<uint8_t>& level,
                       const GeometryParams& params) {
  const Encoded e = encode(c, level, params);
  std::vector<uint8_t> decoded_levels;
  const IntPositions Q = decode(c, e, params, &decoded_levels);
  ASSERT_EQ(Q.rows(), c.U.rows());
  EXPECT_TRUE(Q == e.Q);
  if (params.steps.size() > 1) {
    EXPECT_EQ(decoded_levels, level);
  }
  for (Eigen::Index v = 0; v < Q.rows(); ++v) {
    const int32_t s = params.steps[level[static_cast<size_t>(v)]];
    for (int x = 0; x < 3; ++x) {
      ASSERT_LE(std::abs(Q(v, x) - c.U(v, x)), 0.5 * s + 1e-9) << v << " " << x;
      ASSERT_EQ(Q(v, x) % s, 0) << v << " " << x;
    }
  }
}

TEST(CodecGeometry, RoundTripStaticBothPredictors) {
  const Coded c = decoding_order(shapes::geodesic_sphere(12), 11);
  const std::vector<uint8_t> level(static_cast<size_t>(c.U.rows()), 0);
  for (const Predictor p : {Predictor::Parallelogram, Predictor::Previous})
    expect_round_trip(c, level, make_params({1}, p));
  // A static coarse step that is not 1, and an odd one.
  expect_round_trip(c, level, make_params({4}));
  expect_round_trip(c, level, make_params({3}));
}

TEST(CodecGeometry, RoundTripTwoLevelsRandomAndSpatial) {
  const Coded c = decoding_order(shapes::geodesic_sphere(12), 11);
  const auto random = random_levels(c.U.rows(), 2, 7);
  std::vector<uint8_t> spatial(static_cast<size_t>(c.U.rows()));
  for (Eigen::Index v = 0; v < c.U.rows(); ++v)
    spatial[static_cast<size_t>(v)] = c.U(v, 2) > 1024.0 ? 1 : 0;
  for (const Predictor p : {Predictor::Parallelogram, Predictor::Previous}) {
    expect_round_trip(c, random, make_params({1, 4}, p));
    expect_round_trip(c, spatial, make_params({1, 4}, p));
  }
}

TEST(CodecGeometry, RoundTripFiveLevels) {
  const Coded c = decoding_order(shapes::cylinder(1.0, 3.0, 40, 30), 12);
  const auto level = random_levels(c.U.rows(), 5, 11);
  for (const Predictor p : {Predictor::Parallelogram, Predictor::Previous}) {
    expect_round_trip(c, level, make_params({1, 2, 4, 8, 16}, p));
    expect_round_trip(c, level, make_params({1, 3, 5, 7, 12}, p));  // odd steps round too
  }
}

TEST(CodecGeometry, RoundTripNegativeCoordinatesAndSeveralComponents) {
  // Centred coordinates exercise the floor divisions on negative values.
  TriMesh two = shapes::geodesic_sphere(6);
  const TriMesh other = shapes::transformed(shapes::grid(9), Eigen::Vector3d::UnitX(), 0.3,
                                            Eigen::Vector3d(2.0, 0.5, -1.0));
  const Eigen::Index nv = two.V.rows(), nf = two.F.rows();
  two.V.conservativeResize(nv + other.V.rows(), 3);
  two.V.bottomRows(other.V.rows()) = other.V;
  two.F.conservativeResize(nf + other.F.rows(), 3);
  two.F.bottomRows(other.F.rows()) = other.F.array() + static_cast<int32_t>(nv);
  const Coded c = decoding_order(two, 14, 8192.3);
  ASSERT_LT(c.U.minCoeff(), -8000.0);
  const auto level = random_levels(c.U.rows(), 3, 5);
  for (const Predictor p : {Predictor::Parallelogram, Predictor::Previous}) {
    expect_round_trip(c, level, make_params({1, 2, 6}, p));
    expect_round_trip(c, std::vector<uint8_t>(static_cast<size_t>(c.U.rows()), 0),
                      make_params({1}, p));
  }
}

TEST(CodecGeometry, QuantizationDoesNotDependOnPredictionOrNeighbours) {
  // Every vertex is on the global grid of its own step: the same position with the same step
  // gives the same integer whatever the predictor or the other vertices' levels.
  const Coded c = decoding_order(shapes::geodesic_sphere(8), 11);
  const auto a = random_levels(c.U.rows(), 2, 1), b = random_levels(c.U.rows(), 2, 2);
  const Encoded ea = encode(c, a, make_params({1, 4})),
                eb = encode(c, b, make_params({1, 4}, Predictor::Previous));
  for (Eigen::Index v = 0; v < c.U.rows(); ++v)
    if (a[static_cast<size_t>(v)] == b[static_cast<size_t>(v)]) {
      EXPECT_TRUE(ea.Q.row(v) == eb.Q.row(v)) << v;
    }
}

TEST(CodecGeometry, Deterministic) {
  const Coded c = decoding_order(shapes::geodesic_sphere(10), 11);
  const auto level = random_levels(c.U.rows(), 2, 3);
  const Encoded a = encode(c, level, make_params({1, 4})),
                b = encode(c, level, make_params({1, 4}));
  EXPECT_EQ(a.geom, b.geom);
  EXPECT_EQ(a.side, b.side);
}

struct Sizes {
  size_t geom = 0, side = 0;
};

Sizes sizes(const Coded& c, const std::vector<uint8_t>& level, const GeometryParams& params) {
  const Encoded e = encode(c, level, params);
  return {e.geom.size(), params.steps.size() > 1 ? e.side.size() : 0};
}

double bpv(size_t bytes, const Coded& c) {
  return 8.0 * static_cast<double>(bytes) / static_cast<double>(c.U.rows());
}

TEST(CodecGeometry, ParallelogramBeatsPreviousOnSmoothShapes) {
  struct Case {
    const char* name;
    TriMesh mesh;
  };
  const Case cases[] = {{"sphere-n32", shapes::geodesic_sphere(32)},
                        {"cylinder", shapes::cylinder(1.0, 4.0, 96, 100)},
                        {"grid-n90", shapes::grid(90)}};
  for (const auto& k : cases) {
    const Coded c = decoding_order(k.mesh, 11);
    const std::vector<uint8_t> level(static_cast<size_t>(c.U.rows()), 0);
    const Sizes para = sizes(c, level, make_params({1}));
    const Sizes prev = sizes(c, level, make_params({1}, Predictor::Previous));
    std::printf(
        "[ geometry ] %-10s V=%6ld 11 bits: parallelogram %7zu B (%.2f bpv), previous "
        "%7zu B (%.2f bpv)\n",
        k.name, static_cast<long>(c.U.rows()), para.geom, bpv(para.geom, c), prev.geom,
        bpv(prev.geom, c));
    EXPECT_LT(para.geom, prev.geom) << k.name;
  }
}

// Sizes for the report (the magnitude-context choice in geometry.cpp was made with these).
TEST(CodecGeometry, ContextStatistics) {
  TriMesh bumpy = shapes::geodesic_sphere(40);
  shapes::displace(
      bumpy, 0.03, shapes::bump_field(0.2, 9),
      [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d&) { return true; });
  TriMesh noisy = shapes::geodesic_sphere(40);
  shapes::jitter(noisy, 0.002, 4);
  struct Case {
    const char* name;
    TriMesh mesh;
  };
  const Case cases[] = {{"sphere", shapes::geodesic_sphere(40)},
                        {"bumpy", std::move(bumpy)},
                        {"noisy", std::move(noisy)}};
  for (const auto& k : cases) {
    const Coded c = decoding_order(k.mesh, 11);
    const std::vector<uint8_t> one(static_cast<size_t>(c.U.rows()), 0);
    std::vector<uint8_t> spatial(static_cast<size_t>(c.U.rows()));
    for (Eigen::Index v = 0; v < c.U.rows(); ++v)
      spatial[static_cast<size_t>(v)] = c.U(v, 0) > 1024.0 ? 1 : 0;
    const Sizes s11 = sizes(c, one, make_params({1}));
    const Sizes s119 = sizes(c, spatial, make_params({1, 4}));
    const Sizes prev = sizes(c, one, make_params({1}, Predictor::Previous));
    std::printf(
        "[ geometry ] %-7s V=%6ld static-11 %7zu B (%.2f bpv) | 11/9 half %7zu B + side "
        "%zu B (%.2f bpv) | previous %7zu B (%.2f bpv)\n",
        k.name, static_cast<long>(c.U.rows()), s11.geom, bpv(s11.geom, c), s119.geom, s119.side,
        bpv(s119.geom + s119.side, c), prev.geom, bpv(prev.geom, c));
    EXPECT_LT(s119.geom, s11.geom);
  }
}

// The real meshes of the shared data set, when present (sizes for the report).
TEST(CodecGeometry, RealMeshStatistics) {
  const std::string dir = std::string(ASPERITY_SHARED_DIR) + "/data/meshes/";
  int found = 0;
  for (const char* name : {"lion_head_39k.obj", "armadillo_40k.obj", "bunny_bun_zipper_36k.ply",
                           "venus_50k.off", "fandisk_6k.obj"}) {
    std::string path = dir;
    path += name;
    TriMesh mesh;
    try {
      mesh = read_mesh(path);
    } catch (const std::exception&) {
      continue;
    }
    ++found;
    const Coded c = decoding_order(mesh, 11);
    const std::vector<uint8_t> one(static_cast<size_t>(c.U.rows()), 0);
    const Sizes s11 = sizes(c, one, make_params({1}));
    const Sizes s10 = sizes(c, one, make_params({2}));
    const Sizes prev = sizes(c, one, make_params({1}, Predictor::Previous));
    std::printf(
        "[ geometry ] %-26s V=%6ld 11 bits %7zu B (%.2f bpv) | 10 bits %7zu B (%.2f "
        "bpv) | previous-11 %7zu B (%.2f bpv)\n",
        name, static_cast<long>(c.U.rows()), s11.geom, bpv(s11.geom, c), s10.geom, bpv(s10.geom, c),
        prev.geom, bpv(prev.geom, c));
    EXPECT_LT(s10.geom, s11.geom);
    EXPECT_LT(s11.geom, prev.geom);
  }
  if (found == 0) GTEST_SKIP() << "no mesh in " << dir;
}

// Either a FormatError or a decode; never a crash (the sanitizer build checks for UB).
void decode_or_format_error(const Coded& c, std::span<const uint8_t> geom,
                            std::span<const uint8_t> side, const GeometryParams& params,
                            int* errors) {
  try {
    RangeDecoder g(geom), s(side);
    std::vector<uint8_t> levels;
    const IntPositions Q =
        decode_geometry(c.F, static_cast<int32_t>(c.U.rows()), params, g, s, &levels);
    EXPECT_EQ(Q.rows(), c.U.rows());
    for (const uint8_t l : levels) EXPECT_LT(l, params.steps.size());
  } catch (const FormatError&) {
    ++*errors;
  }
}

TEST(CodecGeometry, EveryTruncationFailsCleanly) {
  const Coded c = decoding_order(shapes::geodesic_sphere(5), 11);
  const GeometryParams params = make_params({1, 4, 9});
  const Encoded e = encode(c, random_levels(c.U.rows(), 3, 8), params);
  // Each prefix is copied into a fresh allocation of exactly its size, so that ASan sees any
  // read past the cut (a span of the whole buffer would hide it).
  auto prefix = [](const std::vector<uint8_t>& b, size_t n) {
    return std::vector<uint8_t>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
  };
  int errors = 0;
  for (size_t n = 0; n < e.geom.size(); ++n)
    decode_or_format_error(c, prefix(e.geom, n), e.side, params, &errors);
  // Only the last flush bytes may go without the decoder noticing.
  EXPECT_GE(errors, static_cast<int>(e.geom.size()) - 5);
  errors = 0;
  for (size_t n = 0; n < e.side.size(); ++n)
    decode_or_format_error(c, e.geom, prefix(e.side, n), params, &errors);
  EXPECT_GE(errors, static_cast<int>(e.side.size()) - 5);
}

TEST(CodecGeometry, RandomCorruptionFailsCleanly) {
  const Coded c = decoding_order(shapes::geodesic_sphere(5), 11);
  const GeometryParams params = make_params({1, 4});
  const Encoded e = encode(c, random_levels(c.U.rows(), 2, 8), params);
  std::mt19937 rng(1);
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> g = e.geom, s = e.side;
    auto& target = trial % 3 == 0 ? s : g;
    for (int k = 0; k < 1 + trial % 4; ++k)
      target[rng() % target.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    decode_or_format_error(c, g, s, params, &errors);
  }
  // Garbage residuals of any size, including all 0xFF bytes.
  std::vector<uint8_t> ff(e.geom.size(), 0xFF);
  decode_or_format_error(c, ff, ff, params, &errors);
  decode_or_format_error(c, ff, ff, make_params({1}), &errors);
  EXPECT_GT(errors, 0);
}

TEST(CodecGeometry, InvalidParamsAndIndices) {
  const Coded c = decoding_order(shapes::geodesic_sphere(3), 11);
  const std::vector<uint8_t> level(static_cast<size_t>(c.U.rows()), 0);
  const Encoded e = encode(c, level, make_params({1}));
  const auto nv = static_cast<int32_t>(c.U.rows());
  auto dec = [&](const Triangles& F, int32_t n, const GeometryParams& p) {
    RangeDecoder g(e.geom), s(e.side);
    return decode_geometry(F, n, p, g, s);
  };
  for (const auto& steps : std::vector<std::vector<int32_t>>{
           {}, {0}, {2, 2}, {4, 1}, std::vector<int32_t>(17, 1), {1, 1 << 26}})
    EXPECT_THROW(dec(c.F, nv, make_params(steps)), FormatError);
  EXPECT_THROW(dec(c.F, -1, make_params({1})), FormatError);
  EXPECT_THROW(dec(c.F, static_cast<int32_t>(3 * c.F.rows() + 1), make_params({1})), FormatError);
  Triangles bad = c.F;
  bad(3, 1) = nv;
  EXPECT_THROW(dec(bad, nv, make_params({1})), FormatError);
  bad(3, 1) = -1;
  EXPECT_THROW(dec(bad, nv, make_params({1})), FormatError);

  RangeEncoder g, s;
  EXPECT_THROW(encode_geometry(c.F, c.U, level, make_params({}), g, s), InvalidInput);
  const std::vector<uint8_t> high(level.size(), 2);
  EXPECT_THROW(encode_geometry(c.F, c.U, high, make_params({1, 2}), g, s), InvalidInput);
  EXPECT_THROW(encode_geometry(c.F, c.U, std::span(level).first(3), make_params({1}), g, s),
               InvalidInput);
  Positions far = c.U;
  far(2, 0) = 1e9;
  EXPECT_THROW(encode_geometry(c.F, far, level, make_params({1}), g, s), InvalidInput);
  far(2, 0) = std::nan("");
  EXPECT_THROW(encode_geometry(c.F, far, level, make_params({1}), g, s), InvalidInput);
}

TEST(CodecGeometry, EmptyAndSingleTriangle) {
  Coded empty;
  empty.F.resize(0, 3);
  empty.U.resize(0, 3);
  const Encoded e = encode(empty, {}, make_params({1}));
  EXPECT_EQ(decode(empty, e, make_params({1})).rows(), 0);
  Coded tri;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  tri.U.resize(3, 3);
  tri.U << 0.4, 10.6, -3.5, 100, 7, 7, -2000.5, 3.49, 0;
  expect_round_trip(tri, {0, 1, 0}, make_params({1, 5}));
  expect_round_trip(tri, {0, 0, 0}, make_params({1}));
  // Degenerate and doubly used faces (the caller drops them, but nothing may break).
  Coded odd;
  odd.F.resize(4, 3);
  odd.F << 0, 1, 2, 2, 1, 3, 3, 3, 1, 2, 1, 3;
  odd.U.resize(4, 3);
  odd.U << 0, 0, 0, 10, 0, 0, 0, 10, 0, 10, 10, 1;
  expect_round_trip(odd, {0, 1, 1, 0}, make_params({1, 2}));
}

}  // namespace
}  // namespace asperity::detail
