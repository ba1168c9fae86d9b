#include "asperity/experiments/compression.h"

#include <meshoptimizer.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "asperity/core/threads.h"
#include "asperity/experiments/charts.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/runs/process.h"
#include "experiments/common.h"

namespace asperity::experiments {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<CompressionVariant> variant_list(bool draco) {
  std::vector<CompressionVariant> v;
  const auto add = [&](const std::string& family, int bits, int rough, bool headline) {
    CompressionVariant x;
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
        CompressionVariant x;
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
  CompressionVariant m;
  m.family = "meshopt";
  m.bits = 11;
  m.headline = true;
  m.key = "meshopt_11";
  m.label = "meshopt 11 (raw)";
  v.push_back(m);
  return v;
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
  const PreparedMesh& reference;
  double samples;
  bool msdm2_only = false;  // the target searches need nothing else
  void operator()(const TriMesh& decoded, CompressionVariant& v) const {
    if (!msdm2_only) {
      const SurfaceDistance d =
          surface_distance(reference.mesh, decoded, {.samples_per_vertex = samples});
      v.hausdorff = d.hausdorff();  // fractions of L
      v.rms = d.rms();
    }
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

void run_asperity(const PreparedMesh& mesh, const CodecOptions& base, int64_t referenced,
                  int repeat, const Evaluator& eval, CompressionVariant& v) {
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
               const Evaluator& eval, CompressionVariant& v) {
  const std::string drc = scratch.file(name + "_" + v.key + ".drc");
  const std::string out_ply = scratch.file(name + "_" + v.key + "_decoded.ply");
  std::string cmd = shell_quote(encoder);
  cmd += " -i " + shell_quote(in_ply);
  cmd += " -o " + shell_quote(drc);
  cmd += " -qp " + std::to_string(v.bits);
  cmd += " -cl " + std::to_string(v.level);
  const runs::ProcessResult enc = runs::run_process(cmd);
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
    const runs::ProcessResult dec = runs::run_process(dcmd);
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
                 const Evaluator& eval, CompressionVariant& v) {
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

const CompressionVariant* find_variant(const std::vector<CompressionVariant>& vs,
                                       const std::string& key) {
  for (const auto& v : vs)
    if (v.key == key && v.ok) return &v;
  return nullptr;
}

double pct_smaller(const CompressionVariant& a, const CompressionVariant& ref) {
  return 100.0 * (1.0 - static_cast<double>(a.bytes) / static_cast<double>(ref.bytes));
}

// bpv at a given MSDM2 on a series' rate-distortion curve (points sorted by
// bpv, linear interpolation between the two points whose MSDM2 brackets the
// target); NaN outside.
double bpv_at_msdm2(std::vector<const CompressionVariant*> pts, double target) {
  std::sort(pts.begin(), pts.end(), [](const CompressionVariant* a, const CompressionVariant* b) {
    return a->bpv < b->bpv;
  });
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

Json variant_json(const CompressionVariant& v) {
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

void variant_row(std::stringstream& md, const CompressionVariant& v) {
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

// Draco's -qp bisected like asperity's static bits, at -cl 10 (its smallest streams; the
// level does not change the quantization, hence not MSDM2). `points` caches the -qp values
// already run on this mesh.
void draco_target(const DracoTools& draco, const std::string& in_ply, const ScratchDir& scratch,
                  const std::string& name, int64_t referenced, const Evaluator& eval,
                  std::map<int, TargetComparison::DracoPoint>& points, TargetComparison& t) {
  const auto meets = [&](int qp) {
    auto found = points.find(qp);
    if (found == points.end()) {
      CompressionVariant v;
      v.family = "draco";
      v.bits = qp;
      v.level = 10;
      v.key = "draco_qp" + std::to_string(qp);
      run_draco(draco.encoder, draco.decoder, in_ply, scratch, name, referenced, 1, eval, v);
      if (!v.ok) throw InvalidInput(v.note);
      found = points.emplace(qp, TargetComparison::DracoPoint{qp, v.bytes, v.msdm2}).first;
    }
    t.draco.push_back(found->second);
    return found->second.msdm2 <= t.target;
  };
  const int qp = smallest_passing(4, 20, 11, meets);
  t.chosen_qp = qp <= 20 ? qp : 0;
}

void run_targets(const PreparedMesh& mesh, const std::string& name, const std::string& in_ply,
                 const ScratchDir& scratch, const CompressionOptions& options,
                 const ExperimentHooks& hooks, double fraction, CompressionMesh& m) {
  TargetCache cache;
  std::map<int, TargetComparison::DracoPoint> draco_points;
  const Evaluator eval{mesh, 0, true};
  for (const double value : options.targets) {
    TargetComparison t;
    t.target = value;
    progress(hooks, "compression: " + name + " msdm2=" + fmt(value), fraction);
    try {
      t.asperity = search_target(mesh, {TargetMetric::Msdm2, value}, options.codec, &cache);
    } catch (const std::exception& e) {
      t.note = std::string("asperity: ") + e.what();
      if (hooks.warning) hooks.warning(name + ": " + t.note);
    }
    if (options.draco.available()) try {
        draco_target(options.draco, in_ply, scratch, name, m.vertices, eval, draco_points, t);
      } catch (const std::exception& e) {
        t.note += (t.note.empty() ? "" : "; ") + std::string("Draco: ") + e.what();
        if (hooks.warning) hooks.warning(name + ": Draco: " + e.what());
      }
    m.targets.push_back(std::move(t));
  }
}

}  // namespace

std::vector<CompressionVariant> compression_variants(bool draco) {
  return variant_list(draco);
}

DracoTools find_draco(const std::optional<std::string>& explicit_encoder) {
  DracoTools d;
  std::string encoder = explicit_encoder.value_or(find_on_path("draco_encoder"));
  if (!executable(encoder)) {
    d.note = explicit_encoder ? "'" + encoder + "' is not an executable"
                              : std::string("draco_encoder was not found on PATH");
    return d;
  }
  const std::string decoder = (fs::path(encoder).parent_path() / "draco_decoder").string();
  if (!executable(decoder)) {
    d.note = "draco_decoder was not found next to " + encoder;
    return d;
  }
  d.encoder = encoder;
  d.decoder = decoder;
  return d;
}

std::vector<double> parse_msdm2_targets(std::string_view text) {
  const std::string t(text);
  if (t.rfind("msdm2=", 0) != 0)
    throw InvalidInput("experiment compression: --target '" + t + "' must be msdm2=V,V,...");
  std::vector<double> out;
  size_t begin = 6;
  while (true) {
    const size_t comma = t.find(',', begin);
    const std::string item = t.substr(begin, comma == std::string::npos ? comma : comma - begin);
    out.push_back(parse_target("msdm2=" + item).value);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (out.size() > 10) throw InvalidInput("experiment compression: at most 10 targets");
  return out;
}

CompressionResult run_compression_experiment(const std::vector<ExperimentInput>& inputs,
                                             const CompressionOptions& options,
                                             const ExperimentHooks& hooks) {
  const auto t_start = Clock::now();
  CompressionResult result;
  result.options = options;
  result.threads = thread_count();
  const DracoTools& draco = options.draco;
  ScratchDir scratch;
  const std::vector<CompressionVariant> proto = variant_list(draco.available());
  const double n_steps = static_cast<double>(inputs.size() * proto.size());
  double step = 0;
  for (const ExperimentInput& in : inputs) {
    // The reference, prepared once for every variant: the input without its unreferenced
    // vertices (the input itself when it has none).
    const PreparedMesh compacted =
        in.report.unreferenced_vertices > 0 ? prepare_mesh(compact(in.mesh)) : PreparedMesh{};
    const PreparedMesh& reference = in.report.unreferenced_vertices > 0 ? compacted : in;
    const TriMesh& mesh = reference.mesh;
    const int64_t referenced = mesh.V.rows();
    const BoundingBox box = reference.report.bbox;
    const double L = box.max_side();
    const Evaluator eval{reference, options.samples_per_vertex};
    std::string in_ply;
    if (draco.available()) {
      in_ply = scratch.file(in.name + ".ply");
      // draco_encoder reads float (or int32) PLY positions only; write_mesh writes floats
      // for a mesh whose positions are floats.
      TriMesh as_float = mesh;
      as_float.V = mesh.V.cast<float>().cast<double>();
      as_float.precision = PositionPrecision::Float;
      write_mesh(in_ply, as_float);
    }
    CompressionMesh m;
    m.path = in.path;
    m.name = in.name;
    m.input_vertices = in.report.vertices;
    m.vertices = referenced;
    m.faces = mesh.F.rows();
    m.bbox_side = L;
    m.non_manifold_edges = in.report.non_manifold_edges;
    m.non_manifold_vertices = in.report.non_manifold_vertices;
    if (!options.targets.empty()) {
      run_targets(reference, in.name, in_ply, scratch, options, hooks,
                  static_cast<double>(result.meshes.size()) / static_cast<double>(inputs.size()),
                  m);
      result.meshes.push_back(std::move(m));
      continue;
    }
    m.variants = proto;
    for (auto& v : m.variants) {
      progress(hooks, "compression: " + in.name + " " + v.label, step++ / n_steps);
      try {
        if (v.family == "draco")
          run_draco(draco.encoder, draco.decoder, in_ply, scratch, in.name, referenced,
                    options.repeat, eval, v);
        else if (v.family == "meshopt")
          run_meshopt(mesh, box, referenced, options.repeat, eval, v);
        else
          run_asperity(reference, options.codec, referenced, options.repeat, eval, v);
      } catch (const std::exception& e) {  // one failed variant does not stop the others
        v.ok = false;
        v.note = e.what();
        if (hooks.warning) hooks.warning(in.name + ": " + v.label + " failed: " + e.what());
      }
    }
    result.meshes.push_back(std::move(m));
  }
  result.seconds = seconds_since(t_start);
  return result;
}

namespace {

const TargetComparison::DracoPoint* draco_point(const TargetComparison& t, int qp) {
  for (const auto& p : t.draco)
    if (p.qp == qp) return &p;
  return nullptr;
}

// Draco's default -qp 11 against the smallest -qp meeting the target.
std::string qp11_verdict(const TargetComparison& t) {
  if (t.draco.empty()) return "n/a";
  if (t.chosen_qp == 0) return "too few (nothing up to 20 meets it)";
  if (t.chosen_qp > 11) return "too few";
  if (t.chosen_qp < 11) return "too many";
  return "right";
}

// The smallest static candidate meeting the target: what asperity needs without the adaptive
// modes.
const TargetCandidate* smallest_static(const TargetSearch& s) {
  const TargetCandidate* best = nullptr;
  for (const auto& c : s.candidates)
    if (c.meets && c.mode == QuantizationMode::Static && (!best || c.bytes < best->bytes))
      best = &c;
  return best;
}

Report target_report(const CompressionResult& result) {
  const CompressionOptions& o = result.options;
  Report files;
  std::stringstream md;
  md << "# Compression experiment: the smallest stream meeting an MSDM2 target\n\n"
     << "For every mesh and target T: asperity's `compress --target msdm2=T` search (static bits "
        "4-20 searched from 11, galloping then bisecting; then two-level and continuous at those "
        "bits with the rough bits searched down from one less, a candidate decoded and measured "
        "only when smaller than the best so far; "
        "roughness scale eps = "
     << fmt(o.codec.scale) << " L, MRF beta = " << fmt(o.codec.mrf_beta)
     << ") and the same search on Draco's -qp (4-20, from 11) at -cl 10, Draco's smallest "
        "streams (the level does not change the quantization). MSDM2 symmetric, against the "
        "original; bpv = 8 x bytes / vertices referenced by faces. Draco's default -qp 11 is "
        "'too few' when it misses T, 'too many' when a smaller -qp meets it. "
     << result.threads << " threads.\n\n";
  if (o.draco.available())
    md << "Draco: `" << o.draco.encoder << "` and `" << o.draco.decoder << "`.\n\n";
  else
    md << "**Draco was not run: " << o.draco.note << ".**\n\n";
  Json meshes_json;
  for (size_t k = 0; k < o.targets.size(); ++k) {
    const double target = o.targets[k];
    md << "## MSDM2 <= " << fmt(target) << "\n\n"
       << "| mesh | asperity setting | bytes | bpv | MSDM2 | measured / encoded | static alone | "
          "Draco -qp | Draco bytes | Draco bpv | Draco MSDM2 | Draco / asperity | Draco -qp 11 "
          "bytes | -qp 11 MSDM2 | -qp 11 |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
          "---|---|\n";
    int few = 0, many = 0, right = 0, smaller = 0, compared = 0;
    std::vector<std::string> groups;
    std::vector<std::vector<double>> bars;
    for (const CompressionMesh& m : result.meshes) {
      if (k >= m.targets.size()) continue;
      const TargetComparison& t = m.targets[k];
      const double per_byte = 8.0 / static_cast<double>(m.vertices);
      md << "| " << m.name << " | ";
      const TargetSearch& s = t.asperity;
      const TargetCandidate* a =
          s.reached() ? &s.candidates[static_cast<size_t>(s.chosen)] : nullptr;
      if (a) {
        int64_t measured = 0;
        for (const auto& c : s.candidates) measured += c.measured;
        const TargetCandidate* st = smallest_static(s);
        md << a->label << " | " << a->bytes << " | "
           << fixed(per_byte * static_cast<double>(a->bytes), 2) << " | " << fixed(a->metric, 4)
           << " | " << measured << " / " << s.candidates.size() << " | "
           << (st ? st->label + " (" + std::to_string(st->bytes) + " B)" : std::string("-"))
           << " | ";
      } else {
        md << (s.best >= 0 ? "unreachable" : "failed") << " | - | - | - | - | - | ";
      }
      const TargetComparison::DracoPoint* d = t.chosen_qp ? draco_point(t, t.chosen_qp) : nullptr;
      const TargetComparison::DracoPoint* d11 = draco_point(t, 11);
      if (d)
        md << d->qp << " | " << d->bytes << " | "
           << fixed(per_byte * static_cast<double>(d->bytes), 2) << " | " << fixed(d->msdm2, 4)
           << " | "
           << (a ? fixed(static_cast<double>(d->bytes) / static_cast<double>(a->bytes), 3)
                 : std::string("-"))
           << " | ";
      else
        md << (t.draco.empty() ? "n/a" : "none") << " | - | - | - | - | ";
      if (d11)
        md << d11->bytes << " | " << fixed(d11->msdm2, 4) << " | " << qp11_verdict(t) << " |";
      else
        md << "- | - | n/a |";
      md << (t.note.empty() ? "" : " " + t.note) << "\n";
      if (d11) {
        const std::string v = qp11_verdict(t);
        few += v.rfind("too few", 0) == 0;
        many += v == "too many";
        right += v == "right";
      }
      if (a && d) {
        ++compared;
        smaller += a->bytes < d->bytes;
      }
      if (a && (d || !o.draco.available())) {
        groups.push_back(m.name);
        bars.push_back({per_byte * static_cast<double>(a->bytes)});
        if (d) bars.back().push_back(per_byte * static_cast<double>(d->bytes));
      }
    }
    md << "\nDraco's default -qp 11: too few on " << few << ", too many on " << many
       << ", right on " << right << " of " << (few + many + right)
       << " meshes. asperity's chosen stream is smaller than Draco's on " << smaller << " of "
       << compared << ".\n\n";
    if (!groups.empty()) {
      const std::string svg = "target_msdm2_" + fmt(target) + ".svg";
      files.push_back({svg, bar_chart_svg("bpv at MSDM2 <= " + fmt(target), groups,
                                          o.draco.available()
                                              ? std::vector<std::string>{"asperity", "Draco -cl 10"}
                                              : std::vector<std::string>{"asperity"},
                                          bars)});
      md << "![bpv at MSDM2 <= " << fmt(target) << "](" << svg << ")\n\n";
    }
  }
  for (const CompressionMesh& m : result.meshes) {
    Json tj;
    for (const TargetComparison& t : m.targets) {
      Json dj;
      Json points;
      for (const auto& p : t.draco)
        points.add("qp_" + std::to_string(p.qp),
                   Json().add("bytes", p.bytes).add("msdm2", p.msdm2));
      dj.add("chosen_qp", static_cast<int64_t>(t.chosen_qp));
      if (const auto* d = t.chosen_qp ? draco_point(t, t.chosen_qp) : nullptr)
        dj.add("bytes", d->bytes).add("msdm2", d->msdm2);
      dj.add("qp11_verdict", qp11_verdict(t)).add("evaluated", points);
      Json one;
      one.add("asperity", to_json(t.asperity)).add("draco", dj);
      if (!t.note.empty()) one.add("note", t.note);
      tj.add("msdm2=" + fmt(t.target), one);
    }
    meshes_json.add(m.name, Json()
                                .add("path", m.path)
                                .add("vertices", m.vertices)
                                .add("faces", m.faces)
                                .add("bbox_side", m.bbox_side)
                                .add("targets", tj));
  }
  Json j;
  j.add("experiment", std::string("compression"))
      .add("mode", std::string("targets"))
      .add("draco_encoder", o.draco.encoder)
      .add("draco_available", static_cast<int64_t>(o.draco.available()));
  if (!o.draco.available()) j.add("draco_note", o.draco.note);
  j.add("scale", o.codec.scale)
      .add("beta", o.codec.mrf_beta)
      .add("threads", static_cast<int64_t>(result.threads))
      .add("meshes", meshes_json);
  return make_report(md.str(), j, result.seconds, std::move(files));
}

}  // namespace

Report compression_report(const CompressionResult& result) {
  if (!result.options.targets.empty()) return target_report(result);
  const CompressionOptions& o = result.options;
  Report files;
  std::stringstream md, targets_lion, targets_draco, targets_decode, equal_quality;
  md << "# Compression experiment\n\n"
     << "asperity's codec (parallelogram prediction, roughness scale eps = " << fmt(o.codec.scale)
     << " L, MRF beta = " << fmt(o.codec.mrf_beta)
     << ") against Draco (positions only) and meshoptimizer. bpv = 8 x bytes / vertices referenced "
        "by faces. Errors in units of L (largest bounding-box side of the original): vertex = "
        "per-vertex Euclidean error (asperity: CodecReport; meshoptimizer: the 11-bit grid), "
        "Hausdorff and RMS = symmetric surface distances ("
     << fmt(o.samples_per_vertex)
     << " samples per vertex); MSDM2 symmetric, against the original. Times in "
     << "ms: asperity and meshoptimizer in-process (encode includes asperity's roughness map), "
        "Draco as printed by draco_encoder / draco_decoder (whole milliseconds); decode = best of "
     << o.repeat << " runs. " << result.threads << " threads.\n\n";
  if (o.draco.available())
    md << "Draco: `" << o.draco.encoder << "` and `" << o.draco.decoder << "`.\n\n";
  else
    md << "**Draco was not run: " << o.draco.note << ".**\n\n";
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
  for (const CompressionMesh& m : result.meshes) {
    md << "## " << m.name << " (" << m.vertices << " vertices, " << m.faces << " faces)\n\n";
    const char* header =
        "| variant | bytes | bpv | connectivity B | geometry B | side info B | encode ms | decode "
        "ms | vertex max (L) | Hausdorff (L) | RMS (L) | MSDM2 "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    md << header;
    for (const auto& v : m.variants)
      if (v.headline) variant_row(md, v);
    md << "\nRate-distortion sweep (asperity):\n\n" << header;
    for (const auto& v : m.variants)
      if (!v.headline) variant_row(md, v);

    // Rate-distortion plot.
    std::vector<PlotSeries> series;
    const auto curve_of = [&](const std::string& label, const std::string& family, int bits,
                              bool markers_only, const char* colour) {
      std::vector<const CompressionVariant*> pts;
      for (const auto& v : m.variants)
        if (v.ok && v.family == family && (bits == 0 || v.bits == bits)) pts.push_back(&v);
      std::sort(
          pts.begin(), pts.end(),
          [](const CompressionVariant* a, const CompressionVariant* b) { return a->bpv < b->bpv; });
      PlotSeries s{label, {}, markers_only, colour};
      for (const CompressionVariant* p : pts) s.points.emplace_back(p->bpv, p->msdm2);
      if (!s.points.empty()) series.push_back(s);
    };
    curve_of("static 8-12", "static", 0, false, "#440154");
    curve_of("two-level 11/8-10", "two-level", 11, false, "#21918c");
    curve_of("two-level 10/8", "two-level", 10, true, "#21918c");
    curve_of("continuous 11/8-10", "continuous", 11, false, "#e6550d");
    curve_of("Draco -qp 10, 11", "draco", 0, true, "#3b528b");
    const std::string svg_name = m.name + "_rd.svg";
    files.push_back({svg_name, line_chart_svg(m.name + ": rate-distortion", "bits per vertex",
                                              "MSDM2 (symmetric)", series)});
    md << "\n![rate-distortion](" << svg_name << ")\n\n";

    // Targets.
    const CompressionVariant* s11 = find_variant(m.variants, "static_11");
    const CompressionVariant* t119 = find_variant(m.variants, "two_level_11_9");
    const CompressionVariant* c119 = find_variant(m.variants, "continuous_11_9");
    const CompressionVariant* d10 = find_variant(m.variants, "draco_qp11_cl10");
    const CompressionVariant* d7 = find_variant(m.variants, "draco_qp11_cl7");
    if (s11 && t119) {
      const double smaller = pct_smaller(*t119, *s11);
      const double change = 100.0 * (t119->msdm2 / s11->msdm2 - 1.0);
      const bool met = smaller >= 15.0 && std::isfinite(change) && change <= 10.0;
      targets_lion << "| " << m.name << " | " << s11->bytes << " | " << t119->bytes << " | "
                   << fixed(smaller, 1) << " % | " << fixed(s11->msdm2, 4) << " | "
                   << fixed(t119->msdm2, 4) << " | " << signed_pct(change) << " | "
                   << (met ? "yes" : "no") << " |\n";
    }
    if (d10)
      for (const char* family : {"two-level", "continuous"}) {
        const CompressionVariant* a = std::string(family) == "two-level" ? t119 : c119;
        if (!a) continue;
        const double smaller = pct_smaller(*a, *d10);
        const bool met = smaller >= 20.0 && std::isfinite(a->msdm2) && std::isfinite(d10->msdm2) &&
                         a->msdm2 <= d10->msdm2;
        std::vector<const CompressionVariant*> curve;
        for (const auto& v : m.variants)
          if (v.ok && v.family == family && v.bits == 11) curve.push_back(&v);
        const double at = bpv_at_msdm2(curve, d10->msdm2);
        std::vector<const CompressionVariant*> statics;
        for (const auto& v : m.variants)
          if (v.ok && v.family == "static") statics.push_back(&v);
        const double at_static = bpv_at_msdm2(statics, d10->msdm2);
        targets_draco << "| " << m.name << " | " << a->label << " | " << a->bytes << " | "
                      << d10->bytes << " | " << fixed(smaller, 1) << " % | " << fixed(a->msdm2, 4)
                      << " | " << fixed(d10->msdm2, 4) << " | " << (met ? "yes" : "no") << " | "
                      << (std::isfinite(at) ? fixed(at, 3) : std::string("outside the sweep"))
                      << " | "
                      << (std::isfinite(at_static) ? fixed(at_static, 3)
                                                   : std::string("outside the sweep"))
                      << " | " << fixed(d10->bpv, 3) << " |\n";
      }
    {
      std::vector<const CompressionVariant*> statics;
      for (const auto& v : m.variants)
        if (v.ok && v.family == "static") statics.push_back(&v);
      for (const CompressionVariant* a : {t119, c119}) {
        if (!a) continue;
        const double at = bpv_at_msdm2(statics, a->msdm2);
        equal_quality << "| " << m.name << " | " << a->label << " | "
                      << fixed(100.0 * static_cast<double>(a->coarse_vertices) /
                                   static_cast<double>(m.vertices),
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
      for (const CompressionVariant* a : {t119, c119})
        if (a) slowest = std::max(slowest, a->decode_s);
      targets_decode << "| " << m.name << " | " << fixed(1000 * s11->decode_s, 2) << " | "
                     << (t119 ? fixed(1000 * t119->decode_s, 2) : "n/a") << " | "
                     << (c119 ? fixed(1000 * c119->decode_s, 2) : "n/a") << " | "
                     << fixed(1000 * d10->decode_s, 0) << " | "
                     << (d7 ? fixed(1000 * d7->decode_s, 0) : "n/a") << " | "
                     << (slowest <= d10->decode_s ? "yes" : "no") << " |\n";
    }

    Json vj;
    for (const auto& v : m.variants) vj.add(v.key, variant_json(v));
    meshes_json.add(m.name, Json()
                                .add("path", m.path)
                                .add("input_vertices", m.input_vertices)
                                .add("vertices", m.vertices)
                                .add("faces", m.faces)
                                .add("bbox_side", m.bbox_side)
                                .add("non_manifold_edges", m.non_manifold_edges)
                                .add("non_manifold_vertices", m.non_manifold_vertices)
                                .add("variants", vj));
  }
  md << "## Targets\n\n"
     << targets_lion.str() << "\n"
     << equal_quality.str()
     << "\nThe static curve is interpolated linearly in bpv between the two static points (8-12 "
        "bits) whose MSDM2 brackets the variant's; a negative figure means static needs fewer "
        "bits for the same MSDM2.\n\n";
  if (o.draco.available())
    md << targets_draco.str()
       << "\nThe curve columns interpolate bpv linearly between the two sweep points whose MSDM2 "
          "brackets Draco's (two-level and continuous: 11/8, 11/9, 11/10; static: 8-12 bits).\n\n"
       << targets_decode.str()
       << "\nDraco's decode times are whole milliseconds as draco_decoder prints them.\n";
  else
    md << "The Draco targets could not be checked: " << o.draco.note << ".\n";

  Json j;
  j.add("experiment", std::string("compression"))
      .add("draco_encoder", o.draco.encoder)
      .add("draco_available", static_cast<int64_t>(o.draco.available()));
  if (!o.draco.available()) j.add("draco_note", o.draco.note);
  j.add("meshoptimizer_version", static_cast<int64_t>(MESHOPTIMIZER_VERSION))
      .add("scale", o.codec.scale)
      .add("beta", o.codec.mrf_beta)
      .add("repeat", static_cast<int64_t>(o.repeat))
      .add("samples_per_vertex", o.samples_per_vertex)
      .add("threads", static_cast<int64_t>(result.threads))
      .add("meshes", meshes_json);
  return make_report(md.str(), j, result.seconds, std::move(files));
}

}  // namespace asperity::experiments
