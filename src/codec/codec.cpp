// The container of the mesh codec (docs/bitstream.md): header, three range-coded streams
// (connectivity, side information, geometry) and a CRC-32; and the per-vertex quantization
// steps of the three modes.

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "asperity/codec/codec.h"
#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/classes.h"
#include "asperity/roughness/roughness.h"
#include "codec/connectivity.h"
#include "codec/geometry.h"

namespace asperity {
namespace {

constexpr std::array<uint8_t, 4> kMagic = {'A', 'S', 'P', 'M'};
constexpr uint8_t kVersion = 1;
constexpr int kMaxLevels = 16;
// Continuous mode: two levels per bit (steps 2^(j/2) of the smooth step, rounded), on a grid
// four times finer than the smooth step so that the steps are integers (4, 6, 8, 11, 16...).
constexpr int kContinuousLevelsPerBit = 2;
constexpr int kContinuousExtraBits = 2;

constexpr std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

// CRC-32 (IEEE 802.3, the zlib/PNG polynomial).
uint32_t crc32(std::span<const uint8_t> bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (const uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

class Writer {
 public:
  void u8(uint8_t v) { out.push_back(v); }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    const auto bits = std::bit_cast<uint64_t>(v);
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<uint8_t>(bits >> (8 * i)));
  }
  void bytes(std::span<const uint8_t> b) { out.insert(out.end(), b.begin(), b.end()); }
  std::vector<uint8_t> out;
};

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> b) : b_(b) {}
  uint8_t u8() {
    need(1);
    return b_[pos_++];
  }
  uint32_t u32() {
    need(4);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(b_[pos_++]) << (8 * i);
    return v;
  }
  double f64() {
    need(8);
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(b_[pos_++]) << (8 * i);
    return std::bit_cast<double>(v);
  }
  size_t pos() const { return pos_; }

 private:
  void need(size_t n) {
    if (b_.size() - pos_ < n) throw FormatError("asperity stream: truncated header");
  }
  std::span<const uint8_t> b_;
  size_t pos_ = 0;
};

[[noreturn]] void bad(const char* what) {
  std::string msg = "asperity stream: ";
  msg += what;
  throw FormatError(msg);
}

// The step table of a mode, in grid units, and the grid exponent.
std::vector<int32_t> step_table(const CodecOptions& o, int* unit_bits) {
  const int drop = o.bits - o.rough_bits;
  switch (o.mode) {
    case QuantizationMode::Static:
      *unit_bits = o.bits;
      return {1};
    case QuantizationMode::TwoLevel:
      *unit_bits = o.bits;
      if (drop == 0) return {1};
      return {1, 1 << drop};
    case QuantizationMode::Continuous: {
      *unit_bits = o.bits + kContinuousExtraBits;
      std::vector<int32_t> steps;
      const int base = 1 << kContinuousExtraBits;
      for (int j = 0; j <= kContinuousLevelsPerBit * drop; ++j)
        steps.push_back(static_cast<int32_t>(
            std::lround(base * std::exp2(static_cast<double>(j) / kContinuousLevelsPerBit))));
      return steps;
    }
  }
  return {1};
}

// Per-vertex level (index into the step table) of a mode.
std::vector<uint8_t> levels_for(const TriMesh& mesh, const PreparedMesh* prepared,
                                std::span<const double> roughness, const CodecOptions& o,
                                size_t level_count) {
  const auto n = static_cast<size_t>(mesh.V.rows());
  std::vector<uint8_t> level(n, 0);
  if (level_count == 1) return level;
  if (roughness.size() != n) throw InvalidInput("codec: roughness must have one value per vertex");
  if (o.mode == QuantizationMode::TwoLevel) {
    const TwoClasses c = prepared ? mrf_two_classes(*prepared, roughness, {.beta = o.mrf_beta})
                                  : mrf_two_classes(mesh, roughness, {.beta = o.mrf_beta});
    for (size_t v = 0; v < n; ++v) level[v] = c.rough[v];
    return level;
  }
  // Continuous: masking model. The roughness is first averaged over the 1-ring twice (the
  // raw map is noisy at the scale of an edge, and a noisy level map costs side information).
  // Between the centres R_s and R_r of the smooth and rough 2-means classes, the step's
  // exponent grows linearly with the roughness, (bits - rough_bits) t^gamma with
  // t = (R - R_s) / (R_r - R_s) clamped to [0, 1], rounded to the nearest half bit: regions as
  // smooth as the smooth class keep the smooth step, regions as rough as the rough class get
  // the coarsest, and the transition is gradual instead of the two-level mode's cut at the
  // midpoint. Variants measured before this choice are in docs/compression.md.
  std::vector<double> r(roughness.begin(), roughness.end());
  {
    // In input order, as the sums below run: a prepared mesh's, renumbered, else built.
    const Adjacency adj = prepared ? input_order_adjacency(*prepared) : build_adjacency(mesh);
    std::vector<double> tmp(n);
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t v = 0; v < n; ++v) {
        double sum = r[v];
        const auto nb = adj.neighbors_of(static_cast<int32_t>(v));
        for (const int32_t w : nb) sum += r[static_cast<size_t>(w)];
        tmp[v] = sum / static_cast<double>(nb.size() + 1);
      }
      r.swap(tmp);
    }
  }
  const TwoClasses c = two_means(r);
  const double span = c.rough_centre - c.smooth_centre;
  if (!(span > 0)) return level;
  const int top = static_cast<int>(level_count) - 1;
  for (size_t v = 0; v < n; ++v) {
    const double t = std::clamp((r[v] - c.smooth_centre) / span, 0.0, 1.0);
    const int j = static_cast<int>(std::floor(std::pow(t, o.masking_exponent) * top + 0.5));
    level[v] = static_cast<uint8_t>(std::clamp(j, 0, top));
  }
  return level;
}

