#pragma once
/// \file codec_target.h
/// \brief `compress --target`: the smallest stream of the codec (codec.h) whose decoded mesh
/// meets a distortion target (MSDM2, largest or RMS vertex error), found by bisection over the
/// codec's settings. The compression experiment (experiments/compression.h) runs it per target.

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/core/json.h"
#include "asperity/core/prepared_mesh.h"

namespace asperity {

/// The distortion a target bounds.
enum class TargetMetric : uint8_t {
  Msdm2,     ///< symmetric MSDM2 of the decoded mesh against the input (msdm2.h), in [0, 1)
  MaxError,  ///< largest per-vertex Euclidean error, units of L (CodecReport::max_error)
  Rms,       ///< RMS per-vertex Euclidean error, units of L (CodecReport::rms_error)
};

/// "msdm2", "max-error", "rms": the names of --target METRIC=VALUE and of the reports, for
/// core/fields.h's name_of / parse.
std::span<const std::pair<std::string_view, TargetMetric>> enum_names(TargetMetric);

/// The decoded mesh must have `metric` <= `value`.
struct CompressionTarget {
  TargetMetric metric = TargetMetric::Msdm2;
  double value = 0.05;
};

/// "METRIC=VALUE" (msdm2=0.05, max-error=1e-3, rms=2e-4); msdm2 in (0, 1), the errors in
/// (0, 1]. \throws InvalidInput naming what is wrong.
CompressionTarget parse_target(std::string_view text);
std::string target_text(const CompressionTarget& target);  ///< "msdm2=0.05"

/// One codec setting the search encoded.
struct TargetCandidate {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  QuantizationMode mode = QuantizationMode::Static;
  int bits = 11, rough_bits = 11;
  std::string label;  ///< "static 11", "two-level 11/9", "continuous 12/10"
  int64_t bytes = 0;
  /// False when the stream was not smaller than the smallest one already meeting the target:
  /// it cannot be chosen, so it was not decoded and measured (metric NaN).
  bool measured = false;
  double metric = kNaN;  ///< the target's metric of the decoded mesh
  bool meets = false;    ///< measured and metric <= target
};

/// What search_target() evaluated and chose.
struct TargetSearch {
  CompressionTarget target;
  std::vector<TargetCandidate> candidates;  ///< in evaluation order
  int chosen = -1;  ///< index of the smallest candidate meeting the target; -1: unreachable
  int best = -1;    ///< index of the measured candidate with the lowest metric
  std::vector<uint8_t> stream;  ///< the chosen stream (empty when unreachable)
  CodecReport report;           ///< encode_mesh's report of the chosen stream
  CodecOptions options;         ///< the chosen setting
  bool reached() const { return chosen >= 0; }
  /// "msdm2=0.05 reached 0.0412 after 6 candidates" (the unreachable message when it was not).
  std::string summary() const;
  /// "target msdm2=0.001 is unreachable: the best reached is msdm2=0.0021 (static 20, 61234
  /// bytes)".
  std::string unreachable_message() const;
};

/// Evaluations of one mesh that several searches share (the experiment's targets): a setting
/// is encoded once, and decoded and measured once per metric. Keyed by label.
struct TargetCache {
  struct Entry {
    std::vector<uint8_t> stream;
    CodecReport report;
    std::map<TargetMetric, double> metric;
  };
  std::map<std::string, Entry> entries;
};

/// The smallest stream among the static bit depths 4-20 and the two adaptive modes whose
/// decoded mesh meets `target`. Static: smallest_passing on bits (first probe 11; the metric
/// falls and the size grows with the bits), giving the fewest bits B that meet it. Adaptive
/// (two-level, continuous): bits B, smallest_passing on rough_bits in [lowest allowed, B - 1]
/// from B - 1 (when B - 1 misses, every coarser one does); a candidate is decoded
/// and measured only when its stream is smaller than the best one so far, else the search
/// moves to coarser rough bits, and gives the mode up when a coarser setting is no smaller
/// than the previous one too large. `base` gives scale, mrf_beta, masking_exponent, predictor and
/// threads; its bits, rough_bits and mode are ignored. Unreachable (static 20 misses it):
/// chosen = -1, no exception. \pre require_valid(mesh), at least one face. \throws InvalidInput
/// for invalid options or target, and as compute_msdm2 (a non-manifold mesh, for msdm2).
TargetSearch search_target(const TriMesh& mesh, const CompressionTarget& target,
                           const CodecOptions& base = {}, TargetCache* cache = nullptr);
/// The same search from a mesh prepared once: the encodings read its box and adjacency, and
/// MSDM2 its report and adjacency (the input itself is the reference when no vertex is
/// unreferenced).
TargetSearch search_target(const PreparedMesh& mesh, const CompressionTarget& target,
                           const CodecOptions& base = {}, TargetCache* cache = nullptr);

/// search_target(), then \throws InvalidInput(unreachable_message()) when unreachable.
TargetSearch compress_to_target(const TriMesh& mesh, const CompressionTarget& target,
                                const CodecOptions& base = {});
/// The same search from a mesh prepared once: every candidate's encoding reads its box and
/// adjacency (encode_mesh(const PreparedMesh&)).
TargetSearch compress_to_target(const PreparedMesh& mesh, const CompressionTarget& target,
                                const CodecOptions& base = {});

/// metric, value, reached, chosen {label, mode, bits, rough_bits, bytes, metric} (absent when
/// unreachable), best (the lowest metric measured), evaluated and measured counts, and
/// candidates: one object per setting in evaluation order, keyed "static_11",
/// "two_level_11_9", ..., with mode, bits, rough_bits, bytes, measured, metric (null when not
/// measured) and meets.
Json to_json(const TargetSearch& search);

/// Smallest k in [lo, hi] with pass(k), for a pass that is false then true as k grows (a
/// monotone predicate); hi + 1 when pass(hi) is false. Gallops from `first` (clamped to
/// [lo, hi]) by offsets 1, 2, 4, ... towards the answer, then bisects the bracket: at most
/// about 2 log2(d + 1) + 2 calls for an answer d away from `first`.
int smallest_passing(int lo, int hi, int first, const std::function<bool(int)>& pass);

}  // namespace asperity
