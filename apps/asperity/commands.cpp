// `asperity roughness`, `curvature`, `info`, `compare` and `mask-noise`.

#include "cli.h"

#include <cstdio>
#include <future>
#include <span>
#include <string>
#include <vector>

#include "asperity/applications/masking.h"
#include "asperity/applications/masking_json.h"
#include "asperity/core/adjacency.h"
#include "asperity/core/stats.h"
#include "asperity/core/toolkit.h"
#include "asperity/io/colormap.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/compare.h"
#include "asperity/metrics/compare_json.h"
#include "asperity/metrics/estimators.h"
#include "asperity/runs/roughness_maps.h"
#include "asperity/runs/run_record.h"

namespace asperity::cli {
namespace {

// The options of the Lavoue 2009 method (which the rival estimators refuse): the field table,
// --scale also taking a comma list, and --all-fields.
Options lavoue2009_options() {
  Options o = options_of<RoughnessOptions>();
  o[0].metavar = "E|auto|E1,E2,..";
  o[0].help +=
      "; a comma list: one map per scale in the same files (fields roughness_E, "
      "kmax_E, ...; `quality` and the colours follow the first scale)";
  return o + Options{{"--all-fields", "", "also write kmax, kav, kmax_smoothed, kav_smoothed"}};
}

constexpr const char* kVtkHelp =
    "legacy VTK of the same mesh and fields (no `quality`), for ParaView and VisIt, whose PLY "
    "readers drop every field";

// The PLY's fields for write_vtk: `quality` is MeshLab's copy of the first one.
void write_vtk_map(const std::string& path, const TriMesh& mesh,
                   std::span<const ScalarField> fields, std::span<const Rgb> colors) {
  std::vector<ScalarField> kept;
  for (const ScalarField& f : fields)
    if (f.name != "quality") kept.push_back(f);
  write_vtk(path, mesh, kept, colors);
}

Help roughness_help() {
  return {
      "asperity roughness INPUT -o OUT.ply [options]",
      about("roughness"),
      {{"options",
        Options{
            {"-o, --output", "FILE", "output PLY (required)"},
            {"--method", "NAME",
             "lavoue2009, gl (Karni-Gotsman Laplacian), m1 (Corsini dihedral variance), m2 "
             "(Corsini multi-scale distance variance), curvature-variance (Lavoue 2006 MSDM "
             "sigma), fmpd (Wang et al. 2012) [default lavoue2009]"},
            {"--csv", "FILE",
             "CSV: vertex,roughness,kmax,kav,kav_smoothed (other methods: vertex,roughness)"},
            {"--vtk", "FILE", kVtkHelp},
            {"--json", "FILE", "JSON summary (method, statistics, smoothing fold-over, timings)"}} +
            run_options("no progress or warnings on stderr",
                        "threads [default: all cores]; results do not depend on it")},
       {"lavoue2009 options", lavoue2009_options()}}};
}

// `--method lavoue2009` (one or several scales) or a rival estimator, whose outputs are the
// lavoue2009 ones minus the curvature and smoothing fields, which these methods do not have.
int run_roughness(Context& c) {
  const RoughnessMethod method = parse_method(c.args.value("--method").value_or("lavoue2009"));
  const bool lavoue = method == RoughnessMethod::Lavoue2009;
  for (const Option& only : lavoue2009_options())
    if (!lavoue && c.args.given(only.name))
      throw UsageError(only.name + " applies only to --method lavoue2009");
  const std::string input = c.args.input(), name(method_name(method));
  // --scale E1,E2,...: one map per scale in the same outputs (fields roughness_E, JSON
  // objects roughness_E); one scale: plain field names and a flat JSON.
  const auto scale_text = c.args.value("--scale");
  const bool several = scale_text && scale_text->find(',') != std::string::npos;
  RoughnessOptions opt = roughness(c.args, {}, several);
  const std::vector<double> list = several ? scales(c.args, opt.scale) : std::vector{opt.scale};
  c.threads();
  c.inputs({input});
  const std::string out = c.args.output("OUT.ply", ".ply"), tmp_ply = c.output(out);
  const auto tmp_csv = c.optional("--csv"), tmp_json = c.optional("--json");
  const auto tmp_vtk = c.optional("--vtk");
  opt.progress = [&](const char* stage, double f) { c.progress(stage, f); };
  // The record's hash of the input reads the file once more, on more than one thread on a
  // thread of its own beside the reading and preparing, whose serial stretches leave a core
  // idle (on one thread, at the end as before); its errors (as any of load's, which come
  // first) are raised where the record is made.
  std::future<runs::InputFile> described;
  if (tmp_json)
    described = std::async(thread_count() > 1 ? std::launch::async : std::launch::deferred,
                           runs::describe_input, input);
  const PreparedMesh in = c.load(input);
  runs::RunRecord rec;  // the run record (runs/run_record.h), as batch, Dask and Python print it
  std::vector<Roughness> maps;
  Eigen::VectorXd rival;
  std::vector<ScalarField> fields, columns;
  char summary[96];
  if (lavoue) {
    maps = several ? compute_roughness(in, opt, list) : std::vector{compute_roughness(in, opt)};
    for (const Roughness& r : maps) c.warn_below_ring(input, r);
    fields = runs::roughness_fields(maps, c.args.flag("--all-fields"));
    columns = runs::roughness_columns(maps);
    if (tmp_json) rec = runs::roughness_record(described.get(), in.report, maps);
    std::snprintf(summary, sizeof summary, several ? "%.0f scales" : "roughness max %.4g (1/L)",
                  several ? static_cast<double>(list.size()) : maps[0].roughness.maxCoeff());
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    rival = estimate_roughness(in, method);
    fields = {{"roughness", span_of(rival)}, {"quality", span_of(rival)}};
    columns = {fields[0]};
    if (tmp_json) rec.input = described.get();
    rec.method = name;
    rec.mesh = in.report;
    rec.maps.push_back(runs::estimator_map(summarize(span_of(rival)), seconds_since(t0)));
    rec.threads = thread_count();
    std::snprintf(summary, sizeof summary, "%s max %.4g", name.c_str(), rival.maxCoeff());
  }
  const std::vector<Rgb> colors = colorize(span_of(lavoue ? maps[0].roughness : rival));
  write_ply(tmp_ply, in.mesh, fields, colors);
  if (tmp_vtk) write_vtk_map(*tmp_vtk, in.mesh, fields, colors);
  if (tmp_csv) write_csv(*tmp_csv, columns);
  const double total = seconds_since(c.start);
  if (tmp_json) {
    rec.read_seconds = in.read_seconds, rec.total_seconds = total;
    rec.peak_rss_bytes = peak_rss_bytes();
    write_text_file(*tmp_json, runs::to_json(rec).str() + "\n");
  }
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: %lld vertices, %s, %.2f s -> %s\n", input.c_str(),
                 static_cast<long long>(in.report.vertices), summary, total, out.c_str());
  return 0;
}

Help curvature_help() {
  return {"asperity curvature INPUT -o OUT.ply [options]",
          about("curvature"),
          {{"options",
            Options{{"-o, --output", "FILE", "output PLY (required)"}} +
                options_of<CurvatureOptions>() +
                Options{{"--csv", "FILE", "CSV: vertex,kmin,kmax"}, {"--vtk", "FILE", kVtkHelp}} +
                run_options("no progress or warnings on stderr")}}};
}

int run_curvature(Context& c) {
  const std::string input = c.args.input();
  CurvatureOptions opt = read_fields<CurvatureOptions>(c.args);
  if (c.args.value("--radius-absolute") && !(opt.radius_absolute > 0))
    throw UsageError("--radius-absolute must be positive");
  opt.directions = false;
  c.threads();
  c.inputs({input});
  const std::string out = c.args.output("OUT.ply", ".ply"), tmp_ply = c.output(out);
  const auto tmp_csv = c.optional("--csv"), tmp_vtk = c.optional("--vtk");
  const PreparedMesh in = c.load(input);
  const Curvature k = compute_curvature(in, opt);
  const char* unit = "1/input unit";  // a sphere of radius r: 1/r
  const std::vector<ScalarField> fields = {{"kmin", span_of(k.k_min), unit},
                                           {"kmax", span_of(k.k_max), unit},
                                           {"quality", span_of(k.k_max), unit}};
  const std::vector<Rgb> colors = colorize(span_of(k.k_max));
  write_ply(tmp_ply, in.mesh, fields, colors);
  if (tmp_vtk) write_vtk_map(*tmp_vtk, in.mesh, fields, colors);
  if (tmp_csv) write_csv(*tmp_csv, std::span(fields).first(2));
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: radius %.4g, kmax max %.4g -> %s\n", input.c_str(),
                 k.radius, k.k_max.maxCoeff(), out.c_str());
  return 0;
}

