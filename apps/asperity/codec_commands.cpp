// `asperity compress`, `asperity decompress` and `asperity experiment
// compression`: the roughness-adaptive mesh codec (asperity/codec.h) on the
// command line, and its comparison with Draco (draco_encoder / draco_decoder as
// subprocesses) and meshoptimizer's codecs.

#include <meshoptimizer.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/core/threads.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "cli.h"
#include "commands.h"
#include "svg.h"

namespace asperity::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* kCompressHelp =
    R"(usage: asperity compress INPUT -o OUT.asp [options]

Encodes a triangle mesh with asperity's codec (docs/compression.md, byte layout in
docs/bitstream.md): single-rate connectivity coding, prediction on one global integer grid
over L (the largest bounding-box side), a per-vertex quantization step, adaptive range
coding. Unreferenced vertices and faces with a repeated vertex are dropped; non-manifold
edges and vertices are cut open (a warning says how many). Prints a one-line summary.

options:
  -o, --output FILE         output stream, must end in .asp (required)
  --bits B                  precision of smooth regions: step L / 2^B [default 11, 4-20]
  --mode MODE               static: one step L / 2^bits; two-level: rough class (K-means +
                            MRF on the roughness map) at L / 2^rough-bits; continuous: the
                            step grows with the local roughness up to L / 2^rough-bits
                            [default static]
  --rough-bits B            coarsest precision of the adaptive modes [default 9 (at most
                            --bits), range 2 to --bits]
  --scale E                 roughness scale eps of the adaptive modes, fraction of L
                            [default 0.01, range (0, 0.25]]
  --predictor P             parallelogram (mean of the available parallelograms) or
                            previous (the paper's delta to the previous vertex)
                            [default parallelogram]
  --beta B                  Potts weight of the MRF of two-level; 0 = plain K-means
                            [default 1, range 0-100]
  --masking-exponent G      continuous: exponent of the masking model [default 1, (0, 4]]
  --json FILE               sizes (bytes, per part), bpv (8 bytes / vertices referenced by
                            faces), errors (units of L), counts, timings
  --threads N               threads of the roughness map [default: all cores]; the stream
                            does not depend on it
  --quiet                   no summary, progress or warnings
)";

const char* kDecompressHelp =
    R"(usage: asperity decompress IN.asp -o OUT.ply|OUT.off|OUT.obj [options]

Decodes a stream written by asperity compress. A malformed, truncated or corrupt stream is
refused with a one-line error (exit code 2) and no output is written.

options:
  -o, --output FILE         output mesh (.ply binary float, .off or .obj) (required)
  --json FILE               vertices, faces, bytes, timings
  --quiet                   no summary on stdout
)";

const char* kCompressionHelp =
    R"(usage: asperity experiment compression MESH... -o DIR [options]

Compares asperity's codec with Draco and meshoptimizer on every mesh. asperity: static 10
and 11 bits, two-level 11/9, continuous 11/9, and rate-distortion sweeps (static 8-12 bits;
two-level 11/8, 11/9, 11/10, 10/8; continuous 11/8, 11/9, 11/10). Draco (subprocesses,
positions only): draco_encoder -qp 11 and -qp 10, each with -cl 7 and -cl 10, decoded with
draco_decoder; sizes and times are the ones the tools print. meshoptimizer 0.18: positions
on the same 11-bit grid as uint16 x 4 (8-byte vertices), meshopt_optimizeVertexCache and
meshopt_optimizeVertexFetch, then meshopt_encodeIndexBuffer + meshopt_encodeVertexBuffer
(raw output; it is designed to be compressed further by a general-purpose compressor).
For every variant: bytes, bits per vertex (over the vertices the faces reference), encode
and decode time (decode: best of --repeat runs), the per-vertex error (asperity and
meshoptimizer), the symmetric surface Hausdorff and RMS distances (units of L) and the
symmetric MSDM2 against the original. Writes report.md, results.json and one
rate-distortion plot NAME_rd.svg (bpv against MSDM2) per mesh. Without draco_encoder the
report says so and the Draco rows are left out.

options:
  -o, --output DIR          output folder (required; created if missing)
  --draco PATH              draco_encoder to run (draco_decoder is taken from the same
                            folder) [default: draco_encoder on PATH]
  --scale E                 roughness scale eps of the adaptive modes [default 0.01]
  --beta B                  Potts weight of the two-level MRF [default 1]
  --repeat N                decode runs per variant, the best one counts [default 10, 1-100]
  --samples N               surface samples per vertex of the distances [default 10]
  --threads N               threads [default: all cores]
  --quiet                   no progress on stderr
)";

