// `asperity batch`: the roughness map of many meshes, one output per mesh, a summary table,
// failures recorded without stopping the run, and resumption after a kill.

#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/experiments/report.h"
#include "asperity/io/colormap.h"
#include "asperity/io/json.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"
#include "cli.h"
#include "commands.h"

namespace asperity::cli {
namespace {

namespace fs = std::filesystem;

std::string batch_help() {
  return help_text(
      R"(usage: asperity batch INPUT... -o DIR [options]
       asperity batch --list FILE -o DIR [options]

The roughness map of every mesh: DIR/NAME.ply (as asperity roughness writes it; with several
scales one field roughness_EPS per scale, `quality` and the colours follow the first) and
DIR/NAME.json (statistics per scale, timings), NAME being the input's file name without its
extension (made unique with _2, _3, ...). DIR/summary.csv and DIR/summary.jsonl list every
mesh: status (ok, skipped: done by an earlier run, failed), vertices, faces, seconds, and
max, mean and p99 of each scale. A mesh that fails is reported and the others go on; the
exit status is 2 when any failed. Re-running the same command skips the meshes whose
outputs are complete for the same options (resumable after a kill).

options:
  -o, --output DIR          output folder (required; created if missing)
  --list FILE               inputs, one path per line (blank lines and # comments skipped)
  --scale E[,E...]          roughness scales eps, fractions of L [default {scale}]
  --jobs N                  meshes computed at once [default 1]; the cores are shared
                            between them; outputs do not depend on it
)" + radius_rule_help() +
          R"(  --smoothing VARIANT       robust or literal (see asperity roughness --help)
  --iterations N            Taubin iterations [default {iterations}]
  --fix-boundary            keep boundary vertices in place while smoothing
  --threads N               threads in all [default: all cores]
  --quiet                   no progress on stderr
)",
      {{"scale", num(RoughnessOptions{}.scale)},
       {"iterations", num(RoughnessOptions{}.smoothing.iterations)}});
}

std::vector<double> parse_scales(const Args& args, double fallback) {
  const auto text = args.value("--scale");
  if (!text) return {fallback};
  std::vector<double> out;
  std::stringstream in(*text);
  std::string one;
  while (std::getline(in, one, ',')) {
    const double x = to_number(one).value_or(0);
    if (!(x > 0 && x <= 0.25))
      throw UsageError("--scale needs numbers in (0, 0.25] separated by commas, got '" + *text +
                       "'");
    for (const double y : out)
      if (y == x) throw UsageError("--scale lists " + one + " twice");
    out.push_back(x);
  }
  if (out.empty()) throw UsageError("--scale needs at least one value");
  return out;
}

std::vector<std::string> read_list(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open the list '" + path + "'");
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    out.push_back(line);
  }
  return out;
}

// A CSV field: quoted, inner quotes doubled (RFC 4180).
std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s)
    out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