constexpr std::pair<std::string_view, QuantizationMode> kModeNames[] = {
    {"static", QuantizationMode::Static},
    {"two-level", QuantizationMode::TwoLevel},
    {"continuous", QuantizationMode::Continuous}};
constexpr std::pair<std::string_view, Predictor> kPredictorNames[] = {
    {"parallelogram", Predictor::Parallelogram}, {"previous", Predictor::Previous}};

struct Grid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double L = 1;
  int unit_bits = 0;
  double unit() const { return L / std::exp2(unit_bits); }
  // Grid coordinate q of axis k in input units: the decoder's output and, in the encoder, the
  // reconstruction its error report measures.
  double coordinate(int k, int32_t q, double unit, double centre) const {
    return origin[k] + (q + centre) * unit;
  }
};

}  // namespace

std::span<const std::pair<std::string_view, QuantizationMode>> mode_names() {
  return kModeNames;
}
std::span<const std::pair<std::string_view, Predictor>> predictor_names() {
  return kPredictorNames;
}
std::string mode_name(QuantizationMode mode) {
  return std::string(name_of(mode));
}
std::string predictor_name(Predictor predictor) {
  return std::string(name_of(predictor));
}
std::string setting_label(const CodecOptions& o) {
  std::string s = mode_name(o.mode) + " " + std::to_string(o.bits);
  if (o.mode != QuantizationMode::Static) s += "/" + std::to_string(o.rough_bits);
  return s;
}

void require_codec_fits(int64_t vertices, int64_t faces) {
  if (vertices > kMaxCodecCount || faces > kMaxCodecFaces)
    throw InvalidInput("mesh too large for the codec: " + std::to_string(vertices) + " vertices, " +
                       std::to_string(faces) + " faces (at most " + std::to_string(kMaxCodecCount) +
                       " vertices and " + std::to_string(kMaxCodecFaces) + " faces)");
}

namespace {

// encode_mesh, with the box and the roughness's adjacency of `prepared` when it is given
// (then prepared->mesh is `mesh`, already checked).
std::vector<uint8_t> encode(const TriMesh& mesh, const PreparedMesh* prepared,
                            const CodecOptions& options, CodecReport* report) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  validate(options);
  if (!prepared && mesh.F.rows() > 0) require_valid(mesh);
  CodecReport local;
  CodecReport& rep = report ? *report : local;
  rep = CodecReport{};
  rep.input_vertices = mesh.V.rows();
  rep.input_faces = mesh.F.rows();
  {
    const std::vector<uint8_t> used = referenced_mask(mesh);
    rep.referenced_vertices = static_cast<int64_t>(std::count(used.begin(), used.end(), 1));
  }
  require_codec_fits(rep.referenced_vertices, rep.input_faces);

  int unit_bits = 0;
  const std::vector<int32_t> table = step_table(options, &unit_bits);
  std::vector<uint8_t> level(static_cast<size_t>(mesh.V.rows()), 0);
  if (table.size() > 1 && mesh.F.rows() > 0) {
    const auto tr = clock::now();
    RoughnessOptions ro;
    ro.scale = options.scale;
    ro.threads = options.threads;  // the loops take it; the process setting is not touched
    const Roughness r = prepared ? compute_roughness(*prepared, ro) : compute_roughness(mesh, ro);
    level = levels_for(mesh, prepared, span_of(r.roughness), options, table.size());
    rep.seconds_roughness = seconds_since(tr);
  }

