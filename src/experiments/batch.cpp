#include "asperity/experiments/batch.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/experiments/report.h"
#include "asperity/experiments/roughness_maps.h"
#include "asperity/io/colormap.h"
#include "asperity/io/json.h"
#include "asperity/io/mesh_io.h"
#include "asperity/io/output_files.h"
#include "experiments/common.h"

namespace asperity::experiments {
namespace {

namespace fs = std::filesystem;

// A CSV field: quoted, inner quotes doubled (RFC 4180).
std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s)
    out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

// The numbers of the summaries: "%.9g" (as Json), null when not finite.
std::string g9(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// Everything that changes the outputs: a finished mesh is skipped only when its record
// was made with the same fingerprint.
std::string fingerprint(const RoughnessOptions& r, const std::vector<double>& scales) {
  std::string s = "asperity " ASPERITY_VERSION " rule=" + radius_rule_label(r.radius_rule) +
                  " radius=" + g9(r.curvature_radius) +
                  " smoothing=" + smoothing_variant_label(r.smoothing.variant) +
                  " iterations=" + std::to_string(r.smoothing.iterations) +
                  " fix_boundary=" + std::to_string(r.smoothing.fix_boundary) + " scales=";
  for (const double e : scales) s += g9(e) + ",";
  return s;
}

// The fields of a summary row `"name","input",status,V,F,max,mean,p99,...` (quoted fields
// unquoted), with the offset where the status begins; empty when the row is malformed.
std::vector<std::string> csv_fields(const std::string& row, size_t& status_at) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i <= row.size()) {
    if (out.size() == 2) status_at = i;
    std::string field;
    if (i < row.size() && row[i] == '"') {
      for (++i;; ++i) {
        if (i >= row.size()) return {};
        if (row[i] == '"' && (i + 1 >= row.size() || row[i + 1] != '"')) break;
        if (row[i] == '"') ++i;
        field += row[i];
      }
      ++i;
      if (i < row.size() && row[i] != ',') return {};
    } else {
      const size_t end = std::min(row.find(',', i), row.size());
      field = row.substr(i, end - i);
      i = end;
    }
    out.push_back(std::move(field));
    ++i;
  }
  return out;
}

double number(const std::string& text) {
  if (text == "null") return std::nan("");
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) throw FormatError("bad number");
  return x;
}

// One mesh of the batch: its public result, and its summary row and line (status "ok";
// the summaries say what this run did).
struct Job {
  BatchMesh mesh;
  std::string csv_row, json_line;
  size_t csv_status_at = 0;
};

class Batch {
 public:
  Batch(const BatchOptions& o, std::vector<double> scales)
      : dir_(o.output_dir),
        rough_(o.roughness),
        scales_(std::move(scales)),
        fingerprint_(fingerprint(rough_, scales_)) {}

  std::string path(const Job& job, const char* ext) const {
    return dir_ + "/" + job.mesh.name + ext;
  }
  std::string record(const Job& job) const { return dir_ + "/.asperity-batch/" + job.mesh.name; }

  // True when an earlier run finished this mesh with the same options: its record holds
  // the fingerprint, the CSV row and the JSON line, and both outputs exist.
  bool resume(Job& job) const {
    std::ifstream in(record(job));
    std::string fp, csv, json;
    if (!std::getline(in, fp) || !std::getline(in, csv) || !std::getline(in, json)) return false;
    if (fp != fingerprint_ || !fs::exists(path(job, ".ply")) || !fs::exists(path(job, ".json")))
      return false;
    // The counts and statistics of the result, read back from the row.
    size_t status_at = 0;
    const std::vector<std::string> f = csv_fields(csv, status_at);
    if (f.size() != 5 + 3 * scales_.size() || f[2] != "ok") return false;
    BatchMesh& m = job.mesh;
    try {
      m.vertices = std::llround(number(f[3]));
      m.faces = std::llround(number(f[4]));
      m.scales.clear();
      for (size_t k = 0; k < scales_.size(); ++k)
        m.scales.push_back(
            {scales_[k], number(f[5 + 3 * k]), number(f[6 + 3 * k]), number(f[7 + 3 * k])});
    } catch (const FormatError&) {
      return false;
    }
    m.status = BatchStatus::Skipped;
    job.csv_row = csv;
    job.csv_status_at = status_at;
    job.json_line = json;
    return true;
  }