// ---------------------------------------------------------------------------------------
// Small helpers

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string signed_pct(double x) {
  if (!std::isfinite(x)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.1f %%", x);
  return buf;
}

std::string read_binary(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError("cannot read '" + path + "': is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path + "'");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError("cannot read '" + path + "'");
  return data;
}

std::span<const uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

const char* mode_name(QuantizationMode m) {
  switch (m) {
    case QuantizationMode::Static:
      return "static";
    case QuantizationMode::TwoLevel:
      return "two-level";
    case QuantizationMode::Continuous:
      return "continuous";
  }
  return "?";
}

const char* predictor_name(Predictor p) {
  return p == Predictor::Parallelogram ? "parallelogram" : "previous";
}

// Number of vertices referenced by at least one face (the denominator of bpv).
int64_t referenced_vertices(const TriMesh& mesh) {
  std::vector<char> used(static_cast<size_t>(mesh.V.rows()), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<size_t>(mesh.F(f, k))] = 1;
  return std::count(used.begin(), used.end(), 1);
}

// The mesh without its unreferenced vertices (same faces, same vertex order
// otherwise): the reference of the experiment, since surface distances also
// sample isolated vertices.
TriMesh compact(const TriMesh& mesh) {
  std::vector<int32_t> remap(static_cast<size_t>(mesh.V.rows()), -1);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) remap[static_cast<size_t>(mesh.F(f, k))] = 0;
  int32_t n = 0;
  for (auto& r : remap)
    if (r == 0) r = n++;
  TriMesh out;
  out.V.resize(n, 3);
  for (size_t v = 0; v < remap.size(); ++v)
    if (remap[v] >= 0) out.V.row(remap[v]) = mesh.V.row(static_cast<Eigen::Index>(v));
  out.F.resize(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out.F(f, k) = remap[static_cast<size_t>(mesh.F(f, k))];
  return out;
}

// Codec options shared by compress and the experiment (--scale, --beta).
void roughness_codec_options(const Args& args, CodecOptions& o) {
  o.scale = args.number("--scale", 0.01, 1e-6, 0.25);
  o.mrf_beta = args.number("--beta", 1.0, 0.0, 100.0);
}

CodecOptions compress_options(const Args& args) {
  CodecOptions o;
  o.bits = args.integer("--bits", 11, 4, 20);
  const std::string mode = args.value("--mode").value_or("static");
  if (mode == "static")
    o.mode = QuantizationMode::Static;
  else if (mode == "two-level")
    o.mode = QuantizationMode::TwoLevel;
  else if (mode == "continuous")
    o.mode = QuantizationMode::Continuous;
  else
    throw UsageError("--mode must be static, two-level or continuous, got '" + mode + "'");
  if (args.value("--rough-bits")) {
    o.rough_bits = args.integer("--rough-bits", 9, 2, 24);
    if (o.rough_bits > o.bits)
      throw UsageError("--rough-bits (" + std::to_string(o.rough_bits) +
                       ") must be at most --bits (" + std::to_string(o.bits) + ")");
  } else {
    o.rough_bits = std::min(9, o.bits);
  }
  const std::string predictor = args.value("--predictor").value_or("parallelogram");
  if (predictor == "parallelogram")
    o.predictor = Predictor::Parallelogram;
  else if (predictor == "previous")
    o.predictor = Predictor::Previous;
  else
    throw UsageError("--predictor must be parallelogram or previous, got '" + predictor + "'");
  roughness_codec_options(args, o);
  o.masking_exponent = args.number("--masking-exponent", 1.0, 1e-6, 4.0);
  return o;
}

std::string output_option(const Args& args, const char* what) {
  auto o = args.value("-o");
  if (!o) o = args.value("--output");
  if (!o) {
    std::string msg = "missing -o ";
    msg += what;
    throw UsageError(msg);
  }
  return *o;
}

std::string single_input(const Args& args) {
  if (args.positional().size() != 1)
    throw UsageError(args.positional().empty() ? "missing INPUT" : "expected one INPUT");
  return args.positional()[0];
}

}  // namespace

// ---------------------------------------------------------------------------------------
// compress / decompress

int run_compress(int argc, char** argv) {
  if (wants_help(argc, argv)) return std::fputs(kCompressHelp, stdout), 0;
  const Args args(argc, argv, 2,
                  {"-o", "--output", "--bits", "--mode", "--rough-bits", "--scale", "--predictor",
                   "--beta", "--masking-exponent", "--json", "--threads"},
                  {"--quiet"});
  const auto t_start = Clock::now();
  const std::string input = single_input(args);
  const bool quiet = args.flag("--quiet");
  CodecOptions opt = compress_options(args);
  apply_threads(args);
  opt.threads = args.integer("--threads", 0, 1, 1024);
  const std::string out = output_option(args, "OUT.asp");
  if (!ends_with(out, ".asp")) throw UsageError("output '" + out + "' must end in .asp");

  Outputs outputs({input});
  const std::string tmp_out = outputs.add(out);
  const auto json = args.value("--json");
  const std::string tmp_json = json ? outputs.add(*json) : "";

  const Loaded in = load(input, quiet);
  const int64_t referenced = referenced_vertices(in.mesh);
  CodecReport rep;
  const auto t0 = Clock::now();
  const std::vector<uint8_t> bytes = encode_mesh(in.mesh, opt, &rep);
  const double t_encode = seconds_since(t0);
  const auto t1 = Clock::now();
  write_text_file(tmp_out, std::string(bytes.begin(), bytes.end()));
  const double t_write = seconds_since(t1);
  const auto size = static_cast<int64_t>(bytes.size());
  const double bpv =
      referenced > 0 ? 8.0 * static_cast<double>(size) / static_cast<double>(referenced) : 0;
  if (json) {
    Json j;
    j.add("input", input)
        .add("output", out)
        .add("vertices", rep.vertices)
        .add("faces", rep.faces)
        .add("bytes", size)
        .add("bytes_connectivity", rep.bytes_connectivity)
        .add("bytes_geometry", rep.bytes_geometry)
        .add("bytes_side_info", rep.bytes_side_info)
        .add("bytes_header", rep.bytes_header)
        .add("bpv", bpv)
        .add("mode", std::string(mode_name(opt.mode)))
        .add("bits", static_cast<int64_t>(opt.bits))
        .add("rough_bits", static_cast<int64_t>(opt.rough_bits))
        .add("predictor", std::string(predictor_name(opt.predictor)))
        .add("scale", opt.scale)
        .add("beta", opt.mrf_beta)
        .add("masking_exponent", opt.masking_exponent)
        .add("max_error", rep.max_error)
        .add("rms_error", rep.rms_error)
        .add("error_units", std::string("L"))
        .add("bbox_side", in.report.bbox.max_side())
        .add("coarse_vertices", rep.coarse_vertices)
        .add("input_vertices", rep.input_vertices)
        .add("input_faces", rep.input_faces)
        .add("referenced_vertices", referenced)
        .add("dropped_vertices", rep.dropped_vertices)
        .add("dropped_faces", rep.dropped_faces)
        .add("cut_edges", rep.cut_edges)
        .add("split_vertices", rep.split_vertices)
        .add("components", rep.components)
        .add("boundary_loops", rep.boundary_loops)
        .add("timings_s", Json()
                              .add("encode", t_encode)
                              .add("roughness", rep.seconds_roughness)
                              .add("read", in.read_seconds)
                              .add("write", t_write)
                              .add("total", seconds_since(t_start)))
        .add("threads", static_cast<int64_t>(thread_count()))
        .add("version", std::string(ASPERITY_VERSION));
    write_text_file(tmp_json, j.str() + "\n");
  }
  outputs.commit();
  if (!quiet) {
    if (rep.dropped_vertices || rep.dropped_faces) {
      std::string what;
      if (rep.dropped_vertices)
        what = std::to_string(rep.dropped_vertices) + " unreferenced vertices";
      if (rep.dropped_vertices && rep.dropped_faces) what += " and ";
      if (rep.dropped_faces)
        what += std::to_string(rep.dropped_faces) + " faces with a repeated vertex";
      std::fprintf(stderr, "asperity: warning: %s: dropped %s\n", input.c_str(), what.c_str());
    }
    if (rep.cut_edges || rep.split_vertices) {
      std::string what;
      if (rep.cut_edges) {
        what += "cut ";
        what += std::to_string(rep.cut_edges);
        what += " non-manifold or inconsistently oriented edges open";
      }
      if (rep.cut_edges && rep.split_vertices) what += " and ";
      if (rep.split_vertices) {
        what += "split ";
        what += std::to_string(rep.split_vertices);
        what += " non-manifold vertices";
      }
      std::fprintf(stderr, "asperity: warning: %s: %s; the decoded mesh has %lld vertices\n",
                   input.c_str(), what.c_str(), static_cast<long long>(rep.vertices));
    }
    std::string mode = mode_name(opt.mode);
    mode += " " + std::to_string(opt.bits);
    if (opt.mode != QuantizationMode::Static) mode += "/" + std::to_string(opt.rough_bits);
    std::printf(
        "%s: %lld vertices, %lld faces -> %s: %lld bytes, %.3f bpv (%s bits), max error %.3g L, "
        "RMS %.3g L, %.3g s\n",
        input.c_str(), static_cast<long long>(rep.vertices), static_cast<long long>(rep.faces),
        out.c_str(), static_cast<long long>(size), bpv, mode.c_str(), rep.max_error, rep.rms_error,
        t_encode);
  }
  return 0;
}

int run_decompress(int argc, char** argv) {
  if (wants_help(argc, argv)) return std::fputs(kDecompressHelp, stdout), 0;
  const Args args(argc, argv, 2, {"-o", "--output", "--json"}, {"--quiet"});
  const auto t_start = Clock::now();
  const std::string input = single_input(args);
  const bool quiet = args.flag("--quiet");
  const std::string out = output_option(args, "OUT.ply");
  std::string lower = out;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!ends_with(lower, ".ply") && !ends_with(lower, ".off") && !ends_with(lower, ".obj"))
    throw UsageError("output '" + out + "' must end in .ply, .off or .obj");
  Outputs outputs({input});
  const std::string tmp_out = outputs.add(out);
  const auto json = args.value("--json");
  const std::string tmp_json = json ? outputs.add(*json) : "";

  const auto t0 = Clock::now();
  const std::string bytes = read_binary(input);
  const double t_read = seconds_since(t0);
  const auto t1 = Clock::now();
  TriMesh mesh;
  try {
    mesh = decode_mesh(as_bytes(bytes));
  } catch (const FormatError& e) {
    std::string msg = input;
    msg += ": ";
    msg += e.what();
    throw FormatError(msg);
  }
  const double t_decode = seconds_since(t1);
  const auto t2 = Clock::now();
  write_mesh(tmp_out, mesh);
  const double t_write = seconds_since(t2);
  if (json) {
    Json j;
    j.add("input", input)
        .add("output", out)
        .add("bytes", static_cast<int64_t>(bytes.size()))
        .add("vertices", static_cast<int64_t>(mesh.V.rows()))
        .add("faces", static_cast<int64_t>(mesh.F.rows()))
        .add("timings_s", Json()
                              .add("read", t_read)
                              .add("decode", t_decode)
                              .add("write", t_write)
                              .add("total", seconds_since(t_start)))
        .add("version", std::string(ASPERITY_VERSION));
    write_text_file(tmp_json, j.str() + "\n");
  }
  outputs.commit();
  if (!quiet)
    std::printf("%s: %lld bytes -> %s: %lld vertices, %lld faces, decoded in %.3g s\n",
                input.c_str(), static_cast<long long>(bytes.size()), out.c_str(),
                static_cast<long long>(mesh.V.rows()), static_cast<long long>(mesh.F.rows()),
                t_decode);
  return 0;
}