  const detail::ClosedMesh closed = detail::close_mesh(mesh.F, mesh.V.rows());
  detail::RangeEncoder conn_enc, side_enc, geom_enc;
  const detail::CodedConnectivity coded = detail::encode_connectivity(closed, conn_enc);
  const auto nv = static_cast<int32_t>(coded.vertex_of.size());
  if (nv > kMaxCodecCount || coded.faces.rows() > kMaxCodecCount)
    throw InvalidInput("mesh too large for the codec once its holes are closed: " +
                       std::to_string(nv) + " vertices, " + std::to_string(coded.faces.rows()) +
                       " faces (a stream holds at most " + std::to_string(kMaxCodecCount) + ")");

  Grid grid;
  grid.unit_bits = unit_bits;
  if (nv > 0) {
    const BoundingBox box = prepared ? prepared->report.bbox : bounding_box(mesh);
    grid.origin = box.min;
    grid.L = box.max_side();
  }
  const double unit = grid.unit(), centre = 0.5 * table[0];
  Positions U(nv, 3);
  std::vector<uint8_t> coded_level(static_cast<size_t>(nv));
  rep.source_vertex.resize(static_cast<size_t>(nv));
  for (int32_t i = 0; i < nv; ++i) {
    const int32_t src = closed.source[static_cast<size_t>(coded.vertex_of[static_cast<size_t>(i)])];
    rep.source_vertex[static_cast<size_t>(i)] = src;
    coded_level[static_cast<size_t>(i)] = level[static_cast<size_t>(src)];
    for (int k = 0; k < 3; ++k) U(i, k) = (mesh.V(src, k) - grid.origin[k]) / unit - centre;
  }
  const detail::GeometryParams params{options.predictor, table};
  const detail::IntPositions Q = detail::encode_geometry(coded.faces, U, coded_level, params,
                                                         geom_enc, side_enc, coded.opposite);

  const std::vector<uint8_t> conn = conn_enc.finish();
  const std::vector<uint8_t> side = table.size() > 1 ? side_enc.finish() : std::vector<uint8_t>{};
  const std::vector<uint8_t> geom = geom_enc.finish();

  Writer w;
  w.bytes(kMagic);
  w.u8(kVersion);
  w.u8(static_cast<uint8_t>(options.mode));
  w.u8(static_cast<uint8_t>(options.predictor));
  w.u8(static_cast<uint8_t>(options.bits));
  // Static streams store rough_bits = bits (the option is unused there).
  w.u8(static_cast<uint8_t>(options.mode == QuantizationMode::Static ? options.bits
                                                                     : options.rough_bits));
  w.u8(static_cast<uint8_t>(unit_bits));
  w.u8(static_cast<uint8_t>(table.size()));
  w.u8(0);
  for (const int32_t s : table) w.u32(static_cast<uint32_t>(s));
  for (int k = 0; k < 3; ++k) w.f64(grid.origin[k]);
  w.f64(grid.L);
  w.u32(static_cast<uint32_t>(nv));
  w.u32(static_cast<uint32_t>(coded.faces.rows()));
  w.u32(static_cast<uint32_t>(closed.dummy_vertices));
  w.u32(static_cast<uint32_t>(coded.components));
  w.u32(static_cast<uint32_t>(conn.size()));
  w.u32(static_cast<uint32_t>(side.size()));
  w.u32(static_cast<uint32_t>(geom.size()));
  rep.bytes_header = static_cast<int64_t>(w.out.size()) + 4;
  w.bytes(conn);
  w.bytes(side);
  w.bytes(geom);
  w.u32(crc32(w.out));