  void run(Job& job) const {
    const auto t0 = std::chrono::steady_clock::now();
    BatchMesh& m = job.mesh;
    OutputFiles outputs({m.input});
    const std::string tmp_ply = outputs.add(path(job, ".ply"));
    const std::string tmp_json = outputs.add(path(job, ".json"));
    const auto t_read = std::chrono::steady_clock::now();
    const TriMesh mesh = read_mesh(m.input);
    const double read_seconds = seconds_since(t_read);
    require_valid(mesh);
    const MeshReport report = analyze(mesh);
    const std::vector<Roughness> maps = compute_roughness(mesh, rough_, scales_);
    // Fields: as `asperity roughness` for one scale; one roughness_EPS per scale otherwise.
    write_ply(tmp_ply, mesh, roughness_fields(maps, false), colorize(span_of(maps[0].roughness)));

    Json j;
    j.add("input", m.input)
        .add("vertices", report.vertices)
        .add("faces", report.faces)
        .add("bbox_side", report.bbox.max_side())
        .add("mean_edge", maps[0].mean_edge)
        .add("radius_rule", radius_rule_label(rough_.radius_rule))
        .add("smoothing_variant", smoothing_variant_label(rough_.smoothing.variant));
    std::string csv = csv_quote(m.name) + "," + csv_quote(m.input) + ",";
    job.csv_status_at = csv.size();
    csv += "ok," + std::to_string(report.vertices) + "," + std::to_string(report.faces);
    std::string line = "{\"mesh\": " + json_quote(m.name) + ", \"input\": " + json_quote(m.input) +
                       ", \"status\": \"ok\", \"vertices\": " + std::to_string(report.vertices) +
                       ", \"faces\": " + std::to_string(report.faces);
    m.vertices = report.vertices;
    m.faces = report.faces;
    m.scales.clear();
    for (size_t k = 0; k < maps.size(); ++k) {
      const Summary s = summarize(span_of(maps[k].roughness));
      m.scales.push_back({scales_[k], s.max, s.mean, s.p99});
      const std::string name = "roughness" + map_suffix(maps, k);
      j.add(name, to_json(s)
                      .add("scale", scales_[k])
                      .add("curvature_radius", maps[k].curvature_radius)
                      .add("windows_below_ring", static_cast<int64_t>(maps[k].windows_below_ring)));
      for (const double x : {s.max, s.mean, s.p99}) {  // piecewise: GCC 12 -Wrestrict at -O3
        csv += ',';
        csv += g9(x);
      }
      line += ", " + json_quote(name) + ": {\"scale\": " + g9(scales_[k]) +
              ", \"max\": " + g9(s.max) + ", \"mean\": " + g9(s.mean) + ", \"p99\": " + g9(s.p99) +
              "}";
    }
    m.seconds = seconds_since(t0);
    j.add("timings_s", Json().add("read", read_seconds).add("total", m.seconds))
        .add("version", std::string(ASPERITY_VERSION));
    write_text_file(tmp_json, j.str() + "\n");
    outputs.commit();
    m.status = BatchStatus::Ok;
    job.csv_row = csv;
    job.json_line = line + "}";
    // The record comes last: a kill before it makes the next run redo this mesh.
    write_text_file(record(job), fingerprint_ + "\n" + csv + "\n" + job.json_line + "\n");
  }

  std::string csv_header() const {
    std::string h = "mesh,input,status,vertices,faces";
    for (size_t k = 0; k < scales_.size(); ++k) {
      const std::string n =
          "roughness" + (scales_.size() == 1 ? std::string() : scale_suffix(scales_[k]));
      h += "," + n + "_max," + n + "_mean," + n + "_p99";
    }
    return h + ",seconds,error";
  }

  // The rows of summary.csv and summary.jsonl for one mesh.
  void summarise(const Job& job, std::string& csv, std::string& jsonl) const {
    const BatchMesh& m = job.mesh;
    if (m.status == BatchStatus::Failed) {
      csv += csv_quote(m.name) + "," + csv_quote(m.input) + ",failed,,";
      for (size_t k = 0; k < scales_.size(); ++k) csv += ",,,";
      csv += ",," + csv_quote(m.error) + "\n";
      jsonl += "{\"mesh\": " + json_quote(m.name) + ", \"input\": " + json_quote(m.input) +
               ", \"status\": \"failed\", \"error\": " + json_quote(m.error) + "}\n";
      return;
    }
    std::string row = job.csv_row, line = job.json_line;
    const bool ok = m.status == BatchStatus::Ok;
    if (!ok) {  // the record says ok: say what this run did
      row.replace(job.csv_status_at, 2, "skipped");
      const std::string status = "\"status\": \"ok\"";
      line.replace(line.find(status), status.size(), "\"status\": \"skipped\"");
    }
    csv += row + "," + (ok ? g9(m.seconds) : "") + ",\n";
    line.pop_back();
    jsonl += line + ", \"seconds\": " + (ok ? g9(m.seconds) : "null") + "}\n";
  }

