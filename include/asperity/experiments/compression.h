#pragma once
/// \file compression.h
/// \brief The compression experiment (Lavoué 2009 §5.1): asperity's codec (codec/codec.h)
/// against Draco (draco_encoder / draco_decoder run as programs, positions only) and
/// meshoptimizer's index and vertex codecs, on every mesh. asperity: static 10 and 11 bits,
/// two-level 11/9, continuous 11/9, and rate-distortion sweeps (static 8-12 bits; two-level
/// 11/8, 11/9, 11/10, 10/8; continuous 11/8, 11/9, 11/10). Draco: -qp 11 and -qp 10, each with
/// -cl 7 and -cl 10. meshoptimizer: positions on the same 11-bit grid as uint16 x 4,
/// meshopt_optimizeVertexCache and meshopt_optimizeVertexFetch, then meshopt_encodeIndexBuffer
/// + meshopt_encodeVertexBuffer (raw output). For every variant: bytes, bits per vertex (over
/// the vertices the faces reference), encode and decode time (decode: best of `repeat` runs),
/// the per-vertex error, the symmetric surface Hausdorff and RMS distances (units of L) and the
/// symmetric MSDM2 against the original.

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/codec/codec_target.h"
#include "asperity/core/fields.h"
#include "asperity/experiments/report.h"

namespace asperity::experiments {

/// The Draco programs, or why they are missing.
struct DracoTools {
  std::string encoder, decoder;  ///< empty when not available
  std::string note;              ///< why Draco is not available
  bool available() const { return !encoder.empty(); }
};

/// `encoder` (or, when absent, draco_encoder on PATH) and the draco_decoder next to it.
DracoTools find_draco(const std::optional<std::string>& encoder = std::nullopt);

/// The experiment's --target: "msdm2=V,V,..." (each as parse_target, codec/codec_target.h;
/// at most 10). \throws InvalidInput for another metric or a bad value.
std::vector<double> parse_msdm2_targets(std::string_view text);

struct CompressionOptions {
  /// Codec options shared by every asperity variant: `scale` and `mrf_beta` of the adaptive
  /// modes, `threads` (defaults of CodecOptions). bits, rough_bits and mode are set per
  /// variant.
  CodecOptions codec = {};
  /// Decode runs per variant, the best one counts. Default 10; range [1, 100].
  int repeat = 10;
  /// Surface samples per vertex of the distances (distance.h). Default 10; range [0, 1000].
  double samples_per_vertex = 10;
  /// Draco; not available: its variants are left out and the report says why.
  DracoTools draco = {};
  /// MSDM2 targets (each in (0, 1)). Empty: the sweep above. Otherwise the experiment runs,
  /// per mesh and target, search_target() and the same bisection on Draco's -qp (4-20, -cl
  /// 10), instead of the sweep.
  std::vector<double> targets = {};
};

/// One target on one mesh: asperity's search and Draco's.
struct TargetComparison {
  double target = 0;  ///< MSDM2
  TargetSearch asperity;
  /// Draco -qp values tried, in order, with bytes and MSDM2 (cl 10); chosen_qp = the smallest
  /// meeting the target, 0 when none of 4-20 does or Draco is not available.
  struct DracoPoint {
    int qp = 0;
    int64_t bytes = 0;
    double msdm2 = std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<DracoPoint> draco;
  int chosen_qp = 0;
  std::string note;  ///< why a side failed
};

/// One codec setting and its results.
struct CompressionVariant {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string key;     ///< "static_11", "two_level_11_9", "draco_qp11_cl10", "meshopt_11", ...
  std::string label;   ///< "static 11", "two-level 11/9", "Draco -qp 11 -cl 10", ...
  std::string family;  ///< static, two-level, continuous, draco, meshopt
  int bits = 11, rough_bits = 0;
  int level = 0;          ///< Draco's compression level -cl
  bool headline = false;  ///< in the main table (the rest are rate-distortion sweep points)
  bool ok = false;
  std::string note;  ///< why it failed, or what the codec did (cut edges, split vertices)
  int64_t bytes = 0, bytes_connectivity = -1, bytes_geometry = -1, bytes_side_info = -1,
          coarse_vertices = -1;  ///< -1: not reported by this codec
  double bpv = kNaN;             ///< 8 bytes / referenced vertices
  double encode_s = kNaN, decode_s = kNaN, roughness_s = kNaN;
  /// Errors in units of L: per-vertex maximum and RMS (asperity, meshoptimizer), symmetric
  /// surface Hausdorff and RMS distances.
  double vertex_max = kNaN, vertex_rms = kNaN, hausdorff = kNaN, rms = kNaN;
  double msdm2 = kNaN;  ///< symmetric, against the original
};

/// The variants of one mesh, in the report's order; Draco's only when `draco`.
std::vector<CompressionVariant> compression_variants(bool draco);

struct CompressionMesh {
  std::string path, name;
  int64_t input_vertices = 0;
  int64_t vertices = 0;  ///< referenced by faces (the compacted reference)
  int64_t faces = 0;
  double bbox_side = 0;
  int64_t non_manifold_edges = 0, non_manifold_vertices = 0;
  std::vector<CompressionVariant> variants;
  std::vector<TargetComparison> targets;  ///< with CompressionOptions::targets
};

struct CompressionResult {
  CompressionOptions options;
  int threads = 0;  ///< thread count of the run
  std::vector<CompressionMesh> meshes;
  double seconds = 0;
};

/// One failed variant does not stop the others: it is reported (ok = false, note) and
/// passed to hooks.warning.
CompressionResult run_compression_experiment(const std::vector<ExperimentInput>& inputs,
                                             const CompressionOptions& options = {},
                                             const ExperimentHooks& hooks = {});

/// report.md (tables, targets), results.json and NAME_rd.svg (rate-distortion: bpv against
/// MSDM2) per mesh.
Report compression_report(const CompressionResult& result);

/// The field table of CompressionOptions' own options (core/fields.h).
std::span<const Field<CompressionOptions>> option_fields(std::type_identity<CompressionOptions>);

}  // namespace asperity::experiments
