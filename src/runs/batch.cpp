#include "asperity/runs/batch.h"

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
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/hash.h"
#include "asperity/core/json.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/io/colormap.h"
#include "asperity/io/mesh_io.h"
#include "asperity/io/output_files.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/runs/roughness_maps.h"
#include "asperity/runs/run_record.h"

namespace asperity::runs {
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

// "%.17g": the fingerprint tells apart any two different doubles.
std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Everything of the options that changes the outputs, one "key=value" line per field of the
// table (roughness/option_fields.h: the same description as the JSON "parameters" block; an
// enum by its value), then the scales and the version: a new option changes it without being
// named here.
std::string options_fingerprint(const RoughnessOptions& r, const std::vector<double>& scales) {
  std::string s = "asperity " ASPERITY_VERSION "\n";
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
    const double x = f.number(r);
    s += std::string(f.json_key()) + "=" +
         (f.type == FieldType::Real ? g17(x) : std::to_string(static_cast<int64_t>(x))) + "\n";
  }
  s += "scales=";
  for (const double e : scales) s += g17(e) + ",";
  return s + "\n";
}

// The input as given, its size and the FNV-1a hash of its bytes (describe_input): a changed
// file, or another file under the same name, is computed again.
std::string input_fingerprint(const InputFile& f) {
  return "input=" + f.path + "\nsize=" + std::to_string(f.bytes) +
         "\ncontent=" + std::to_string(f.fnv1a64);
}

// The record's first line: the hash of both, in hexadecimal.
std::string fingerprint(const std::string& options_part, const std::string& input_part) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(fnv1a64(input_part, fnv1a64(options_part))));
  return std::string("fingerprint ") + buf;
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

// One mesh of the batch: its public result (with its summary row and line, status "ok"; the
// summaries say what this run did) and its fingerprint.
struct Job {
  BatchMesh mesh;
  std::optional<InputFile> file;  // read once, for the fingerprint and the record
  std::string fingerprint;
};

// The scales of a batch, checked: options.scales, or {roughness.scale}.
std::vector<double> checked_scales(const BatchOptions& options) {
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
  return scales;
}

class Batch {
 public:
  explicit Batch(const BatchOptions& o)
      : dir_(o.output_dir), rough_(o.roughness), scales_(checked_scales(o)) {
    // `scale` is not used (the scales are), but is written in the JSON's parameters and the
    // fingerprint: one value for every door.
    rough_.scale = scales_[0];
    options_fingerprint_ = options_fingerprint(rough_, scales_);
  }

  std::string path(const Job& job, const char* ext) const {
    return dir_ + "/" + job.mesh.name + ext;
  }
  std::string record(const Job& job) const { return dir_ + "/.asperity-batch/" + job.mesh.name; }

  void create_folders() const {
    std::error_code ec;
    fs::create_directories(dir_ + "/.asperity-batch", ec);
    if (ec) throw IoError("cannot create '" + dir_ + "': " + ec.message());
  }

  // The mesh skipped, or computed: never throws (a failure is recorded in the result).
  void step(Job& job) const {
    try {
      if (!resume(job)) run(job);
    } catch (const std::bad_alloc&) {
      job.mesh.error = "out of memory";
    } catch (const std::exception& e) {
      job.mesh.error = e.what();
    }
  }

  // True when an earlier run finished this mesh with the same options and input: its record
  // holds the fingerprint, the CSV row and the JSON line (each ending in a newline), and both
  // outputs exist.
  bool resume(Job& job) const {
    {
      std::ifstream readable(job.mesh.input, std::ios::binary);
      if (!readable) return false;  // run() says why, as read_mesh words it
    }
    job.file = describe_input(job.mesh.input);
    job.fingerprint = fingerprint(options_fingerprint_, input_fingerprint(*job.file));
    std::ifstream in(record(job));
    std::string fp, csv, json;
    if (!std::getline(in, fp) || !std::getline(in, csv) || !std::getline(in, json)) return false;
    if (in.eof()) return false;  // the last line was cut short (no newline)
    if (fp != job.fingerprint || !fs::exists(path(job, ".ply")) || !fs::exists(path(job, ".json")))
      return false;
    // A damaged line is redone, not trusted: the summaries rewrite its status.
    if (json.rfind("{\"name\": ", 0) != 0 || json.back() != '}' ||
        json.find("\"status\": \"ok\"") == std::string::npos)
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
    m.summary_row = csv;
    m.summary_line = json;
    return true;
  }

