// `asperity experiment NAME`: the options and output folder of the evaluation experiments of
// Lavoue 2009; the experiments, their reports and charts are the experiments layer.

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "asperity/experiments/compression.h"
#include "asperity/experiments/estimators.h"
#include "asperity/experiments/masking.h"
#include "asperity/experiments/simplification.h"
#include "asperity/experiments/watermark.h"
#include "asperity/experiments/watermark_benchmark.h"
#include "asperity/io/colormap.h"
#include "asperity/io/mesh_io.h"
#include "cli.h"

// GCC 12 at -O3 (the release preset) reports the empty std::function progress members inside
// a value-initialised MaskingOptions as "may be used uninitialized" when their destructor is
// inlined here (a known false positive of GCC 12's -Wmaybe-uninitialized around
// std::function); every member has a default initialiser.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace asperity::cli {
namespace {

namespace ex = asperity::experiments;

// The options of an experiment: the output folder, its own options, the roughness options
// (`roughness`: --scale and the radius rule), --threads and --quiet.
Help experiment_help(const std::string& name, const std::string& about, const Options& own,
                     bool roughness = true) {
  Options all =
      Options{{"-o, --output", "DIR", "output folder (required; created if missing)"}} + own;
  if (roughness) all = all + radius_options();
  return {"asperity experiment " + name + " MESH... -o DIR [options]",
          about,
          {{"options", all + run_options("no progress on stderr")}}};
}

Help masking_help() {
  return experiment_help("masking", about("experiment masking"),
                         Options{{"--levels", "R,R,...",
                                  "RMS levels, fractions of L [default " +
                                      ex::number_list_text(ex::MaskingOptions{}.levels) + "]"}} +
                             options_of<ex::MaskingOptions>());
}

Help simplification_help() {
  std::string targets;
  for (const int64_t t : ex::SimplificationOptions{}.targets)
    targets += (targets.empty() ? "" : ",") + std::to_string(t);
  return experiment_help(
      "simplification", about("experiment simplification"),
      {{"--targets", "N,N,...", "target vertex counts [default " + targets + "]"},
       {"--fractions", "F,F,...", "targets as fractions of each mesh's vertex count (instead)"}});
}

Help estimators_help() {
  Help h = experiment_help("estimators", about("experiment estimators"), {});
  h.usage = "asperity experiment estimators MESH -o DIR [options]";
  return h;
}

Help watermark_experiment_help() {
  const ex::WatermarkExperimentOptions d;
  return experiment_help(
      "watermark", about("experiment watermark"),
      Options{
          {"--noise", "E,E,...",
           "noise amplitudes, fractions of L [default " + ex::number_list_text(d.noise) + "]"},
          {"--scaling", "S,S,...",
           "non-uniform scaling amplitudes [default " + ex::number_list_text(d.scaling) + "]"}} +
          options_of<ex::WatermarkExperimentOptions>() +
          options_of<SegmentationOptions>({"regions", "max_region"}));
}

Help compression_help() {
  return experiment_help(
      "compression", about("experiment compression"),
      Options{{"--draco", "PATH",
               "draco_encoder to run (draco_decoder is taken from the same folder) [default: "
               "draco_encoder on PATH]"}} +
          options_of<ex::CompressionOptions>() +
          Options{{"--target", "msdm2=T,T,...",
                   "instead of the sweep: per target, asperity's smallest stream meeting it "
                   "(compress --target) and Draco's smallest -qp (-cl 10), side by side; plots "
                   "target_msdm2_T.svg"}},
      false);
}

// One run of an experiment: its output folder (ex::ReportFolder) and the hooks that print
// progress and warnings.
class Run {
 public:
  explicit Run(Context& c) : c_(c), folder_(c.args.output("DIR"), inputs()) {
    hooks.progress = [this](const std::string& stage, double f) { c_.progress(stage.c_str(), f); };
    hooks.roughness = [this](const std::string& what, const Roughness& r) {
      c_.warn_below_ring(what, r);
    };
    hooks.warning = [this](const std::string& message) {
      if (!c_.quiet) std::fprintf(stderr, "asperity: warning: %s\n", message.c_str());
    };
  }
  // The inputs, read and prepared (once each): the experiments pass them on as PreparedMesh.
  std::vector<ex::ExperimentInput> load_inputs() const {
    std::vector<ex::ExperimentInput> out;
    const std::vector<std::string> names = ex::mesh_names(inputs());
    for (size_t k = 0; k < names.size(); ++k) out.push_back({c_.load(inputs()[k]), names[k]});
    return out;
  }
  std::string file(const std::string& name) { return folder_.file(name); }
  int finish(const char* experiment, const ex::Report& report) {
    folder_.commit(report);
    if (!c_.quiet)
      std::fprintf(stderr, "asperity: %s experiment -> %s\n", experiment, folder_.path().c_str());
    return 0;
  }
  ex::ExperimentHooks hooks;