// ---------------------------------------------------------------------------------------
// experiment compression

namespace {

struct Variant {
  std::string key, label,
      family;  // family: static, two-level, continuous, draco, meshopt
  int bits = 11, rough_bits = 0, level = 0;
  bool headline = false;  // in the main table (the rest are rate-distortion sweep points)
  // Results.
  bool ok = false;
  std::string note;
  int64_t bytes = 0, bytes_connectivity = -1, bytes_geometry = -1, bytes_side_info = -1,
          coarse_vertices = -1;
  double bpv = kNaN, encode_s = kNaN, decode_s = kNaN, roughness_s = kNaN;
  double vertex_max = kNaN, vertex_rms = kNaN, hausdorff = kNaN, rms = kNaN, msdm2 = kNaN;
};

std::vector<Variant> variant_list(bool draco) {
  std::vector<Variant> v;
  const auto add = [&](const std::string& family, int bits, int rough, bool headline) {
    Variant x;
    x.family = family;
    x.bits = bits;
    x.rough_bits = rough;
    x.headline = headline;
    std::string k = family == "two-level" ? "two_level" : family;
    k += "_" + std::to_string(bits);
    x.label = family + " " + std::to_string(bits);
    if (family != "static") {
      k += "_" + std::to_string(rough);
      x.label += "/" + std::to_string(rough);
    }
    x.key = k;
    v.push_back(x);
  };
  for (int b = 8; b <= 12; ++b) add("static", b, b, b == 10 || b == 11);
  add("two-level", 11, 9, true);
  add("two-level", 11, 8, false);
  add("two-level", 11, 10, false);
  add("two-level", 10, 8, false);
  add("continuous", 11, 9, true);
  add("continuous", 11, 8, false);
  add("continuous", 11, 10, false);
  if (draco)
    for (const int qp : {11, 10})
      for (const int cl : {7, 10}) {
        Variant x;
        x.family = "draco";
        x.bits = qp;
        x.level = cl;
        x.headline = true;
        x.key = "draco_qp" + std::to_string(qp);
        x.key += "_cl" + std::to_string(cl);
        x.label = "Draco -qp " + std::to_string(qp);
        x.label += " -cl " + std::to_string(cl);
        v.push_back(x);
      }
  Variant m;
  m.family = "meshopt";
  m.bits = 11;
  m.headline = true;
  m.key = "meshopt_11";
  m.label = "meshopt 11 (raw)";
  v.push_back(m);
  return v;
}

// Runs a shell command, stdout and stderr together.
struct ProcessResult {
  int code = -1;
  std::string out;
};

ProcessResult run_process(const std::string& command) {
  ProcessResult r;
  const std::string cmd = command + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  out += "'";
  return out;
}

// The number right before `tail` in `text` (e.g. "(22 ms to encode)"), or after
// `head`.
std::optional<double> number_before(const std::string& text, const std::string& tail) {
  const size_t at = text.find(tail);
  if (at == std::string::npos) return std::nullopt;
  size_t end = at;
  while (end > 0 && text[end - 1] == ' ') --end;
  size_t begin = end;
  while (begin > 0 &&
         (std::isdigit(static_cast<unsigned char>(text[begin - 1])) || text[begin - 1] == '.'))
    --begin;
  if (begin == end) return std::nullopt;
  return std::stod(text.substr(begin, end - begin));
}

std::optional<double> number_after(const std::string& text, const std::string& head) {
  const size_t at = text.find(head);
  if (at == std::string::npos) return std::nullopt;
  size_t begin = at + head.size();
  size_t end = begin;
  while (end < text.size() &&
         (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.'))
    ++end;
  if (begin == end) return std::nullopt;
  return std::stod(text.substr(begin, end - begin));
}

std::string first_line(const std::string& s) {
  std::string line;
  std::stringstream ss(s);
  while (std::getline(ss, line))
    if (!line.empty()) return line;
  return "(no output)";
}

bool executable(const std::string& path) {
  return !path.empty() && ::access(path.c_str(), X_OK) == 0 && !fs::is_directory(path);
}

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = (fs::path(dir) / name).string();
    if (executable(candidate)) return candidate;
  }
  return "";
}

// Scratch folder for Draco's files, removed with everything in it.
class ScratchDir {
 public:
  ScratchDir() {
    std::string name = "asperity-compression-";
    name += std::to_string(::getpid());
    path_ = fs::temp_directory_path() / name;
    std::error_code ec;
    fs::remove_all(path_, ec);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

struct Evaluator {
  const TriMesh& reference;
  double L;
  double samples;
  void operator()(const TriMesh& decoded, Variant& v) const {
    const SurfaceDistance d = surface_distance(reference, decoded, {.samples_per_vertex = samples});
    v.hausdorff = d.hausdorff() / L;
    v.rms = d.rms() / L;
    try {
      v.msdm2 = compute_msdm2(reference, decoded).value;
    } catch (const InvalidInput& e) {
      v.msdm2 = kNaN;
      if (!v.note.empty()) v.note += "; ";
      v.note += "MSDM2 n/a: ";
      v.note += e.what();
    }
  }
};

template <class F>
double best_time(int repeat, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

void run_asperity(const TriMesh& mesh, const CodecOptions& base, int64_t referenced, int repeat,
                  const Evaluator& eval, Variant& v) {
  CodecOptions o = base;
  o.bits = v.bits;
  o.rough_bits = v.family == "static" ? v.bits : v.rough_bits;
  o.mode = v.family == "static"      ? QuantizationMode::Static
           : v.family == "two-level" ? QuantizationMode::TwoLevel
                                     : QuantizationMode::Continuous;
  CodecReport rep;
  const auto t0 = Clock::now();
  const std::vector<uint8_t> bytes = encode_mesh(mesh, o, &rep);
  v.encode_s = seconds_since(t0);
  v.roughness_s = rep.seconds_roughness;
  TriMesh decoded;
  v.decode_s = best_time(repeat, [&] { decoded = decode_mesh(bytes); });
  v.bytes = static_cast<int64_t>(bytes.size());
  v.bpv = 8.0 * static_cast<double>(v.bytes) / static_cast<double>(referenced);
  v.bytes_connectivity = rep.bytes_connectivity;
  v.bytes_geometry = rep.bytes_geometry;
  v.bytes_side_info = rep.bytes_side_info;
  v.coarse_vertices = rep.coarse_vertices;
  v.vertex_max = rep.max_error;
  v.vertex_rms = rep.rms_error;
  if (rep.cut_edges || rep.split_vertices) {
    v.note = "cut " + std::to_string(rep.cut_edges);
    v.note += " edges, split " + std::to_string(rep.split_vertices);
    v.note += " vertices";
  }
  eval(decoded, v);
  v.ok = true;
}

void run_draco(const std::string& encoder, const std::string& decoder, const std::string& in_ply,
               const ScratchDir& scratch, const std::string& name, int64_t referenced, int repeat,
               const Evaluator& eval, Variant& v) {
  const std::string drc = scratch.file(name + "_" + v.key + ".drc");
  const std::string out_ply = scratch.file(name + "_" + v.key + "_decoded.ply");
  std::string cmd = shell_quote(encoder);
  cmd += " -i " + shell_quote(in_ply);
  cmd += " -o " + shell_quote(drc);
  cmd += " -qp " + std::to_string(v.bits);
  cmd += " -cl " + std::to_string(v.level);
  const ProcessResult enc = run_process(cmd);
  const auto size = number_after(enc.out, "Encoded size = ");
  const auto enc_ms = number_before(enc.out, "ms to encode");
  if (enc.code != 0 || !size || !enc_ms) {
    v.note = "draco_encoder failed: " + first_line(enc.out);
    return;
  }
  std::error_code ec;
  const auto file_size = fs::file_size(drc, ec);
  v.bytes = ec ? static_cast<int64_t>(*size) : static_cast<int64_t>(file_size);
  v.bpv = 8.0 * static_cast<double>(v.bytes) / static_cast<double>(referenced);
  v.encode_s = *enc_ms / 1000;
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeat; ++r) {
    std::string dcmd = shell_quote(decoder);
    dcmd += " -i " + shell_quote(drc);
    dcmd += " -o " + shell_quote(out_ply);
    const ProcessResult dec = run_process(dcmd);
    const auto dec_ms = number_before(dec.out, "ms to decode");
    if (dec.code != 0 || !dec_ms) {
      v.note = "draco_decoder failed: " + first_line(dec.out);
      return;
    }
    best = std::min(best, *dec_ms / 1000);
  }
  v.decode_s = best;
  const TriMesh decoded = read_mesh(out_ply);
  require_valid(decoded);
  eval(decoded, v);
  v.ok = true;
}

void run_meshopt(const TriMesh& mesh, const BoundingBox& box, int64_t referenced, int repeat,
                 const Evaluator& eval, Variant& v) {
  const double L = box.max_side();
  const int cells = 1 << v.bits;
  const double delta = L / cells;
  const auto n = static_cast<size_t>(mesh.V.rows());
  std::vector<uint16_t> vertices(4 * n, 0);
  double err_max = 0, err_sum = 0;
  for (size_t i = 0; i < n; ++i) {
    double e2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double x = mesh.V(static_cast<Eigen::Index>(i), k);
      const double q = std::clamp(std::ceil((x - box.min[k]) / delta) - 1, 0.0, cells - 1.0);
      vertices[4 * i + k] = static_cast<uint16_t>(q);
      const double back = box.min[k] + (q + 0.5) * delta;
      e2 += (x - back) * (x - back);
    }
    err_max = std::max(err_max, std::sqrt(e2));
    err_sum += e2;
  }
  v.vertex_max = err_max / L;
  v.vertex_rms = std::sqrt(err_sum / static_cast<double>(std::max<size_t>(1, n))) / L;
  const size_t index_count = 3 * static_cast<size_t>(mesh.F.rows());
  std::vector<unsigned> indices(index_count);
  for (size_t i = 0; i < index_count; ++i) indices[i] = static_cast<unsigned>(mesh.F.data()[i]);

  const auto t0 = Clock::now();
  std::vector<unsigned> cached(index_count);
  meshopt_optimizeVertexCache(cached.data(), indices.data(), index_count, n);
  std::vector<uint16_t> fetched(4 * n);
  const size_t unique = meshopt_optimizeVertexFetch(fetched.data(), cached.data(), index_count,
                                                    vertices.data(), n, 4 * sizeof(uint16_t));
  std::vector<unsigned char> ib(meshopt_encodeIndexBufferBound(index_count, unique));
  ib.resize(meshopt_encodeIndexBuffer(ib.data(), ib.size(), cached.data(), index_count));
  std::vector<unsigned char> vb(meshopt_encodeVertexBufferBound(unique, 4 * sizeof(uint16_t)));
  vb.resize(meshopt_encodeVertexBuffer(vb.data(), vb.size(), fetched.data(), unique,
                                       4 * sizeof(uint16_t)));
  v.encode_s = seconds_since(t0);
  if (ib.empty() || vb.empty()) {
    v.note = "meshoptimizer encoding failed";
    return;
  }
  v.bytes = static_cast<int64_t>(ib.size() + vb.size());
  v.bytes_connectivity = static_cast<int64_t>(ib.size());
  v.bytes_geometry = static_cast<int64_t>(vb.size());
  v.bpv = 8.0 * static_cast<double>(v.bytes) / static_cast<double>(referenced);
  std::vector<unsigned> dec_indices(index_count);
  std::vector<uint16_t> dec_vertices(4 * unique);
  int rc = 0;
  v.decode_s = best_time(repeat, [&] {
    rc |= meshopt_decodeIndexBuffer(dec_indices.data(), index_count, sizeof(unsigned), ib.data(),
                                    ib.size());
    rc |= meshopt_decodeVertexBuffer(dec_vertices.data(), unique, 4 * sizeof(uint16_t), vb.data(),
                                     vb.size());
  });
  if (rc != 0) {
    v.note = "meshoptimizer decoding failed";
    return;
  }
  TriMesh decoded;
  decoded.V.resize(static_cast<Eigen::Index>(unique), 3);
  for (size_t i = 0; i < unique; ++i)
    for (int k = 0; k < 3; ++k)
      decoded.V(static_cast<Eigen::Index>(i), k) =
          box.min[k] + (dec_vertices[4 * i + k] + 0.5) * delta;
  decoded.F.resize(mesh.F.rows(), 3);
  for (size_t i = 0; i < index_count; ++i)
    decoded.F.data()[i] = static_cast<int32_t>(dec_indices[i]);
  eval(decoded, v);
  v.ok = true;
}

const Variant* find_variant(const std::vector<Variant>& vs, const std::string& key) {
  for (const auto& v : vs)
    if (v.key == key && v.ok) return &v;
  return nullptr;
}

double pct_smaller(const Variant& a, const Variant& ref) {
  return 100.0 * (1.0 - static_cast<double>(a.bytes) / static_cast<double>(ref.bytes));
}

// bpv at a given MSDM2 on a series' rate-distortion curve (points sorted by
// bpv, linear interpolation between the two points whose MSDM2 brackets the
// target); NaN outside.
double bpv_at_msdm2(std::vector<const Variant*> pts, double target) {
  std::sort(pts.begin(), pts.end(),
            [](const Variant* a, const Variant* b) { return a->bpv < b->bpv; });
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double m0 = pts[i]->msdm2, m1 = pts[i + 1]->msdm2;
    if (!std::isfinite(m0) || !std::isfinite(m1)) continue;
    if ((m0 - target) * (m1 - target) <= 0 && m0 != m1) {
      const double t = (target - m0) / (m1 - m0);
      return pts[i]->bpv + t * (pts[i + 1]->bpv - pts[i]->bpv);
    }
  }
  return kNaN;
}

Json variant_json(const Variant& v) {
  Json j;
  j.add("label", v.label).add("family", v.family).add("bits", static_cast<int64_t>(v.bits));
  if (v.family == "two-level" || v.family == "continuous")
    j.add("rough_bits", static_cast<int64_t>(v.rough_bits));
  if (v.family == "draco") j.add("compression_level", static_cast<int64_t>(v.level));
  j.add("ok", static_cast<int64_t>(v.ok));
  if (!v.note.empty()) j.add("note", v.note);
  if (!v.ok) return j;
  j.add("bytes", v.bytes).add("bpv", v.bpv);
  if (v.bytes_connectivity >= 0) j.add("bytes_connectivity", v.bytes_connectivity);
  if (v.bytes_geometry >= 0) j.add("bytes_geometry", v.bytes_geometry);
  if (v.bytes_side_info >= 0) j.add("bytes_side_info", v.bytes_side_info);
  if (v.coarse_vertices >= 0) j.add("coarse_vertices", v.coarse_vertices);
  Json t;
  t.add("encode", v.encode_s).add("decode", v.decode_s);
  if (std::isfinite(v.roughness_s)) t.add("roughness", v.roughness_s);
  j.add("timings_s", t)
      .add("vertex_max_error", v.vertex_max)
      .add("vertex_rms_error", v.vertex_rms)
      .add("hausdorff", v.hausdorff)
      .add("rms", v.rms)
      .add("msdm2", v.msdm2);
  return j;
}

std::string bytes_or_dash(int64_t b) {
  return b >= 0 ? std::to_string(b) : "-";
}

void variant_row(std::stringstream& md, const Variant& v) {
  if (!v.ok) {
    md << "| " << v.label << " | failed: " << v.note << " |||||||||||\n";
    return;
  }
  md << "| " << v.label << " | " << v.bytes << " | " << fixed(v.bpv, 3) << " | "
     << bytes_or_dash(v.bytes_connectivity) << " | " << bytes_or_dash(v.bytes_geometry) << " | "
     << bytes_or_dash(v.bytes_side_info) << " | " << fixed(1000 * v.encode_s, 1) << " | "
     << fixed(1000 * v.decode_s, 2) << " | " << fmt(v.vertex_max, 3) << " | " << fmt(v.hausdorff, 3)
     << " | " << fmt(v.rms, 3) << " | " << fixed(v.msdm2, 4) << " |"
     << (v.note.empty() ? "" : " " + v.note) << "\n";
}

}  // namespace

