#pragma once
/// \file codec.h
/// \brief asperity's mesh codec: single-rate connectivity coding (an Edgebreaker-family
/// cut-border coder), multi-parallelogram prediction on one global integer grid, a per-vertex
/// quantization step that roughness can drive (Lavoué 2009 §5.1), adaptive range coding. The
/// byte layout is specified in docs/bitstream.md.

#include <climits>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "asperity/core/fields.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"

namespace asperity {

/// How the quantization step is chosen per vertex.
enum class QuantizationMode : uint8_t {
  Static = 0,      ///< one step L / 2^bits everywhere
  TwoLevel = 1,    ///< rough class (K-means + MRF on the roughness map) at L / 2^rough_bits
  Continuous = 2,  ///< step grows with the local roughness, bounded by L / 2^rough_bits
};

/// Which decoded vertices predict the next one.
enum class Predictor : uint8_t {
  Parallelogram = 0,  ///< mean of every parallelogram a + b - c available (Draco's "multi")
  Previous = 1,       ///< the previous vertex in decoding order (the paper's delta coding)
};

/// The names of the modes and predictors: the CLI's --mode and --predictor values, the
/// reports' "mode" and "predictor".
std::span<const std::pair<std::string_view, QuantizationMode>> mode_names();
std::span<const std::pair<std::string_view, Predictor>> predictor_names();
/// The names of core/fields.h's name_of / parse.
inline auto enum_names(QuantizationMode) {
  return mode_names();
}
inline auto enum_names(Predictor) {
  return predictor_names();
}
std::string mode_name(QuantizationMode mode);
std::string predictor_name(Predictor predictor);

struct CodecOptions {
  /// Precision of smooth regions: step L / 2^bits, L the largest bounding-box side. Default
  /// 11 (the paper); range [4, 20].
  int bits = 11;
  QuantizationMode mode = QuantizationMode::Static;
  /// Coarsest precision of the adaptive modes (rough class of `two-level`, bound of
  /// `continuous`). Default 9 (the paper); range [2, bits], and at least bits - 7 for
  /// `continuous`. Ignored by `static`.
  int rough_bits = 9;
  Predictor predictor = Predictor::Parallelogram;
  /// Roughness scale eps of the adaptive modes, fraction of L. Default 0.01; range
  /// [kMinScale, kMaxScale].
  double scale = 0.01;
  /// Potts weight beta of the Markov random field that regularises the two classes
  /// (Lavoué & Wolf 2008). Default 1; range [0, 100]; 0 gives plain K-means.
  double mrf_beta = 1.0;
  /// Continuous mode: exponent gamma of the masking model, log2(step / smooth step) =
  /// (bits - rough_bits) t^gamma with t the roughness's position between the smooth and rough
  /// class centres, clamped to [0, 1] (see docs/compression.md). Default 1; range [1e-6, 4].
  double masking_exponent = 1.0;
  /// Worker threads for the roughness map; 0 = the process setting (set_thread_count, by
  /// default all cores). encode_mesh never changes that setting. The stream does not depend
  /// on it.
  int threads = 0;
};

/// The quantization setting of `o` as the summaries print it: "static 11", "two-level 11/9".
std::string setting_label(const CodecOptions& o);

/// What the encoder did, for reports and tests.
struct CodecReport {
  int64_t input_vertices = 0, input_faces = 0;
  int64_t referenced_vertices = 0;  ///< input vertices some face uses: the bpv denominator
  int64_t vertices = 0, faces = 0;  ///< coded (after dropping and cutting)
  int64_t dropped_vertices = 0;     ///< referenced by no face
  int64_t dropped_faces = 0;        ///< with a repeated vertex index
  int64_t cut_edges = 0;            ///< non-manifold or inconsistently oriented, cut open
  int64_t split_vertices = 0;       ///< extra copies made to cut non-manifold vertices
  int64_t components = 0, boundary_loops = 0;
  int64_t bytes = 0, bytes_header = 0, bytes_connectivity = 0, bytes_geometry = 0,
          bytes_side_info = 0;
  int64_t coarse_vertices = 0;          ///< vertices with a step larger than the finest
  double max_error = 0, rms_error = 0;  ///< per-vertex Euclidean error, fraction of L
  double seconds_roughness = 0, seconds_encode = 0;
  /// Decoded vertex i is input vertex source_vertex[i].
  std::vector<int32_t> source_vertex;
  /// Per decoded vertex, its quantization step as a fraction of L.
  std::vector<double> step;
  /// Bits per vertex, 8 bytes / referenced_vertices (0 without referenced vertices).
  double bits_per_vertex() const {
    return referenced_vertices > 0
               ? 8.0 * static_cast<double>(bytes) / static_cast<double>(referenced_vertices)
               : 0;
  }
  /// What the coder changed about the input, one sentence each ("dropped 3 unreferenced
  /// vertices", "cut 2 non-manifold or inconsistently oriented edges open and split 1
  /// non-manifold vertices; the decoded mesh has N vertices"); empty when nothing.
  std::vector<std::string> warnings() const;
};

/// Every option, with the CLI's ranges: bits in [4, 20], rough_bits in [2, bits] (adaptive
/// modes; at least bits - 7 for continuous), scale in [kMinScale, kMaxScale], mrf_beta in
/// [0, 100], masking_exponent in [1e-6, 4], threads in [0, kMaxThreads], known mode and
/// predictor. encode_mesh() calls it first. \throws InvalidInput naming the option.
void validate(const CodecOptions& options);

/// The decoder reads at most this many vertices and faces (of the closed mesh, below).
inline constexpr int64_t kMaxCodecCount = int64_t{1} << 28;
/// The most input faces the encoder takes: it closes every hole with a fan (one face per
/// boundary half-edge, so up to 4 faces per input face) and indexes the closed mesh's
/// half-edges (3 per face) with int32, so 12 faces' worth must not exceed INT32_MAX.
inline constexpr int64_t kMaxCodecFaces = INT32_MAX / 12;
/// \throws InvalidInput naming both counts when a mesh of `vertices` (referenced) and
/// `faces` exceeds kMaxCodecCount vertices or kMaxCodecFaces faces. encode_mesh() calls it
/// (and refuses a closed mesh beyond kMaxCodecCount, which no decoder would read).
void require_codec_fits(int64_t vertices, int64_t faces);

/// Encodes a mesh. Faces with a repeated index and unreferenced vertices are dropped; edges
/// shared by more than two faces or by two faces of opposite orientation are cut open, and
/// vertices whose faces form several fans are split, so that any input is coded (reported in
/// `report`). The output does not depend on the thread count.
/// \pre require_valid(mesh). \throws InvalidInput for invalid options or a mesh beyond
/// require_codec_fits.
std::vector<uint8_t> encode_mesh(const TriMesh& mesh, const CodecOptions& options = {},
                                 CodecReport* report = nullptr);
/// The same stream from a mesh prepared once (prepare_mesh(): checked, its box and the
/// roughness's adjacency derived).
std::vector<uint8_t> encode_mesh(const PreparedMesh& mesh, const CodecOptions& options = {},
                                 CodecReport* report = nullptr);

struct DecodeOptions {
  /// Check the stream's CRC-32 before decoding. The decoder is safe without it (the fuzzer
  /// turns it off to reach the inner decoders); corruption is then detected later or not at
  /// all.
  bool verify_checksum = true;
  /// Refuses, before decoding, a stream whose header declares more than this many vertices
  /// or more than 2 max_vertices + 65536 faces (Euler: a closed mesh of genus g has
  /// 2V + 4g - 4 faces), so that a small file cannot make the decoder allocate gigabytes.
  /// Decoding costs about 130 bytes per vertex, so the default 10M bounds it near 1.3 GB; the
  /// CLI's --max-vertices. 0: no limit beyond what the stream's length can carry (a stream is
  /// always refused whose counts its bytes could not encode: at most 2400 vertices per byte of
  /// its geometry stream).
  int64_t max_vertices = 10'000'000;
};

/// Decodes a stream written by encode_mesh. Every decoded coordinate is finite (a forged
/// origin or L that would overflow is refused).
/// \throws FormatError with a one-line message on any malformed, truncated or corrupt input,
/// or counts beyond options.max_vertices.
TriMesh decode_mesh(std::span<const uint8_t> bytes, const DecodeOptions& options = {});

/// The field tables of CodecOptions and DecodeOptions (core/fields.h; `compress`,
/// `decompress`, Python encode_mesh / decode_mesh).
std::span<const Field<CodecOptions>> option_fields(std::type_identity<CodecOptions>);
std::span<const Field<DecodeOptions>> option_fields(std::type_identity<DecodeOptions>);

}  // namespace asperity
