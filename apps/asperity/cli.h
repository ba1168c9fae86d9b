#pragma once
// The command runtime of the CLI: Command (help, run(Context)); the Context owns the arguments,
// the output transaction, progress and the JSON envelope; options come from the field tables.

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/fields.h"
#include "asperity/core/json.h"
#include "asperity/core/mesh.h"
#include "asperity/core/prepared_mesh.h"
#include "asperity/core/timing.h"
#include "asperity/io/output_files.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/runs/command_line.h"
#include "asperity/runs/command_text.h"

namespace asperity::cli {

using Names = std::initializer_list<std::string_view>;

/// The options of O's field table that have a CLI spelling (only `names`, when given), each
/// with its help, default and range (describe()).
template <class O>
bool picked(const Field<O>& f, Names names) {
  return !f.option.empty() &&
         (!names.size() || std::find(names.begin(), names.end(), f.name) != names.end());
}
template <class O>
Options options_of(Names names = {}) {
  Options out;
  for (const Field<O>& f : fields_of<O>())
    if (picked(f, names))
      out.push_back({std::string(f.option), std::string(f.metavar), describe(f)});
  return out;
}
/// --threads and --quiet as most commands list them.
inline Options run_options(const std::string& quiet = "no progress or warnings on stderr",
                           const std::string& threads = "threads [default: all cores]") {
  return {{"--threads", "N", threads}, {"--quiet", "", quiet}};
}
/// The roughness options of the commands that compute maps without smoothing options.
inline const Names kRadius = {"scale", "radius_rule", "curvature_radius"};
inline Options radius_options() {
  return options_of<RoughnessOptions>(kRadius);
}

inline std::string about(std::string_view command) {
  return std::string(command_description(command));
}

/// A command's --help (usage lines, a preformatted description, sections of options) and the
/// options its Args accept.
struct Help {
  std::string usage, about;
  std::vector<std::pair<std::string, Options>> sections;
  std::string str() const;
  Options all() const;
};

template <class O>
void read_fields(const Args& args, O& o, Names names = {}) {
  for (const Field<O>& f : fields_of<O>()) {
    if (!picked(f, names)) continue;
    const std::string option(f.option);
    if (f.type == FieldType::Flag && args.flag(option)) f.set(o, "true", "option " + option);
    if (const auto v = args.value(option)) f.set(o, *v, "option " + option);
  }
}
template <class O>
O read_fields(const Args& args, Names names = {}) {
  O o{};
  read_fields(args, o, names);
  return o;
}

/// The roughness options (read_roughness_options: the library's one reader, the radius rule
/// included); only `names` when given; `--scale` is skipped when `scale_list` (the caller
/// reads a list with scales()).
RoughnessOptions roughness(const Args& args, Names names = {}, bool scale_list = false);
/// --scale E[,E...]: distinct scales in [kMinScale, kMaxScale]; {fallback} when absent.
std::vector<double> scales(const Args& args, double fallback);

/// One run of a command: arguments, output transaction (OutputFiles), progress, JSON envelope.
class Context {
 public:
  explicit Context(const Args& a) : args(a), quiet(a.flag("--quiet")) {}
  const Args& args;
  const bool quiet;
  const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  /// Stage progress on stderr, once the run has lasted about a second (unless quiet).
  void progress(const char* stage, double fraction) const;

  /// Starts the transaction (its outputs may not be `inputs`); output() and optional(--name)
  /// give the temporary paths.
  void inputs(std::vector<std::string> paths) { outputs_.emplace(std::move(paths)); }
  std::string output(const std::string& path) { return outputs_->add(path); }
  std::optional<std::string> optional(const std::string& name) {
    return outputs_->add(args.value(name));
  }
  /// Reads and prepares a mesh (read_prepared_mesh), warning about what is unusual (warn()).
  PreparedMesh load(const std::string& path) const;
  void warn(const std::string& path, const MeshReport& report) const;
  void warn_below_ring(const std::string& path, const Roughness& r) const;
  /// Writes `j` plus the envelope (threads, peak memory when asked, version) to `tmp`.
  void json(const std::optional<std::string>& tmp, Json j, bool threads = true,
            bool rss = false) const;
  /// --threads N (1-1024; absent: all cores).
  void threads() const;
  /// Renames every output into place; returns 0, the exit code.
  int commit() {
    if (outputs_) outputs_->commit();
    return 0;
  }

 private:
  std::optional<OutputFiles> outputs_;
};

/// A command: its name ("roughness", or "experiment masking"), help, and run. A group
/// ("watermark", "experiment") has a help and a run that names its subcommands.
struct Command {
  const char* name;
  Help (*help)();
  int (*run)(Context&);
};

// The commands, one file each group (main.cpp lists them).
extern const Command kRoughness, kCurvature, kInfo, kCompare, kMaskNoise;  // commands.cpp
extern const Command kExperiment, kMasking, kSimplification, kEstimators, kWatermarkExp,
    kCompression, kWatermarkBench;                                     // experiments.cpp
extern const Command kSegment, kWatermark, kEmbed, kExtract, kAttack;  // watermark_commands.cpp
extern const Command kCompress, kDecompress;                           // codec_commands.cpp
extern const Command kRender, kReport, kBatch;                         // render_command.cpp
extern const Command kTile, kTileSplit, kTileRun, kTileStitch;         // tile_command.cpp

}  // namespace asperity::cli