 private:
  std::string dir_;
  RoughnessOptions rough_;
  std::vector<double> scales_;
  std::string fingerprint_;
};

// Restores the calling thread's thread count (run_batch sets the share of each worker).
struct ThreadCountScope {
  int previous = thread_count();
  ~ThreadCountScope() { set_thread_count(previous); }
};

}  // namespace

std::string_view batch_status_name(BatchStatus status) {
  switch (status) {
    case BatchStatus::Ok:
      return "ok";
    case BatchStatus::Skipped:
      return "skipped";
    case BatchStatus::Failed:
      break;
  }
  return "failed";
}

int BatchResult::failed() const {
  return static_cast<int>(std::count_if(meshes.begin(), meshes.end(), [](const BatchMesh& m) {
    return m.status == BatchStatus::Failed;
  }));
}

BatchResult run_batch(const std::vector<std::string>& inputs, const BatchOptions& options,
                      const BatchHooks& hooks) {
  if (inputs.empty()) throw InvalidInput("run_batch: no input mesh");
  if (options.output_dir.empty()) throw InvalidInput("run_batch: no output folder");
  if (options.jobs < 1) throw InvalidInput("run_batch: jobs must be at least 1");
  if (options.threads < 0) throw InvalidInput("run_batch: threads must be at least 0");
  if (options.roughness.auto_scale)
    throw InvalidInput("run_batch: auto_scale is not supported (give the scales)");
  std::vector<double> scales = options.scales;
  if (scales.empty()) scales.push_back(options.roughness.scale);
  for (size_t k = 0; k < scales.size(); ++k) {
    if (!(scales[k] > 0 && scales[k] <= 0.25))
      throw InvalidInput("run_batch: every scale must be in (0, 0.25]");
    for (size_t i = 0; i < k; ++i)
      if (scales[i] == scales[k]) throw InvalidInput("run_batch: a scale is given twice");
  }
  const std::string& dir = options.output_dir;
  std::error_code ec;
  fs::create_directories(dir + "/.asperity-batch", ec);
  if (ec) throw IoError("cannot create '" + dir + "': " + ec.message());

  std::vector<Job> work(inputs.size());
  const std::vector<std::string> names = mesh_names(inputs);
  for (size_t i = 0; i < inputs.size(); ++i) {
    work[i].mesh.input = inputs[i];
    work[i].mesh.name = names[i];
  }
  const Batch batch(options, scales);

  // Workers take meshes in input order; each one has its share of the threads (an OpenMP
  // thread count is per calling thread, so the workers do not disturb each other).
  const ThreadCountScope restore;
  const int total_threads = options.threads > 0 ? options.threads : thread_count();
  const int per_job = std::max(1, total_threads / options.jobs);
  std::atomic<size_t> next{0};
  size_t finished = 0;
  std::mutex report;
  auto worker = [&] {
    set_thread_count(per_job);
    for (size_t i; (i = next++) < work.size();) {
      Job& job = work[i];
      try {
        if (!batch.resume(job)) batch.run(job);
      } catch (const std::bad_alloc&) {
        job.mesh.error = "out of memory";
      } catch (const std::exception& e) {
        job.mesh.error = e.what();
      }
      const std::lock_guard<std::mutex> lock(report);
      ++finished;
      if (hooks.finished) hooks.finished(job.mesh, finished, work.size());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(options.jobs, static_cast<int>(work.size())); ++t)
    pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  std::string csv = batch.csv_header() + "\n", jsonl;
  BatchResult result;
  for (Job& job : work) {
    batch.summarise(job, csv, jsonl);
    result.meshes.push_back(std::move(job.mesh));
  }
  result.summary_csv = dir + "/summary.csv";
  // One transaction: the two summaries are replaced together or not at all (a full disk
  // must not leave a new summary.csv beside the old summary.jsonl).
  OutputFiles summaries({});
  const std::string tmp_csv = summaries.add(result.summary_csv);
  const std::string tmp_jsonl = summaries.add(dir + "/summary.jsonl");
  write_text_file(tmp_csv, csv);
  write_text_file(tmp_jsonl, jsonl);
  summaries.commit();
  return result;
}

}  // namespace asperity::experiments