 private:
  const std::vector<std::string>& inputs() const {
    if (c_.args.positional().empty()) throw UsageError("missing MESH");
    return c_.args.positional();
  }
  Context& c_;
  ex::ReportFolder folder_;
};

// The roughness options of an experiment. An experiment compares meshes and levels at one
// eps, so `--scale auto` (a different eps per mesh) is refused.
RoughnessOptions experiment_roughness(const Context& c) {
  RoughnessOptions o = roughness(c.args, kRadius);
  if (o.auto_scale)
    throw UsageError(
        "--scale auto is not available for experiments, which compare meshes at "
        "one eps: give a number (asperity info prints each mesh's suggestion)");
  return o;
}

int run_masking(Context& c) {
  ex::MaskingOptions o = read_fields<ex::MaskingOptions>(c.args);
  o.roughness = experiment_roughness(c);
  o.levels = c.args.numbers("--levels", o.levels, 1e-12, 0.1);
  c.threads();
  Run run(c);
  return run.finish(
      "masking", ex::masking_report(ex::run_masking_experiment(run.load_inputs(), o, run.hooks)));
}

int run_simplification(Context& c) {
  if (c.args.value("--targets") && c.args.value("--fractions"))
    throw UsageError("give --targets or --fractions, not both");
  ex::SimplificationOptions o;
  o.fractions = c.args.numbers("--fractions", {}, 1e-6, 1.0);
  if (c.args.value("--targets")) {
    o.targets.clear();
    for (const double t : c.args.numbers("--targets", {}, 4, 1e9))
      o.targets.push_back(std::llround(t));
  }
  o.estimators.lavoue2009 = experiment_roughness(c);
  c.threads();
  Run run(c);
  return run.finish("simplification", ex::simplification_report(ex::run_simplification_experiment(
                                          run.load_inputs(), o, run.hooks)));
}

int run_estimators(Context& c) {
  if (c.args.positional().size() > 1) throw UsageError("expected one MESH");
  ex::EstimatorsOptions o;
  o.estimators.lavoue2009 = experiment_roughness(c);
  c.threads();
  Run run(c);
  const auto inputs = run.load_inputs();
  const auto result = ex::run_estimators_experiment(inputs[0], o, run.hooks);
  for (const ex::EstimatorMap& e : result.estimators) {
    const std::span<const double> x = span_of(e.values);
    const std::vector<ScalarField> fields = {{"roughness", x}, {"quality", x}};
    write_ply(run.file(e.map_file()), inputs[0].mesh, fields, colorize(x));
  }
  return run.finish("estimators", ex::estimators_report(result));
}

int run_watermark_experiment(Context& c) {
  ex::WatermarkExperimentOptions o = read_fields<ex::WatermarkExperimentOptions>(c.args);
  o.noise = c.args.numbers("--noise", o.noise, 0, 1);
  o.scaling = c.args.numbers("--scaling", o.scaling, 0, 0.99);
  o.roughness = experiment_roughness(c);
  read_fields(c.args, o.segmentation, {"regions", "max_region"});
  c.threads();
  Run run(c);
  return run.finish("watermark", ex::watermark_report(ex::run_watermark_experiment(
                                     run.load_inputs(), o, run.hooks)));
}

Help watermark_benchmark_help() {
  return experiment_help("watermark-benchmark", about("experiment watermark-benchmark"),
                         options_of<ex::WatermarkBenchmarkOptions>());
}

int run_watermark_benchmark(Context& c) {
  ex::WatermarkBenchmarkOptions o = read_fields<ex::WatermarkBenchmarkOptions>(c.args);
  o.roughness = experiment_roughness(c);
  c.threads();
  Run run(c);
  return run.finish(
      "watermark-benchmark",
      ex::watermark_benchmark_report(ex::run_watermark_benchmark(run.load_inputs(), o, run.hooks)));
}

int run_compression_experiment(Context& c) {
  ex::CompressionOptions o = read_fields<ex::CompressionOptions>(c.args);
  if (const auto t = c.args.value("--target")) o.targets = ex::parse_msdm2_targets(*t);
  c.threads();
  o.codec.threads = c.args.integer("--threads", 0, 1, 1024);
  o.draco = ex::find_draco(c.args.value("--draco"));
  if (c.args.value("--draco") && !o.draco.available() && o.draco.note.front() == '\'')
    o.draco.note = "--draco " + o.draco.note;  // "'PATH' is not an executable"
  Run run(c);
  if (!o.draco.available() && !c.quiet)
    std::fprintf(stderr, "asperity: warning: %s; Draco is left out of the comparison\n",
                 o.draco.note.c_str());
  return run.finish("compression", ex::compression_report(ex::run_compression_experiment(
                                       run.load_inputs(), o, run.hooks)));
}

const char* kExperiments =
    "masking, simplification, estimators, watermark, compression, watermark-benchmark";

}  // namespace

const Command kExperiment{
    "experiment",
    [] {
      return Help{"asperity experiment NAME ... -o DIR [options]", about("experiment"), {}};
    },
    [](Context& c) -> int {
      if (c.args.positional().empty())
        throw UsageError(std::string("missing experiment name (") + kExperiments + ")");
      throw UsageError("unknown experiment '" + c.args.positional()[0] + "' (" + kExperiments +
                       ")");
    }};
const Command kMasking{"experiment masking", masking_help, run_masking};
const Command kSimplification{"experiment simplification", simplification_help, run_simplification};
const Command kEstimators{"experiment estimators", estimators_help, run_estimators};
const Command kWatermarkExp{"experiment watermark", watermark_experiment_help,
                            run_watermark_experiment};
const Command kCompression{"experiment compression", compression_help, run_compression_experiment};
const Command kWatermarkBench{"experiment watermark-benchmark", watermark_benchmark_help,
                              run_watermark_benchmark};

}  // namespace asperity::cli