std::string g9(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

struct Job {
  std::string input, name;
  // Filled by the run:
  std::string status = "failed", error, csv_row, json_line;
  double seconds = 0;
};

// Everything that changes the outputs: a finished mesh is skipped only when its record
// was made with the same fingerprint.
std::string fingerprint(const RoughnessArgs& r, const std::vector<double>& scales) {
  std::string s = "asperity " ASPERITY_VERSION " rule=" + r.rule +
                  " radius=" + g9(r.options.curvature_radius) + " smoothing=" + r.smoothing +
                  " iterations=" + std::to_string(r.options.smoothing.iterations) +
                  " fix_boundary=" + std::to_string(r.options.smoothing.fix_boundary) + " scales=";
  for (const double e : scales) s += g9(e) + ",";
  return s;
}

class Batch {
 public:
  Batch(std::string dir, RoughnessArgs rough, std::vector<double> scales, bool quiet)
      : dir_(std::move(dir)),
        rough_(std::move(rough)),
        scales_(std::move(scales)),
        quiet_(quiet),
        fingerprint_(fingerprint(rough_, scales_)) {}

  std::string path(const Job& job, const char* ext) const { return dir_ + "/" + job.name + ext; }
  std::string record(const Job& job) const { return dir_ + "/.asperity-batch/" + job.name; }

  // True when an earlier run finished this mesh with the same options: its record holds
  // the fingerprint, the CSV row and the JSON line, and both outputs exist.
  bool resume(Job& job) const {
    std::ifstream in(record(job));
    std::string fp, csv, json;
    if (!std::getline(in, fp) || !std::getline(in, csv) || !std::getline(in, json)) return false;
    if (fp != fingerprint_ || !fs::exists(path(job, ".ply")) || !fs::exists(path(job, ".json")))
      return false;
    job.status = "skipped";
    job.csv_row = csv;
    job.json_line = json;
    return true;
  }

  void run(Job& job) const {
    const auto t0 = std::chrono::steady_clock::now();
    Outputs outputs({job.input});
    const std::string tmp_ply = outputs.add(path(job, ".ply"));
    const std::string tmp_json = outputs.add(path(job, ".json"));
    const Loaded in = load(job.input, true);
    std::vector<Roughness> maps;
    for (const double e : scales_) {
      RoughnessOptions o = rough_.options;
      o.scale = e;
      maps.push_back(compute_roughness(in.mesh, o));
    }
    // Fields: as `asperity roughness` for one scale; one roughness_EPS per scale otherwise.
    std::vector<ScalarField> fields;
    std::vector<std::string> names;
    for (size_t k = 0; k < scales_.size(); ++k)
      names.push_back(scales_.size() == 1 ? "roughness" : "roughness_" + num(scales_[k]));
    for (size_t k = 0; k < maps.size(); ++k)
      fields.push_back({names[k], span_of(maps[k].roughness)});
    fields.push_back({"quality", span_of(maps[0].roughness)});
    write_ply(tmp_ply, in.mesh, fields, colorize(span_of(maps[0].roughness)));

    Json j;
    j.add("input", job.input)
        .add("vertices", in.report.vertices)
        .add("faces", in.report.faces)
        .add("bbox_side", in.report.bbox.max_side())
        .add("mean_edge", maps[0].mean_edge)
        .add("radius_rule", rough_.rule)
        .add("smoothing_variant", rough_.smoothing);
    std::string csv = csv_quote(job.name) + "," + csv_quote(job.input) + ",ok," +
                      std::to_string(in.report.vertices) + "," + std::to_string(in.report.faces);
    std::string line = "{\"mesh\": " + json_quote(job.name) +
                       ", \"input\": " + json_quote(job.input) +
                       ", \"status\": \"ok\", \"vertices\": " + std::to_string(in.report.vertices) +
                       ", \"faces\": " + std::to_string(in.report.faces);
    for (size_t k = 0; k < maps.size(); ++k) {
      const Eigen::VectorXd& r = maps[k].roughness;
      const std::span<const double> s = span_of(r);
      j.add(names[k],
            stats(s)
                .add("scale", scales_[k])
                .add("curvature_radius", maps[k].curvature_radius)
                .add("windows_below_ring", static_cast<int64_t>(maps[k].windows_below_ring)));
      double sum = 0;  // in index order, as stats() and the Python module's `stats`
      for (const double x : s) sum += x;
      const double mean = s.empty() ? 0.0 : sum / static_cast<double>(s.size());
      const double p99 = percentile(s, 99);
      csv += "," + g9(r.maxCoeff()) + "," + g9(mean) + "," + g9(p99);
      line += ", " + json_quote(names[k]) + ": {\"scale\": " + g9(scales_[k]) +
              ", \"max\": " + g9(r.maxCoeff()) + ", \"mean\": " + g9(mean) +
              ", \"p99\": " + g9(p99) + "}";
    }
    job.seconds = seconds_since(t0);
    j.add("timings_s", Json().add("read", in.read_seconds).add("total", job.seconds))
        .add("version", std::string(ASPERITY_VERSION));
    write_text_file(tmp_json, j.str() + "\n");
    outputs.commit();
    job.status = "ok";
    job.csv_row = csv;
    job.json_line = line + "}";
    // The record comes last: a kill before it makes the next run redo this mesh.
    write_text_file(record(job), fingerprint_ + "\n" + csv + "\n" + job.json_line + "\n");
  }

  std::string csv_header() const {
    std::string h = "mesh,input,status,vertices,faces";
    for (const double e : scales_) {
      const std::string n = scales_.size() == 1 ? "roughness" : "roughness_" + num(e);
      h += "," + n + "_max," + n + "_mean," + n + "_p99";
    }
    return h + ",seconds,error";
  }

  bool quiet() const { return quiet_; }

 private:
  std::string dir_;
  RoughnessArgs rough_;
  std::vector<double> scales_;
  bool quiet_;
  std::string fingerprint_;
};

}  // namespace