Help info_help() {
  return {"asperity info INPUT [--json FILE]",
          about("info"),
          {{"options", {{"--json", "FILE", "the same, as JSON"}}}}};
}

int run_info(Context& c) {
  const std::string input = c.args.input();
  c.inputs({input});
  const auto tmp_json = c.optional("--json");
  const PreparedMesh in = read_prepared_mesh(input);  // not load(): info prints no warning
  const MeshReport& r = in.report;
  const ScaleSuggestion scale = suggest_scale(in);
  std::fputs(runs::info_text(input, r, scale).c_str(), stdout);
  if (tmp_json) write_text_file(*tmp_json, runs::info_json(input, r, scale).str() + "\n");
  return c.commit();
}

Help compare_help() {
  return {"asperity compare REFERENCE TEST --metric METRIC [options]",
          about("compare"),
          {{"options",
            options_of<CompareOptions>() +
                Options{{"--json", "FILE",
                         R"({"metric", "value", "reference", "test", "parameters", "timings_s"})"},
                        {"--map", "FILE.ply",
                         "TEST with a float vertex property `scalar_distortion` (msdm: local "
                         "LMSDM; msdm2: local LMSDM2 of TEST matched onto REFERENCE; "
                         "rms/hausdorff: distance to REFERENCE's surface in L) and colours"}} +
                run_options("no warnings on stderr")}}};
}