int run_compression_experiment(int argc, char** argv) {
  if (wants_help(argc, argv, 3)) return std::fputs(kCompressionHelp, stdout), 0;
  const Args args(
      argc, argv, 3,
      {"-o", "--output", "--draco", "--scale", "--beta", "--repeat", "--samples", "--threads"},
      {"--quiet"});
  const auto t_start = Clock::now();
  const std::vector<std::string> inputs = args.positional();
  if (inputs.empty()) throw UsageError("missing MESH");
  const std::string dir_path = output_option(args, "DIR");
  CodecOptions base;
  roughness_codec_options(args, base);
  const int repeat = args.integer("--repeat", 10, 1, 100);
  const double samples = args.number("--samples", 10, 0, 1000);
  const bool quiet = args.flag("--quiet");
  apply_threads(args);
  base.threads = args.integer("--threads", 0, 1, 1024);

  // Draco: explicit path or draco_encoder on PATH; the decoder sits next to the
  // encoder.
  std::string encoder = args.value("--draco").value_or(find_on_path("draco_encoder"));
  std::string decoder, draco_note;
  if (!executable(encoder)) {
    draco_note = args.value("--draco") ? "--draco '" + encoder + "' is not an executable"
                                       : std::string("draco_encoder was not found on PATH");
    encoder.clear();
  } else {
    decoder = (fs::path(encoder).parent_path() / "draco_decoder").string();
    if (!executable(decoder)) {
      draco_note = "draco_decoder was not found next to " + encoder;
      encoder.clear();
    }
  }
  const bool draco = !encoder.empty();
  if (!draco && !quiet)
    std::fprintf(stderr, "asperity: warning: %s; Draco is left out of the comparison\n",
                 draco_note.c_str());

  OutputDir dir(dir_path);
  Outputs outputs(inputs);
  const std::string tmp_report = outputs.add(dir.file("report.md"));
  const std::string tmp_json = outputs.add(dir.file("results.json"));
  Progress progress(quiet);
  ScratchDir scratch;

  const std::vector<std::string> names = mesh_names(inputs);

  std::stringstream md, targets_lion, targets_draco, targets_decode, equal_quality;
  md << "# Compression experiment\n\n"
     << "asperity's codec (parallelogram prediction, roughness scale eps = " << fmt(base.scale)
     << " L, MRF beta = " << fmt(base.mrf_beta)
     << ") against Draco (positions only) and meshoptimizer. bpv = 8 x bytes / vertices referenced "
        "by faces. Errors in units of L (largest bounding-box side of the original): vertex = "
        "per-vertex Euclidean error (asperity: CodecReport; meshoptimizer: the 11-bit grid), "
        "Hausdorff and RMS = symmetric surface distances ("
     << fmt(samples) << " samples per vertex); MSDM2 symmetric, against the original. Times in "
     << "ms: asperity and meshoptimizer in-process (encode includes asperity's roughness map), "
        "Draco as printed by draco_encoder / draco_decoder (whole milliseconds); decode = best of "
     << repeat << " runs. " << thread_count() << " threads.\n\n";
  if (draco)
    md << "Draco: `" << encoder << "` and `" << decoder << "`.\n\n";
  else
    md << "**Draco was not run: " << draco_note << ".**\n\n";
  md << "meshoptimizer " << MESHOPTIMIZER_VERSION / 1000 << "." << MESHOPTIMIZER_VERSION % 1000 / 10
     << ": its output is raw (designed to be compressed further by a general-purpose compressor), "
        "so its bpv is not comparable with the entropy-coded streams.\n\n";
  targets_lion << "### Two-level 11/9 against static 11 (target: >= 15 % smaller, MSDM2 within 10 "
                  "%; the issue's figure is for Lion)\n\n"
               << "| mesh | static 11 B | two-level 11/9 B | smaller by | MSDM2 static 11 | MSDM2 "
                  "two-level 11/9 | MSDM2 change | met |\n|---|---|---|---|---|---|---|---|\n";
  targets_draco
      << "### Adaptive modes against Draco -qp 11 -cl 10 (target: >= 20 % smaller at equal or "
         "lower MSDM2)\n\n"
      << "| mesh | variant | bytes | Draco bytes | smaller by | MSDM2 | Draco MSDM2 | met | "
         "variant's curve at Draco's MSDM2 (bpv) | static curve at Draco's MSDM2 (bpv) | Draco "
         "bpv |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  equal_quality << "### Adaptive modes against static at equal MSDM2\n\n"
                << "| mesh | variant | coarse vertices | bpv | MSDM2 | static curve at that MSDM2 "
                   "(bpv) | adaptive smaller by |\n|---|---|---|---|---|---|---|\n";
  targets_decode << "### Decoding time against Draco -qp 11 -cl 10 (target: at least as fast)\n\n"
                 << "| mesh | static 11 ms | two-level 11/9 ms | continuous 11/9 ms | Draco -cl 10 "
                    "ms | Draco -cl 7 ms | met |\n|---|---|---|---|---|---|---|\n";

  Json meshes_json;
  const std::vector<Variant> proto = variant_list(draco);
  const double n_steps = static_cast<double>(inputs.size() * proto.size());
  double step = 0;
  for (size_t m = 0; m < inputs.size(); ++m) {
    const Loaded in = load(inputs[m], quiet);
    const TriMesh mesh = compact(in.mesh);
    const int64_t referenced = mesh.V.rows();
    const BoundingBox box = bounding_box(mesh);
    const double L = box.max_side();
    const Evaluator eval{mesh, L, samples};
    std::string in_ply;
    if (draco) {
      in_ply = scratch.file(names[m] + ".ply");
      write_mesh(in_ply, mesh);  // binary PLY, float positions only
    }
    std::vector<Variant> vs = proto;
    for (auto& v : vs) {
      progress(("compression: " + names[m] + " " + v.label).c_str(), step++ / n_steps);
      try {
        if (v.family == "draco")
          run_draco(encoder, decoder, in_ply, scratch, names[m], referenced, repeat, eval, v);
        else if (v.family == "meshopt")
          run_meshopt(mesh, box, referenced, repeat, eval, v);
        else
          run_asperity(mesh, base, referenced, repeat, eval, v);
      } catch (const std::exception& e) {  // one failed variant does not stop the others
        v.ok = false;
        v.note = e.what();
        if (!quiet)
          std::fprintf(stderr, "asperity: warning: %s: %s failed: %s\n", names[m].c_str(),
                       v.label.c_str(), e.what());
      }
    }

    md << "## " << names[m] << " (" << referenced << " vertices, " << mesh.F.rows()
       << " faces)\n\n";
    const char* header =
        "| variant | bytes | bpv | connectivity B | geometry B | side info B | encode ms | decode "
        "ms | vertex max (L) | Hausdorff (L) | RMS (L) | MSDM2 "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    md << header;
    for (const auto& v : vs)
      if (v.headline) variant_row(md, v);
    md << "\nRate-distortion sweep (asperity):\n\n" << header;
    for (const auto& v : vs)
      if (!v.headline) variant_row(md, v);

    // Rate-distortion plot.
    std::vector<PlotSeries> series;
    const auto curve_of = [&](const std::string& label, const std::string& family, int bits,
                              bool markers_only, const char* colour) {
      std::vector<const Variant*> pts;
      for (const auto& v : vs)
        if (v.ok && v.family == family && (bits == 0 || v.bits == bits)) pts.push_back(&v);
      std::sort(pts.begin(), pts.end(),
                [](const Variant* a, const Variant* b) { return a->bpv < b->bpv; });
      PlotSeries s{label, {}, markers_only, colour};
      for (const Variant* p : pts) s.points.emplace_back(p->bpv, p->msdm2);
      if (!s.points.empty()) series.push_back(s);
    };
    curve_of("static 8-12", "static", 0, false, "#440154");
    curve_of("two-level 11/8-10", "two-level", 11, false, "#21918c");
    curve_of("two-level 10/8", "two-level", 10, true, "#21918c");
    curve_of("continuous 11/8-10", "continuous", 11, false, "#e6550d");
    curve_of("Draco -qp 10, 11", "draco", 0, true, "#3b528b");
    const std::string svg_name = names[m] + "_rd.svg";
    write_text_file(outputs.add(dir.file(svg_name)),
                    line_plot_svg(names[m] + ": rate-distortion", "bits per vertex",
                                  "MSDM2 (symmetric)", series));
    md << "\n![rate-distortion](" << svg_name << ")\n\n";

    // Targets.
    const Variant* s11 = find_variant(vs, "static_11");
    const Variant* t119 = find_variant(vs, "two_level_11_9");
    const Variant* c119 = find_variant(vs, "continuous_11_9");
    const Variant* d10 = find_variant(vs, "draco_qp11_cl10");
    const Variant* d7 = find_variant(vs, "draco_qp11_cl7");
    if (s11 && t119) {
      const double smaller = pct_smaller(*t119, *s11);
      const double change = 100.0 * (t119->msdm2 / s11->msdm2 - 1.0);
      const bool met = smaller >= 15.0 && std::isfinite(change) && change <= 10.0;
      targets_lion << "| " << names[m] << " | " << s11->bytes << " | " << t119->bytes << " | "
                   << fixed(smaller, 1) << " % | " << fixed(s11->msdm2, 4) << " | "
                   << fixed(t119->msdm2, 4) << " | " << signed_pct(change) << " | "
                   << (met ? "yes" : "no") << " |\n";
    }
    if (d10)
      for (const char* family : {"two-level", "continuous"}) {
        const Variant* a = std::string(family) == "two-level" ? t119 : c119;
        if (!a) continue;
        const double smaller = pct_smaller(*a, *d10);
        const bool met = smaller >= 20.0 && std::isfinite(a->msdm2) && std::isfinite(d10->msdm2) &&
                         a->msdm2 <= d10->msdm2;
        std::vector<const Variant*> curve;
        for (const auto& v : vs)
          if (v.ok && v.family == family && v.bits == 11) curve.push_back(&v);
        const double at = bpv_at_msdm2(curve, d10->msdm2);
        std::vector<const Variant*> statics;
        for (const auto& v : vs)
          if (v.ok && v.family == "static") statics.push_back(&v);
        const double at_static = bpv_at_msdm2(statics, d10->msdm2);
        targets_draco << "| " << names[m] << " | " << a->label << " | " << a->bytes << " | "
                      << d10->bytes << " | " << fixed(smaller, 1) << " % | " << fixed(a->msdm2, 4)
                      << " | " << fixed(d10->msdm2, 4) << " | " << (met ? "yes" : "no") << " | "
                      << (std::isfinite(at) ? fixed(at, 3) : std::string("outside the sweep"))
                      << " | "
                      << (std::isfinite(at_static) ? fixed(at_static, 3)
                                                   : std::string("outside the sweep"))
                      << " | " << fixed(d10->bpv, 3) << " |\n";
      }
    {
      std::vector<const Variant*> statics;
      for (const auto& v : vs)
        if (v.ok && v.family == "static") statics.push_back(&v);
      for (const Variant* a : {t119, c119}) {
        if (!a) continue;
        const double at = bpv_at_msdm2(statics, a->msdm2);
        equal_quality << "| " << names[m] << " | " << a->label << " | "
                      << fixed(100.0 * static_cast<double>(a->coarse_vertices) /
                                   static_cast<double>(referenced),
                               1)
                      << " % | " << fixed(a->bpv, 3) << " | " << fixed(a->msdm2, 4) << " | "
                      << (std::isfinite(at) ? fixed(at, 3) : std::string("outside the sweep"))
                      << " | "
                      << (std::isfinite(at) ? signed_pct(100.0 * (1.0 - a->bpv / at))
                                            : std::string("n/a"))
                      << " |\n";
      }
    }
    if (d10 && s11) {
      double slowest = s11->decode_s;
      for (const Variant* a : {t119, c119})
        if (a) slowest = std::max(slowest, a->decode_s);
      targets_decode << "| " << names[m] << " | " << fixed(1000 * s11->decode_s, 2) << " | "
                     << (t119 ? fixed(1000 * t119->decode_s, 2) : "n/a") << " | "
                     << (c119 ? fixed(1000 * c119->decode_s, 2) : "n/a") << " | "
                     << fixed(1000 * d10->decode_s, 0) << " | "
                     << (d7 ? fixed(1000 * d7->decode_s, 0) : "n/a") << " | "
                     << (slowest <= d10->decode_s ? "yes" : "no") << " |\n";
    }

    Json vj;
    for (const auto& v : vs) vj.add(v.key, variant_json(v));
    meshes_json.add(names[m], Json()
                                  .add("path", inputs[m])
                                  .add("input_vertices", in.report.vertices)
                                  .add("vertices", referenced)
                                  .add("faces", static_cast<int64_t>(mesh.F.rows()))
                                  .add("bbox_side", L)
                                  .add("non_manifold_edges", in.report.non_manifold_edges)
                                  .add("non_manifold_vertices", in.report.non_manifold_vertices)
                                  .add("variants", vj));
  }
  md << "## Targets\n\n"
     << targets_lion.str() << "\n"
     << equal_quality.str()
     << "\nThe static curve is interpolated linearly in bpv between the two static points (8-12 "
        "bits) whose MSDM2 brackets the variant's; a negative figure means static needs fewer "
        "bits for the same MSDM2.\n\n";
  if (draco)
    md << targets_draco.str()
       << "\nThe curve columns interpolate bpv linearly between the two sweep points whose MSDM2 "
          "brackets Draco's (two-level and continuous: 11/8, 11/9, 11/10; static: 8-12 bits).\n\n"
       << targets_decode.str()
       << "\nDraco's decode times are whole milliseconds as draco_decoder prints them.\n";
  else
    md << "The Draco targets could not be checked: " << draco_note << ".\n";

  Json j;
  j.add("experiment", std::string("compression"))
      .add("draco_encoder", draco ? encoder : std::string())
      .add("draco_available", static_cast<int64_t>(draco));
  if (!draco) j.add("draco_note", draco_note);
  j.add("meshoptimizer_version", static_cast<int64_t>(MESHOPTIMIZER_VERSION))
      .add("scale", base.scale)
      .add("beta", base.mrf_beta)
      .add("repeat", static_cast<int64_t>(repeat))
      .add("samples_per_vertex", samples)
      .add("threads", static_cast<int64_t>(thread_count()))
      .add("meshes", meshes_json)
      .add("total_s", seconds_since(t_start))
      .add("version", std::string(ASPERITY_VERSION));
  write_text_file(tmp_json, j.str() + "\n");
  write_text_file(tmp_report, md.str());
  outputs.commit();
  dir.keep();
  if (!quiet) std::fprintf(stderr, "asperity: compression experiment -> %s\n", dir_path.c_str());
  return 0;
}

}  // namespace asperity::cli