  // Report: errors of the reconstruction against the input, in units of L.
  rep.vertices = nv;
  rep.faces = coded.faces.rows();
  rep.dropped_faces = closed.dropped_faces;
  rep.cut_edges = closed.cut_edges;
  rep.split_vertices = closed.split_vertices;
  rep.components = coded.components;
  rep.boundary_loops = closed.dummy_vertices;
  {
    const std::vector<uint8_t> used =
        index_mask(closed.source, static_cast<size_t>(mesh.V.rows()));  // vertices coded
    rep.dropped_vertices =
        mesh.V.rows() - static_cast<int64_t>(std::count(used.begin(), used.end(), uint8_t{1}));
  }
  rep.bytes = static_cast<int64_t>(w.out.size());
  rep.bytes_connectivity = static_cast<int64_t>(conn.size());
  rep.bytes_side_info = static_cast<int64_t>(side.size());
  rep.bytes_geometry = static_cast<int64_t>(geom.size());
  rep.step.resize(static_cast<size_t>(nv));
  double sum_sq = 0;
  for (int32_t i = 0; i < nv; ++i) {
    const int32_t src = rep.source_vertex[static_cast<size_t>(i)];
    const int32_t s = table[coded_level[static_cast<size_t>(i)]];
    rep.step[static_cast<size_t>(i)] = s * unit / grid.L;
    if (coded_level[static_cast<size_t>(i)] > 0) ++rep.coarse_vertices;
    // Each difference divided by L before it is squared: at 1e+-300 input units the squares
    // would overflow (inf) or underflow; in L they are the same at any scale.
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double x = (grid.coordinate(k, Q(i, k), unit, centre) - mesh.V(src, k)) / grid.L;
      d2 += x * x;
    }
    sum_sq += d2;
    rep.max_error = std::max(rep.max_error, std::sqrt(d2));
  }
  if (nv > 0) rep.rms_error = std::sqrt(sum_sq / nv);
  rep.seconds_encode = seconds_since(t0);
  return std::move(w.out);
}

}  // namespace

std::vector<uint8_t> encode_mesh(const TriMesh& mesh, const CodecOptions& options,
                                 CodecReport* report) {
  return encode(mesh, nullptr, options, report);
}

std::vector<uint8_t> encode_mesh(const PreparedMesh& mesh, const CodecOptions& options,
                                 CodecReport* report) {
  return encode(mesh.mesh, &mesh, options, report);
}

TriMesh decode_mesh(std::span<const uint8_t> bytes, const DecodeOptions& options) {
  if (bytes.size() < 4 || !std::equal(kMagic.begin(), kMagic.end(), bytes.begin()))
    bad("not an asperity mesh stream (bad magic)");
  Reader r(bytes);
  for (int i = 0; i < 4; ++i) r.u8();
  const uint8_t version = r.u8();
  if (version != kVersion) bad("unsupported version");
  const uint8_t mode = r.u8(), predictor = r.u8(), bits = r.u8(), rough_bits = r.u8();
  const uint8_t unit_bits = r.u8(), level_count = r.u8();
  r.u8();
  if (mode > 2) bad("unknown quantization mode");
  if (predictor > 1) bad("unknown predictor");
  if (bits < 4 || bits > 20 || rough_bits < 2 || rough_bits > bits) bad("invalid precision");
  if (unit_bits < bits || unit_bits > bits + kContinuousExtraBits) bad("invalid grid");
  if (level_count < 1 || level_count > kMaxLevels) bad("invalid number of levels");
  std::vector<int32_t> table(level_count);
  for (auto& s : table) {
    const uint32_t v = r.u32();
    if (v < 1 || v > (1u << 24)) bad("invalid step");
    s = static_cast<int32_t>(v);
  }
  for (size_t i = 1; i < table.size(); ++i)
    if (table[i] <= table[i - 1]) bad("steps not increasing");
  Grid grid;
  grid.unit_bits = unit_bits;
  for (int k = 0; k < 3; ++k) grid.origin[k] = r.f64();
  grid.L = r.f64();
  if (!grid.origin.allFinite() || !std::isfinite(grid.L) || !(grid.L > 0)) bad("invalid grid");
  const uint32_t nv = r.u32(), nf = r.u32(), nd = r.u32(), nc = r.u32();
  const uint32_t len_conn = r.u32(), len_side = r.u32(), len_geom = r.u32();
  if (nv > kMaxCodecCount || nf > kMaxCodecCount || nd > kMaxCodecCount || nc > nf)
    bad("invalid counts");
  if (nv > 3 * static_cast<uint64_t>(nf)) bad("more vertices than the faces can hold");
  const uint64_t payload = static_cast<uint64_t>(len_conn) + len_side + len_geom;
  const uint64_t expected = r.pos() + payload + 4;
  if (bytes.size() < expected) bad("truncated");
  if (bytes.size() > expected) bad("trailing bytes after the stream");
  if (options.verify_checksum) {
    const auto body = bytes.first(bytes.size() - 4);
    const auto tail = bytes.last(4);
    const uint32_t stored = static_cast<uint32_t>(tail[0]) | static_cast<uint32_t>(tail[1]) << 8 |
                            static_cast<uint32_t>(tail[2]) << 16 |
                            static_cast<uint32_t>(tail[3]) << 24;
    if (crc32(body) != stored) bad("checksum mismatch (corrupt data)");
  }
  // A highly compressible stream can still hold at most a few thousand symbols per byte;
  // refusing counts beyond that bounds what a forged header can make the decoder allocate.
  if (static_cast<uint64_t>(nf) > 4096 * (payload + 1)) bad("counts too large for the stream");
  // Tighter for the vertices: each one costs the geometry stream at least three bucket
  // symbols of IntModel (52-symbol adaptive model whose counts stay >= 1 with a total of at
  // most 65535, so its likeliest symbol has probability <= 1 - 51/65535: >= 0.001123 bits
  // each), and the decoder fails once it needs more than 4 bytes past the end. So len_geom
  // bytes carry at most 8 (len_geom + 5) / 0.00337 < 2400 (len_geom + 8) vertices.
  if (static_cast<uint64_t>(nv) > 2400 * (static_cast<uint64_t>(len_geom) + 8))
    bad(("declares " + std::to_string(nv) + " vertices, more than its " + std::to_string(len_geom) +
         "-byte geometry stream can encode")
            .c_str());
  if (options.max_vertices > 0 && (nv > static_cast<uint64_t>(options.max_vertices) ||
                                   nf > 2 * static_cast<uint64_t>(options.max_vertices) + 65536))
    bad(("declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
         " faces, beyond the limit of " + std::to_string(options.max_vertices) +
         " vertices (--max-vertices)")
            .c_str());

  const size_t start = r.pos();
  const auto conn = bytes.subspan(start, len_conn);
  const auto side = bytes.subspan(start + len_conn, len_side);
  const auto geom = bytes.subspan(start + len_conn + len_side, len_geom);
  detail::RangeDecoder conn_dec(conn), side_dec(side), geom_dec(geom);
  const detail::ConnectivityCounts counts{static_cast<int32_t>(nv), static_cast<int32_t>(nf),
                                          static_cast<int32_t>(nd), static_cast<int32_t>(nc)};
  TriMesh out;
  detail::DecodedConnectivity conn_out = detail::decode_connectivity(conn_dec, counts);
  out.F = std::move(conn_out.faces);
  const detail::GeometryParams params{static_cast<Predictor>(predictor), table};
  const detail::IntPositions Q = detail::decode_geometry(
      out.F, static_cast<int32_t>(nv), params, geom_dec, side_dec, nullptr, conn_out.opposite);
  const double unit = grid.unit(), centre = 0.5 * table[0];
  out.V.resize(nv, 3);
  for (uint32_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) out.V(i, k) = grid.coordinate(k, Q(i, k), unit, centre);
    // A forged origin and L can be finite and still put a grid point beyond the double range.
    if (!out.V.row(i).allFinite()) bad("grid origin and L put a vertex outside the double range");
  }
  return out;
}

