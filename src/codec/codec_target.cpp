// `compress --target`: the smallest asperity stream whose decoded mesh meets a distortion
// target, found by bisection (codec_target.h).
#include "asperity/codec/codec_target.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/fields.h"
#include "asperity/core/toolkit.h"
#include "asperity/metrics/msdm2.h"

namespace asperity {
namespace {

constexpr std::array<std::pair<std::string_view, TargetMetric>, 3> kTargetMetrics = {{
    {"msdm2", TargetMetric::Msdm2},
    {"max-error", TargetMetric::MaxError},
    {"rms", TargetMetric::Rms},
}};

constexpr int kMinBits = 4, kMaxBits = 20, kFirstBits = 11;

std::string candidate_label(QuantizationMode mode, int bits, int rough_bits) {
  CodecOptions o;
  o.mode = mode, o.bits = bits, o.rough_bits = rough_bits;
  return setting_label(o);
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Encodes, decodes and measures the settings of one search, each at most once (the cache
// may carry evaluations of earlier searches on the same mesh).
class Searcher {
 public:
  Searcher(const TriMesh& mesh, const PreparedMesh* prepared, const CompressionTarget& target,
           const CodecOptions& base, TargetCache& cache, TargetSearch& out)
      : mesh_(mesh), prepared_(prepared), target_(target), base_(base), cache_(cache), out_(out) {}

  // Encodes the setting and, when its stream is smaller than the best one meeting the
  // target so far, decodes and measures it. True when it meets the target.
  bool evaluate(QuantizationMode mode, int bits, int rough_bits) {
    TargetCandidate c;
    c.mode = mode;
    c.bits = bits;
    c.rough_bits = mode == QuantizationMode::Static ? bits : rough_bits;
    c.label = candidate_label(mode, bits, c.rough_bits);
    TargetCache::Entry& e = entry(c);
    c.bytes = static_cast<int64_t>(e.stream.size());
    if (out_.chosen >= 0 && c.bytes >= out_.candidates[static_cast<size_t>(out_.chosen)].bytes) {
      out_.candidates.push_back(c);  // cannot be chosen: not measured
      return false;
    }
    c.measured = true;
    c.metric = measure(e);
    c.meets = c.metric <= target_.value;
    out_.candidates.push_back(c);
    const int index = static_cast<int>(out_.candidates.size()) - 1;
    if (out_.best < 0 || c.metric < out_.candidates[static_cast<size_t>(out_.best)].metric)
      out_.best = index;
    if (c.meets) out_.chosen = index;  // smaller than the previous choice (checked above)
    return c.meets;
  }

  // Whether the last candidate evaluated was skipped as too large, and its size.
  bool last_skipped() const { return !out_.candidates.back().measured; }
  int64_t last_bytes() const { return out_.candidates.back().bytes; }

 private:
  TargetCache::Entry& entry(const TargetCandidate& c) {
    const auto found = cache_.entries.find(c.label);
    if (found != cache_.entries.end()) return found->second;
    CodecOptions o = base_;
    o.mode = c.mode;
    o.bits = c.bits;
    o.rough_bits = c.rough_bits;
    TargetCache::Entry e;
    e.stream = prepared_ ? encode_mesh(*prepared_, o, &e.report) : encode_mesh(mesh_, o, &e.report);
    return cache_.entries.emplace(c.label, std::move(e)).first->second;
  }

  double measure(TargetCache::Entry& e) {
    const auto found = e.metric.find(target_.metric);
    if (found != e.metric.end()) return found->second;
    double v = 0;
    switch (target_.metric) {
      case TargetMetric::MaxError:
        v = e.report.max_error;  // the decoder rebuilds exactly the quantized positions
        break;
      case TargetMetric::Rms:
        v = e.report.rms_error;
        break;
      case TargetMetric::Msdm2: {
        const TriMesh decoded = decode_mesh(e.stream, {.max_vertices = 0});
        v = compute_msdm2(reference(), decoded).value;
        break;
      }
    }
    e.metric.emplace(target_.metric, v);
    return v;
  }

  // The MSDM2 reference: the input without its unreferenced vertices, prepared once (the
  // prepared input itself when it has none).
  const PreparedMesh& reference() {
    if (prepared_ && prepared_->report.unreferenced_vertices == 0) return *prepared_;
    if (!reference_) reference_ = prepare_mesh(compact(mesh_));
    return *reference_;
  }

  const TriMesh& mesh_;
  const PreparedMesh* prepared_;  // when given (its mesh is mesh_): its box and adjacency
  const CompressionTarget& target_;
  const CodecOptions& base_;
  TargetCache& cache_;
  TargetSearch& out_;
  std::optional<PreparedMesh> reference_;  // made on first use
};

// The coarsest rough_bits validate() allows for `mode` at `bits`.
int lowest_rough_bits(QuantizationMode mode, int bits) {
  return mode == QuantizationMode::Continuous ? std::max(2, bits - 7) : 2;
}

}  // namespace

std::span<const std::pair<std::string_view, TargetMetric>> enum_names(TargetMetric) {
  return kTargetMetrics;
}

CompressionTarget parse_target(std::string_view text) {
  const std::string t(text);
  const size_t eq = t.find('=');
  if (eq == std::string::npos)
    throw InvalidInput("target '" + t + "' must be METRIC=VALUE (msdm2, max-error or rms)");
  const std::string name = t.substr(0, eq), value = t.substr(eq + 1);
  CompressionTarget out;
  bool known = false;
  for (const auto& [n, m] : kTargetMetrics)
    if (name == n) out.metric = m, known = true;
  if (!known)
    throw InvalidInput("target metric '" + name + "' is not one of " + enum_list<TargetMetric>());
  char* end = nullptr;
  out.value = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(out.value))
    throw InvalidInput("target value '" + value + "' is not a number");
  // MSDM2 lies in [0, 1), so a target of 1 or more would be met by any stream; an error
  // beyond L likewise.
  const bool msdm2 = out.metric == TargetMetric::Msdm2;
  if (!(out.value > 0) || (msdm2 ? out.value >= 1 : out.value > 1))
    throw InvalidInput("target " + t + " is out of range (" +
                       (msdm2 ? "(0, 1)" : "(0, 1] in units of L") + ")");
  return out;
}

std::string target_text(const CompressionTarget& target) {
  return std::string(name_of(target.metric)) + "=" + short_number(target.value);
}

std::string TargetSearch::summary() const {
  if (!reached()) return unreachable_message();
  return target_text(target) + " reached " +
         short_number(candidates[static_cast<size_t>(chosen)].metric) + " after " +
         std::to_string(candidates.size()) + " candidates";
}

std::string TargetSearch::unreachable_message() const {
  std::string s = "target " + target_text(target) + " is unreachable";
  if (best < 0) return s;
  const TargetCandidate& b = candidates[static_cast<size_t>(best)];
  s += ": the best reached is " + std::string(name_of(target.metric)) + "=" +
       short_number(b.metric) + " (" + b.label + ", " + std::to_string(b.bytes) + " bytes)";
  return s;
}

int smallest_passing(int lo, int hi, int first, const std::function<bool(int)>& pass) {
  // Invariant: every k <= fail fails, every k >= ok passes (fail = lo - 1 and ok = hi + 1 are
  // virtual: nothing known yet). Galloping from the first probe (offsets 1, 2, 4, ... away
  // from it) brackets the answer in about log2 of its distance from the guess, then bisection
  // closes the bracket: a good guess costs two or three probes.
  int fail = lo - 1, ok = hi + 1;
  int probe = std::clamp(first, lo, hi);
  bool passed = pass(probe);
  (passed ? ok : fail) = probe;
  for (int step = 1; ok - fail > 1; step *= 2) {
    const int next = passed ? probe - step : probe + step;
    if (next <= fail || next >= ok) break;  // the bracket is closed on that side
    probe = next;
    const bool p = pass(probe);
    (p ? ok : fail) = probe;
    if (p != passed) break;  // the answer is bracketed
  }
  while (ok - fail > 1) {
    probe = fail + (ok - fail) / 2;
    (pass(probe) ? ok : fail) = probe;
  }
  return ok;
}

namespace {

TargetSearch search(const TriMesh& mesh, const PreparedMesh* prepared,
                    const CompressionTarget& target, const CodecOptions& base, TargetCache* cache) {
  validate(base);
  if (!(target.value > 0) || !std::isfinite(target.value))
    throw InvalidInput("target " + target_text(target) + " must be positive");
  if (mesh.F.rows() == 0) throw InvalidInput("compress --target: the mesh has no faces");
  TargetCache local;
  TargetSearch out;
  out.target = target;
  Searcher s(mesh, prepared, target, base, cache ? *cache : local, out);

  const int bits = smallest_passing(kMinBits, kMaxBits, kFirstBits, [&](int b) {
    return s.evaluate(QuantizationMode::Static, b, b);
  });
  if (bits <= kMaxBits)
    for (const QuantizationMode mode : {QuantizationMode::TwoLevel, QuantizationMode::Continuous}) {
      const int lowest = lowest_rough_bits(mode, bits);
      if (lowest > bits - 1) continue;
      // The mildest coarsening first: when even it misses the target, every coarser one does.
      // A stream too large to be chosen sends the search to coarser rough bits (smaller
      // streams), unless coarsening stopped shrinking the stream: then the mode does not pay
      // on this mesh (the level map costs more than the coarser steps save) and the rest of
      // its probes are answered without encoding.
      int64_t last_skipped = -1;
      bool gave_up = false;
      smallest_passing(lowest, bits - 1, bits - 1, [&](int r) {
        if (gave_up) return true;
        const bool meets = s.evaluate(mode, bits, r);
        if (!s.last_skipped()) return meets;
        const int64_t bytes = s.last_bytes();
        gave_up = last_skipped >= 0 && bytes >= last_skipped;
        last_skipped = bytes;
        return true;
      });
    }

  if (out.chosen >= 0) {
    const TargetCandidate& c = out.candidates[static_cast<size_t>(out.chosen)];
    out.options = base;
    out.options.mode = c.mode;
    out.options.bits = c.bits;
    out.options.rough_bits = c.rough_bits;
    const TargetCache::Entry& e = (cache ? *cache : local).entries.at(c.label);
    out.stream = e.stream;
    out.report = e.report;
  }
  return out;
}

}  // namespace

TargetSearch search_target(const TriMesh& mesh, const CompressionTarget& target,
                           const CodecOptions& base, TargetCache* cache) {
  return search(mesh, nullptr, target, base, cache);
}

TargetSearch search_target(const PreparedMesh& mesh, const CompressionTarget& target,
                           const CodecOptions& base, TargetCache* cache) {
  return search(mesh.mesh, &mesh, target, base, cache);
}

TargetSearch compress_to_target(const TriMesh& mesh, const CompressionTarget& target,
                                const CodecOptions& base) {
  TargetSearch out = search(mesh, nullptr, target, base, nullptr);
  if (!out.reached()) throw InvalidInput(out.unreachable_message());
  return out;
}

TargetSearch compress_to_target(const PreparedMesh& mesh, const CompressionTarget& target,
                                const CodecOptions& base) {
  TargetSearch out = search(mesh.mesh, &mesh, target, base, nullptr);
  if (!out.reached()) throw InvalidInput(out.unreachable_message());
  return out;
}

Json to_json(const TargetSearch& search) {
  const auto candidate = [](const TargetCandidate& c) {
    Json j;
    j.add("label", c.label)
        .add("mode", mode_name(c.mode))
        .add("bits", static_cast<int64_t>(c.bits))
        .add("rough_bits", static_cast<int64_t>(c.rough_bits))
        .add("bytes", c.bytes)
        .add_bool("measured", c.measured)
        .add("metric", c.metric)  // NaN is written as null
        .add_bool("meets", c.meets);
    return j;
  };
  Json j;
  j.add("metric", std::string(name_of(search.target.metric)))
      .add("value", search.target.value)
      .add_bool("reached", search.reached());
  if (search.reached())
    j.add("chosen", candidate(search.candidates[static_cast<size_t>(search.chosen)]));
  if (search.best >= 0)
    j.add("best", candidate(search.candidates[static_cast<size_t>(search.best)]));
  int64_t measured = 0;
  Json all;
  for (const TargetCandidate& c : search.candidates) {
    measured += c.measured;
    std::string key = c.label;
    std::replace(key.begin(), key.end(), ' ', '_');
    std::replace(key.begin(), key.end(), '/', '_');
    std::replace(key.begin(), key.end(), '-', '_');
    all.add(key, candidate(c));
  }
  j.add("evaluated", static_cast<int64_t>(search.candidates.size()))
      .add("measured", measured)
      .add("candidates", all);
  return j;
}

}  // namespace asperity
