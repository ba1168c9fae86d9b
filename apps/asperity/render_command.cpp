// `asperity render`, `asperity report` and `asperity batch`: pictures, the HTML page and the
// maps of many meshes (render/render.h, render/report.h, runs/batch.h).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "asperity/render/render.h"
#include "asperity/render/report.h"
#include "asperity/runs/batch.h"
#include "asperity/runs/input_maps.h"
#include "asperity/runs/run_record.h"
#include "cli.h"

namespace asperity::cli {
namespace {

namespace fs = std::filesystem;
namespace runs = asperity::runs;

// The roughness options of the commands that compute maps of many kinds: every field.
Options map_options(const std::string& scale_metavar, const std::string& scale_help) {
  Options o = options_of<RoughnessOptions>();
  o[0].metavar = scale_metavar;
  o[0].help = scale_help + " [default " + num(RoughnessOptions{}.scale) + "]";
  return o + run_options("no progress, summary or warnings on stderr",
                         "threads in all [default: all cores]");
}

Help render_help() {
  const RenderOptions d;
  return {"asperity render INPUT -o OUT.png [options]",
          about("render"),
          {{"options",
            Options{{"-o, --output", "FILE", "output picture, must end in .png (required)"},
                    {"--field", "NAME",
                     "vertex property to show [default roughness]; computed when INPUT lacks it: "
                     "roughness, kmax, kav, kmax_smoothed, kav_smoothed"},
                    {"--view", "V",
                     enum_list<View>("|") + "|all, or a comma list [default front]; all = front, "
                                            "back, left, right, top, iso in a 3 x 2 grid"},
                    {"--size", "W[xH]",
                     "picture size in pixels [default " + num(d.width) + "x" + num(d.height) +
                         ", " + num(kMinPicture) + "-" + num(kMaxPicture) +
                         " each]; W alone keeps the default aspect (height at least " +
                         num(kMinPicture) + ")"},
                    {"--range", "R",
                     "auto (1st-99th percentile, as the PLY colours) or LO,HI [default auto]"},
                    {"--title", "TEXT",
                     "caption above the views [default: INPUT's name, the field, eps]"}} +
                options_of<RenderOptions>()},
           {"roughness options (when the map is computed; a map read from a PLY is captioned "
            "with the eps its header names)",
            map_options("E|auto", "roughness scale eps, fraction of L")}}};
}

int run_render(Context& c) {
  const std::string input = c.args.input(), out = c.args.output("OUT.png", ".png");
  RenderOptions ro = read_fields<RenderOptions>(c.args);
  ro.field = c.args.value("--field").value_or(ro.field);
  if (const auto v = c.args.value("--view")) ro.views = parse_views(split_list(*v));
  if (const auto s = c.args.value("--size")) parse_picture_size(*s, ro);
  if (const auto r = c.args.value("--range")) parse_value_range(*r, ro);
  const RoughnessOptions rough = roughness(c.args);
  c.threads();
  c.inputs({input});
  const std::string tmp = c.output(out);
  const runs::InputMaps in = runs::read_maps(input, rough, ro.field);
  c.warn(input, in.report);
  for (const Roughness& r : in.computed) c.warn_below_ring(input, r);
  const VertexField& f = *std::find_if(in.fields.begin(), in.fields.end(),
                                       [&](const VertexField& v) { return v.name == ro.field; });
  ro.unit = f.unit.empty() ? field_unit(f.name) : f.unit;
  const double e = std::isfinite(f.scale) ? f.scale : field_scale(f.name);  // the map's own eps
  ro.title = c.args.value("--title").value_or(
      default_title(fs::path(input).filename().string(), ro.field, e));
  const Image image = render_field(in.mesh, f.values, ro);
  write_png(tmp, image);
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: %s, %dx%d, %.2f s -> %s\n", input.c_str(), ro.field.c_str(),
                 image.width, image.height, seconds_since(c.start), out.c_str());
  return 0;
}

Help report_help() {
  return {
      "asperity report INPUT... -o OUT.html [options]",
      about("report"),
      {{"options", Options{{"-o, --output", "FILE", "output page, must end in .html (required)"},
                           {"--title", "TEXT", "the page's title [default: the input names]"}} +
                       options_of<ReportOptions>()},
       {"roughness options (when maps are computed)",
        map_options("E[,E...]", "roughness scales eps, fractions of L, each in [1e-6, 0.25]")}}};
}

int run_report(Context& c) {
  if (c.args.positional().empty()) throw UsageError("report: no INPUT given");
  const std::string out = c.args.output("OUT.html", ".html");
  if (!report_viewer_available())
    throw UsageError(
        "this asperity was built without the report viewer: node and npm were not found when "
        "it was built (scripts/install-deps installs them; then rebuild)");
  ReportOptions ro = read_fields<ReportOptions>(c.args);
  const std::vector<double> list = scales(c.args, RoughnessOptions{}.scale);
  RoughnessOptions rough = roughness(c.args, {}, true);
  c.threads();
  c.inputs(c.args.positional());
  const std::string tmp = c.output(out);
  std::vector<runs::InputMaps> inputs;
  std::vector<std::vector<ReportField>> fields;
  std::vector<std::string> details;
  std::string names;
  for (const std::string& path : c.args.positional()) {
    const auto t_mesh = std::chrono::steady_clock::now();
    runs::InputMaps in = runs::read_maps(path, rough);
    c.warn(path, in.report);
    if (fields.push_back(report_fields(std::move(in.fields))); fields.back().empty()) {
      runs::compute_maps(in, rough, list);
      fields.back() = report_fields(std::move(in.fields));
    }
    std::string detail;
    if (in.computed.empty()) {
      // A map written by asperity: its run's JSON, when it lies beside it.
      const fs::path json = fs::path(path).replace_extension(".json");
      if (fs::is_regular_file(json)) detail = read_file(json.string());
    } else {
      // The run record of `asperity roughness --json` (runs/run_record.h), this run's timings.
      for (const Roughness& r : in.computed) c.warn_below_ring(path, r);
      runs::RunRecord rec =
          runs::roughness_record(runs::describe_input(path), in.report, in.computed);
      rec.total_seconds = seconds_since(t_mesh);
      detail = runs::to_json(rec).str();
    }
    names += (names.empty() ? "" : ", ") + fs::path(path).filename().string();
    inputs.push_back(std::move(in));
    details.push_back(std::move(detail));
  }
  ro.title = c.args.value("--title").value_or("asperity report: " + names);
  std::vector<ReportMesh> meshes;
  for (size_t k = 0; k < inputs.size(); ++k)
    meshes.push_back({fs::path(c.args.positional()[k]).filename().string(), &inputs[k].mesh,
                      fields[k], details[k]});
  const std::string page = report_html(meshes, ro);
  write_text_file(tmp, page);
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: report of %zu mesh%s, %.1f MB, %.2f s -> %s\n", inputs.size(),
                 inputs.size() == 1 ? "" : "es", static_cast<double>(page.size()) / 1e6,
                 seconds_since(c.start), out.c_str());
  return 0;
}