std::vector<std::string> CodecReport::warnings() const {
  std::vector<std::string> out;
  auto join = [](const std::string& a, const std::string& b) {
    return a.empty() || b.empty() ? a + b : a + " and " + b;
  };
  const std::string dropped =
      join(dropped_vertices ? std::to_string(dropped_vertices) + " unreferenced vertices" : "",
           dropped_faces ? std::to_string(dropped_faces) + " faces with a repeated vertex" : "");
  if (!dropped.empty()) out.push_back("dropped " + dropped);
  const std::string cut = join(
      cut_edges ? "cut " + std::to_string(cut_edges) +
                      " non-manifold or inconsistently oriented edges open"
                : "",
      split_vertices ? "split " + std::to_string(split_vertices) + " non-manifold vertices" : "");
  if (!cut.empty())
    out.push_back(cut + "; the decoded mesh has " + std::to_string(vertices) + " vertices");
  return out;
}

void validate(const CodecOptions& o) {
  // The ranges and names of the field table (codec_fields.cpp, what --help prints), rough_bits
  // where it applies; then what relates two fields.
  for (const Field<CodecOptions>& f : fields_of<CodecOptions>())
    if (f.name != "rough_bits" || o.mode != QuantizationMode::Static) f.check(o, "codec");
  const std::string bits = std::to_string(o.bits), rough = std::to_string(o.rough_bits);
  if (o.mode != QuantizationMode::Static && o.rough_bits > o.bits)
    throw InvalidInput("codec: rough_bits must be in [2, bits = " + bits + "], got " + rough);
  if (o.bits - o.rough_bits > 7 && o.mode == QuantizationMode::Continuous)
    throw InvalidInput("codec: continuous mode allows at most 7 bits between bits (" + bits +
                       ") and rough_bits (" + rough + ")");
  validate_threads(o.threads, "codec");
}

}  // namespace asperity
