// `asperity compress` and `asperity decompress`: the roughness-adaptive mesh codec
// (asperity/codec/codec.h). Its comparison with Draco and meshoptimizer, `asperity experiment
// compression`, is in experiments.cpp.

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/codec/codec_json.h"
#include "asperity/codec/codec_target.h"
#include "asperity/core/errors.h"
#include "asperity/io/mesh_io.h"
#include "cli.h"

namespace asperity::cli {
namespace {

Help compress_help() {
  return {
      "asperity compress INPUT -o OUT.asp [options]",
      about("compress"),
      {{"options",
        Options{{"-o, --output", "FILE", "output stream, must end in .asp (required)"}} +
            options_of<CodecOptions>() +
            Options{{"--target", "METRIC=E",
                     "the smallest stream (static 4-20 bits, two-level, continuous) whose decoded "
                     "mesh has msdm2, max-error or rms (units of L) <= E, instead of --bits, "
                     "--mode and --rough-bits; unreachable: error naming the best reached"},
                    {"--json", "FILE",
                     "sizes (bytes, per part), bpv (8 bytes / vertices referenced by faces), "
                     "errors (units of L), counts, timings"}} +
            run_options("no summary, progress or warnings",
                        "threads of the roughness map [default: all cores]; the stream does not "
                        "depend on it")}}};
}

int run_compress(Context& c) {
  const std::string input = c.args.input();
  CodecOptions opt = read_fields<CodecOptions>(c.args);
  if (!c.args.value("--rough-bits"))
    opt.rough_bits = std::min(opt.rough_bits, opt.bits);
  else if (opt.rough_bits > opt.bits)
    throw UsageError("--rough-bits (" + std::to_string(opt.rough_bits) +
                     ") must be at most --bits (" + std::to_string(opt.bits) + ")");
  c.threads();
  opt.threads = c.args.integer("--threads", opt.threads, 1, 1024);
  const std::string out = c.args.output("OUT.asp", ".asp");
  c.inputs({input});
  const std::string tmp_out = c.output(out);
  const auto tmp_json = c.optional("--json");
  const PreparedMesh in = c.load(input);
  CodecReport rep;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<uint8_t> bytes;
  std::optional<TargetSearch> search;
  if (const auto target = c.args.value("--target")) {
    if (c.args.given("--bits") || c.args.given("--mode") || c.args.given("--rough-bits"))
      throw UsageError("--target chooses --bits, --mode and --rough-bits; give none of them");
    search = compress_to_target(in, parse_target(*target), opt);
    bytes = std::move(search->stream), rep = std::move(search->report), opt = search->options;
  } else {
    bytes = encode_mesh(in, opt, &rep);
  }
  const double t_encode = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  write_text_file(tmp_out, std::string(bytes.begin(), bytes.end()));
  const double t_write = seconds_since(t1);
  Json j = Json()
               .add("input", input)
               .add("output", out)
               .merge(to_json(rep, opt, in.L()))
               .add("timings_s", Json()
                                     .add("encode", t_encode)
                                     .add("roughness", rep.seconds_roughness)
                                     .add("read", in.read_seconds)
                                     .add("write", t_write)
                                     .add("total", seconds_since(c.start)));
  if (search) j.add("target", to_json(*search));
  c.json(tmp_json, j);
  c.commit();
  if (!c.quiet) {
    for (const std::string& w : rep.warnings())
      std::fprintf(stderr, "asperity: warning: %s: %s\n", input.c_str(), w.c_str());
    const std::string mode =
        setting_label(opt) + " bits" + (search ? "; " + search->summary() : "");
    std::printf(
        "%s: %lld vertices, %lld faces -> %s: %lld bytes, %.3f bpv (%s), max error %.3g L, "
        "RMS %.3g L, %.3g s\n",
        input.c_str(), static_cast<long long>(rep.vertices), static_cast<long long>(rep.faces),
        out.c_str(), static_cast<long long>(rep.bytes), rep.bits_per_vertex(), mode.c_str(),
        rep.max_error, rep.rms_error, t_encode);
  }
  return 0;
}

Help decompress_help() {
  return {"asperity decompress IN.asp -o OUT.ply|OUT.off|OUT.obj [options]",
          about("decompress"),
          {{"options",
            Options{{"-o, --output", "FILE",
                     "output mesh (.ply binary with double positions, .off or .obj) (required)"}} +
                options_of<DecodeOptions>() +
                Options{{"--json", "FILE", "vertices, faces, bytes, timings"},
                        {"--quiet", "", "no summary on stdout"}}}}};
}

int run_decompress(Context& c) {
  const DecodeOptions decode_options = read_fields<DecodeOptions>(c.args);
  const std::string input = c.args.input(), out = c.args.output("OUT.ply");
  std::string ext = out.size() < 4 ? "" : out.substr(out.size() - 4);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".ply" && ext != ".off" && ext != ".obj")
    throw UsageError("output '" + out + "' must end in .ply, .off or .obj");
  c.inputs({input});
  const std::string tmp_out = c.output(out);
  const auto tmp_json = c.optional("--json");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string bytes = read_file(input);
  const double t_read = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  TriMesh mesh;
  try {
    mesh =
        decode_mesh({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, decode_options);
  } catch (const FormatError& e) {
    throw FormatError(input + ": " + e.what());
  }
  const double t_decode = seconds_since(t1);
  const auto t2 = std::chrono::steady_clock::now();
  write_mesh(tmp_out, mesh);
  const double t_write = seconds_since(t2);
  c.json(tmp_json,
         Json()
             .add("input", input)
             .add("output", out)
             .add("bytes", static_cast<int64_t>(bytes.size()))
             .add("vertices", static_cast<int64_t>(mesh.V.rows()))
             .add("faces", static_cast<int64_t>(mesh.F.rows()))
             .add("timings_s", Json()
                                   .add("read", t_read)
                                   .add("decode", t_decode)
                                   .add("write", t_write)
                                   .add("total", seconds_since(c.start))),
         false);
  c.commit();
  if (!c.quiet)
    std::printf("%s: %lld bytes -> %s: %lld vertices, %lld faces, decoded in %.3g s\n",
                input.c_str(), static_cast<long long>(bytes.size()), out.c_str(),
                static_cast<long long>(mesh.V.rows()), static_cast<long long>(mesh.F.rows()),
                t_decode);
  return 0;
}

}  // namespace

const Command kCompress{"compress", compress_help, run_compress};
const Command kDecompress{"decompress", decompress_help, run_decompress};

}  // namespace asperity::cli