  void run(Job& job) const {
    const auto t0 = std::chrono::steady_clock::now();
    BatchMesh& m = job.mesh;
    OutputFiles outputs({m.input});
    const std::string tmp_ply = outputs.add(path(job, ".ply"));
    const std::string tmp_json = outputs.add(path(job, ".json"));
    const auto t_read = std::chrono::steady_clock::now();
    TriMesh read = read_mesh(m.input);
    const double read_seconds = seconds_since(t_read);
    // The fingerprint of what was read (resume() made it unless the file was unreadable then).
    if (!job.file) job.file = describe_input(m.input);
    if (job.fingerprint.empty())
      job.fingerprint = fingerprint(options_fingerprint_, input_fingerprint(*job.file));
    // Checked, analysed, box and adjacency derived once, for the report and every scale.
    const PreparedMesh prepared = prepare_mesh(std::move(read));
    const TriMesh& mesh = prepared.mesh;
    const MeshReport& report = prepared.report;
    const std::vector<Roughness> maps = compute_roughness(prepared, rough_, scales_);
    // Fields: as `asperity roughness` for one scale; one roughness_EPS per scale otherwise.
    write_ply(tmp_ply, mesh, roughness_fields(maps, false), colorize(span_of(maps[0].roughness)));

    std::string csv = csv_quote(m.name) + "," + csv_quote(m.input) + ",";
    csv += "ok," + std::to_string(report.vertices) + "," + std::to_string(report.faces);
    m.vertices = report.vertices;
    m.faces = report.faces;
    m.scales.clear();
    for (size_t k = 0; k < maps.size(); ++k) {
      const Summary s = summarize(span_of(maps[k].roughness));
      m.scales.push_back({scales_[k], s.max, s.mean, s.p99});
      for (const double x : {s.max, s.mean, s.p99}) {  // piecewise: GCC 12 -Wrestrict at -O3
        csv += ',';
        csv += g9(x);
      }
    }
    m.seconds = seconds_since(t0);
    // The run record (run_record.h), as `asperity roughness --json` writes it; in
    // summary.jsonl one line of it without what was measured (so that the resume record is
    // the same bytes for the same request), after the mesh's NAME and status.
    RunRecord rec = roughness_record(job.file, report, maps);
    rec.read_seconds = read_seconds;
    rec.total_seconds = m.seconds;
    write_text_file(tmp_json, to_json(rec).str() + "\n");
    const std::string line = Json()
                                 .add("name", m.name)
                                 .add("status", std::string("ok"))
                                 .merge(to_json(rec, false))
                                 .line();
    outputs.commit();
    m.status = BatchStatus::Ok;
    m.summary_row = csv;
    m.summary_line = line;
    // The record comes last: a kill before it makes the next run redo this mesh.
    write_text_file(record(job), job.fingerprint + "\n" + csv + "\n" + m.summary_line + "\n");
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
  void summarise(const BatchMesh& m, std::string& csv, std::string& jsonl) const {
    if (m.status == BatchStatus::Failed) {
      csv += csv_quote(m.name) + "," + csv_quote(m.input) + ",failed,,";
      for (size_t k = 0; k < scales_.size(); ++k) csv += ",,,";
      csv += ",," + csv_quote(m.error) + "\n";
      jsonl += Json()
                   .add("name", m.name)
                   .add("status", std::string("failed"))
                   .add("input", Json().add("path", m.input))
                   .add("error", m.error)
                   .line() +
               "\n";
      return;
    }
    std::string row = m.summary_row, line = m.summary_line;
    const bool ok = m.status == BatchStatus::Ok;
    if (!ok) {  // the record says ok: say what this run did
      const std::string status = "\"status\": \"ok\"";
      const size_t status_at = csv_quote(m.name).size() + csv_quote(m.input).size() + 2;
      if (status_at + 3 > row.size() || row.compare(status_at, 3, "ok,") != 0 ||
          line.find(status) == std::string::npos)
        throw InvalidInput("run_batch: the summary row of '" + m.name + "' is not one of a batch");
      row.replace(status_at, 2, "skipped");
      line.replace(line.find(status), status.size(), "\"status\": \"skipped\"");
    }
    csv += row + "," + (ok ? g9(m.seconds) : "") + ",\n";
    line.pop_back();
    jsonl += line + ", \"seconds\": " + (ok ? g9(m.seconds) : "null") + "}\n";
  }

  std::string summary_csv(const std::vector<BatchMesh>& meshes) const {
    std::string csv = csv_header() + "\n", jsonl;
    for (const BatchMesh& m : meshes) summarise(m, csv, jsonl);
    // One transaction: the two summaries are replaced together or not at all (a full disk
    // must not leave a new summary.csv beside the old summary.jsonl).
    OutputFiles summaries({});
    const std::string tmp_csv = summaries.add(dir_ + "/summary.csv");
    const std::string tmp_jsonl = summaries.add(dir_ + "/summary.jsonl");
    write_text_file(tmp_csv, csv);
    write_text_file(tmp_jsonl, jsonl);
    summaries.commit();
    return dir_ + "/summary.csv";
  }

 private:
  std::string dir_;
  RoughnessOptions rough_;
  std::vector<double> scales_;
  std::string options_fingerprint_;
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

BatchMesh run_batch_mesh(const std::string& input, const std::string& name,
                         const BatchOptions& options) {
  if (name.empty()) throw InvalidInput("run_batch_mesh: no name");
  const Batch batch(options);
  batch.create_folders();
  const ThreadCountScope restore;
  if (options.threads > 0) set_thread_count(options.threads);
  Job job;
  job.mesh.input = input;
  job.mesh.name = name;
  batch.step(job);
  return std::move(job.mesh);
}

std::string write_batch_summaries(const BatchOptions& options,
                                  const std::vector<BatchMesh>& meshes) {
  return Batch(options).summary_csv(meshes);
}

BatchResult run_batch(const std::vector<std::string>& inputs, const BatchOptions& options,
                      const BatchHooks& hooks) {
  if (inputs.empty()) throw InvalidInput("run_batch: no input mesh");
  const Batch batch(options);
  batch.create_folders();

  std::vector<Job> work(inputs.size());
  const std::vector<std::string> names = mesh_names(inputs);
  for (size_t i = 0; i < inputs.size(); ++i) {
    work[i].mesh.input = inputs[i];
    work[i].mesh.name = names[i];
  }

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
      batch.step(job);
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

  BatchResult result;
  for (Job& job : work) result.meshes.push_back(std::move(job.mesh));
  result.summary_csv = batch.summary_csv(result.meshes);
  return result;
}

}  // namespace asperity::runs