Help batch_help() {
  return {
      "asperity batch INPUT... -o DIR [options]\n"
      "       asperity batch --list FILE -o DIR [options]",
      about("batch"),
      {{"options", Options{{"-o, --output", "DIR", "output folder (required; created if missing)"},
                           {"--list", "FILE",
                            "inputs, one path per line (blank lines and # comments skipped)"}} +
                       options_of<runs::BatchOptions>()},
       {"roughness options", map_options("E[,E...]", "roughness scales eps, fractions of L")}}};
}

int run_batch(Context& c) {
  std::vector<std::string> inputs = c.args.positional();
  if (const auto list = c.args.value("--list")) {
    const std::vector<std::string> listed = runs::read_path_list(*list);
    inputs.insert(inputs.end(), listed.begin(), listed.end());
  }
  if (inputs.empty()) throw UsageError("no input mesh (give paths or --list FILE)");
  runs::BatchOptions options = read_fields<runs::BatchOptions>(c.args);
  options.output_dir = c.args.output("DIR");
  options.roughness = roughness(c.args, {}, true);
  options.scales = scales(c.args, options.roughness.scale);
  options.roughness.scale = options.scales[0];
  c.threads();
  runs::validate(options);
  runs::BatchHooks hooks;
  if (!c.quiet)
    hooks.finished = [](const runs::BatchMesh& m, size_t done, size_t total) {
      std::fprintf(stderr, "asperity: batch [%zu/%zu] %s: %s", done, total, m.input.c_str(),
                   std::string(runs::batch_status_name(m.status)).c_str());
      if (m.status == runs::BatchStatus::Ok) std::fprintf(stderr, ", %.2f s", m.seconds);
      if (!m.error.empty()) std::fprintf(stderr, ": %s", m.error.c_str());
      std::fputc('\n', stderr);
    };
  const runs::BatchResult result = runs::run_batch(inputs, options, hooks);
  if (!c.quiet)
    std::fprintf(stderr, "asperity: batch: %zu meshes, %d failed -> %s/summary.csv\n",
                 result.meshes.size(), result.failed(), options.output_dir.c_str());
  return result.failed() ? 2 : 0;
}

}  // namespace

const Command kRender{"render", render_help, run_render};
const Command kReport{"report", report_help, run_report};
const Command kBatch{"batch", batch_help, run_batch};

}  // namespace asperity::cli