int run_batch(int argc, char** argv) {
  if (wants_help(argc, argv)) return std::fputs(batch_help().c_str(), stdout), 0;
  const Args args(argc, argv, 2,
                  {"-o", "--output", "--list", "--scale", "--jobs", "--radius-rule",
                   "--curvature-radius", "--smoothing", "--iterations", "--threads"},
                  {"--fix-boundary", "--quiet"});
  std::vector<std::string> inputs = args.positional();
  if (const auto list = args.value("--list")) {
    const std::vector<std::string> listed = read_list(*list);
    inputs.insert(inputs.end(), listed.begin(), listed.end());
  }
  if (inputs.empty()) throw UsageError("no input mesh (give paths or --list FILE)");
  const std::string dir = args.output("DIR");
  RoughnessArgs rough = roughness_args(args, true, false);
  const std::vector<double> scales = parse_scales(args, rough.options.scale);
  rough.options.scale = scales[0];
  const int jobs = args.integer("--jobs", 1, 1, 256);
  apply_threads(args);
  const bool quiet = args.flag("--quiet");
  std::error_code ec;
  fs::create_directories(dir + "/.asperity-batch", ec);
  if (ec) throw IoError("cannot create '" + dir + "': " + ec.message());

  std::vector<Job> work;
  const std::vector<std::string> names = experiments::mesh_names(inputs);
  for (size_t i = 0; i < inputs.size(); ++i) {
    Job job;
    job.input = inputs[i];
    job.name = names[i];
    work.push_back(std::move(job));
  }
  const Batch batch(dir, rough, scales, quiet);

  // Workers take meshes in input order; each one has its share of the threads (an OpenMP
  // thread count is per calling thread, so the workers do not disturb each other).
  const int total_threads = thread_count();
  const int per_job = std::max(1, total_threads / jobs);
  std::atomic<size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex print;
  auto worker = [&] {
    set_thread_count(per_job);
    for (size_t i; (i = next++) < work.size();) {
      Job& job = work[i];
      try {
        if (!batch.resume(job)) batch.run(job);
      } catch (const std::bad_alloc&) {
        job.error = "out of memory";
      } catch (const std::exception& e) {
        job.error = e.what();
      }
      const int done = ++finished;
      if (!quiet) {
        const std::lock_guard<std::mutex> lock(print);
        std::fprintf(stderr, "asperity: batch [%d/%zu] %s: %s", done, work.size(),
                     job.input.c_str(), job.status.c_str());
        if (job.status == "ok") std::fprintf(stderr, ", %.2f s", job.seconds);
        if (!job.error.empty()) std::fprintf(stderr, ": %s", job.error.c_str());
        std::fputc('\n', stderr);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(jobs, static_cast<int>(work.size())); ++t)
    pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  std::string csv = batch.csv_header() + "\n", jsonl;
  int failed = 0;
  for (const Job& job : work) {
    if (job.status == "failed") {
      ++failed;
      csv += csv_quote(job.name) + "," + csv_quote(job.input) + ",failed,,";
      for (size_t k = 0; k < scales.size(); ++k) csv += ",,,";
      csv += ",," + csv_quote(job.error) + "\n";
      jsonl += "{\"mesh\": " + json_quote(job.name) + ", \"input\": " + json_quote(job.input) +
               ", \"status\": \"failed\", \"error\": " + json_quote(job.error) + "}\n";
      continue;
    }
    std::string row = job.csv_row, line = job.json_line;
    if (job.status == "skipped") {  // the record says ok: say what this run did
      row.replace(row.find(",ok,"), 4, ",skipped,");
      line.replace(line.find("\"ok\""), 4, "\"skipped\"");
    }
    csv += row + "," + (job.status == "ok" ? g9(job.seconds) : "") + ",\n";
    line.pop_back();
    jsonl += line + ", \"seconds\": " + (job.status == "ok" ? g9(job.seconds) : "null") + "}\n";
  }
  write_text_file(dir + "/summary.csv", csv);
  write_text_file(dir + "/summary.jsonl", jsonl);
  if (!quiet)
    std::fprintf(stderr, "asperity: batch: %zu meshes, %d failed -> %s/summary.csv\n", work.size(),
                 failed, dir.c_str());
  return failed ? 2 : 0;
}

}  // namespace asperity::cli