int run_compare(Context& c) {
  if (c.args.positional().size() != 2) throw UsageError("expected REFERENCE and TEST");
  const std::string ref_path = c.args.positional()[0], test_path = c.args.positional()[1];
  if (!c.args.value("--metric"))
    throw UsageError("--metric must be " + enum_list<MeshMetric>() + " (required)");
  const CompareOptions o = read_fields<CompareOptions>(c.args);
  validate(o);
  c.threads();
  c.inputs({ref_path, test_path});
  const auto map = c.args.value("--map");
  if (map) require_extension("--map", *map, ".ply");
  const auto tmp_json = c.optional("--json"), tmp_map = c.optional("--map");
  const PreparedMesh ref = c.load(ref_path), test = c.load(test_path);
  const auto t0 = std::chrono::steady_clock::now();
  const Comparison r = compare_meshes(ref.mesh, test.mesh, o, &ref.report, &test.report);
  const double t_metric = seconds_since(t0);
  if (tmp_map) {
    // MSDM and MSDM2 are unitless; the distances are in L.
    const std::string unit =
        o.metric == MeshMetric::Rms || o.metric == MeshMetric::Hausdorff ? "L" : "";
    const std::vector<ScalarField> fields = {{"distortion", span_of(r.local), unit},
                                             {"quality", span_of(r.local), unit}};
    write_ply(*tmp_map, test.mesh, fields, colorize(span_of(r.local)));
  }
  c.json(tmp_json, to_json(r, ref_path, test_path)
                       .add("timings_s", Json()
                                             .add("read", ref.read_seconds + test.read_seconds)
                                             .add("metric", t_metric)
                                             .add("total", seconds_since(c.start))));
  c.commit();
  std::printf("%s %.9g\n", mesh_metric_name(o.metric).c_str(), r.value);
  return 0;
}

Help mask_noise_help() {
  return {"asperity mask-noise INPUT -o OUT --on rough|smooth --rms R [options]",
          about("mask-noise"),
          {{"options", Options{{"-o, --output", "FILE", "output mesh (required)"}} +
                           options_of<MaskNoiseOptions>() + radius_options() +
                           Options{{"--json", "FILE", "classes, amplitude, achieved RMS"}} +
                           run_options("no warnings on stderr")}}};
}

int run_mask_noise(Context& c) {
  const std::string input = c.args.input(), out = c.args.output();
  if (!c.args.value("--on")) throw UsageError("--on must be rough or smooth");
  if (!c.args.value("--rms")) throw UsageError("missing --rms R");
  const MaskNoiseOptions mo = read_fields<MaskNoiseOptions>(c.args);
  const RoughnessOptions ro = roughness(c.args, kRadius);
  c.threads();
  c.inputs({input});
  const std::string tmp_out = c.output(out);
  const auto tmp_json = c.optional("--json");
  const PreparedMesh in = c.load(input);
  const Roughness r = compute_roughness(in, ro);
  c.warn_below_ring(input, r);
  const MaskNoiseResult noised = mask_noise(in.mesh, span_of(r.roughness), mo);
  write_mesh(tmp_out, TriMesh{noised.V, in.mesh.F});
  c.json(tmp_json, Json().add("input", input).add("output", out).merge(to_json(noised, mo, r, ro)),
         false);
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: noise on %lld %s vertices, a = %.4g L, RMS %.4g L -> %s\n",
                 input.c_str(), static_cast<long long>(noised.noised_vertices),
                 std::string(name_of(mo.target)).c_str(), noised.amplitude, noised.achieved_rms,
                 out.c_str());
  return 0;
}

}  // namespace

const Command kRoughness{"roughness", roughness_help, run_roughness};
const Command kCurvature{"curvature", curvature_help, run_curvature};
const Command kInfo{"info", info_help, run_info};
const Command kCompare{"compare", compare_help, run_compare};
const Command kMaskNoise{"mask-noise", mask_noise_help, run_mask_noise};

}  // namespace asperity::cli
