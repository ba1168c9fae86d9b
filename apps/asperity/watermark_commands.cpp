// `asperity segment`, `asperity watermark embed|extract` and `asperity attack`: the
// roughness-adaptive spectral watermark of Lavoue 2009 section 5.2 (docs/watermarking.md).
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "asperity/applications/attacks.h"
#include "asperity/applications/registration.h"
#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/applications/watermark_embed.h"
#include "asperity/core/errors.h"
#include "asperity/io/colormap.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/msdm2.h"
#include "cli.h"

namespace asperity::cli {
namespace {

// The options that segment, embed and extract share: the segmentation, the roughness scale
// and radius rule, --threads and --quiet.
Options shared_options(const std::string& quiet) {
  return options_of<SegmentationOptions>() + radius_options() +
         Options{{"--threads", "N", "threads [default: all cores]"}, {"--quiet", "", quiet}};
}

Help segment_help() {
  return {"asperity segment INPUT -o OUT.ply [options]",
          about("segment"),
          {{"options", Options{{"-o, --output", "FILE", "output PLY (required)"}} +
                           shared_options("no warnings on stderr")}}};
}

int run_segment(Context& c) {
  const std::string input = c.args.input(), out = c.args.output("OUT", ".ply");
  const SegmentationOptions so = read_fields<SegmentationOptions>(c.args);
  const RoughnessOptions ro = roughness(c.args, kRadius);
  c.threads();
  c.inputs({input});
  const std::string tmp = c.output(out);
  const PreparedMesh in = c.load(input);
  const Roughness r = compute_roughness(in, ro);
  c.warn_below_ring(input, r);
  const Segmentation s = segment_by_roughness(in, span_of(r.roughness), so);
  const std::vector<double> region(s.vertex_region.begin(), s.vertex_region.end());
  const ScalarField fields[] = {{"region", region}};
  write_ply(tmp, in.mesh, fields, label_colours(s.vertex_region));
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: %d regions (%d from VSA) -> %s\n", input.c_str(),
                 s.regions(), s.vsa_regions, out.c_str());
  return 0;
}

Options embed_options() {
  return Options{
             {"-o, --output", "FILE", "watermarked mesh (.off, .obj, .ply or .stl; required)"},
             {"--key", "K", "key, unsigned 64-bit integer (required)"},
             {"--bits", "HEX16", "the mark, 1 to 16 hex digits [default: drawn from the key]"}} +
         options_of<WatermarkOptions>() +
         Options{{"--json", "FILE", "bits, regions, strengths, RMS displacement, MSDM2 vs INPUT"}};
}
Options extract_options() {
  return {{"--key", "K", "key used at embedding (required)"},
          {"--bits", "HEX16", "the true mark: also print correlation (%) and bit error rate"},
          {"--register", "", "first fit a similarity (Umeyama) of SUSPECT onto ORIGINAL"},
          {"--json", "FILE", "bits, correlation, bit error rate"}};
}

Help watermark_help() {
  return {
      "asperity watermark embed INPUT -o OUT --key K [options]\n"
      "       asperity watermark extract ORIGINAL SUSPECT --key K [options]",
      about("watermark"),
      {{"embed options", embed_options()},
       {"extract options", extract_options()},
       {"common options", shared_options("no warnings or summary on stderr")}}};
}
Help embed_help() {
  return {"asperity watermark embed INPUT -o OUT --key K [options]",
          about("watermark"),
          {{"options", embed_options() + shared_options("no warnings or summary on stderr")}}};
}
Help extract_help() {
  return {"asperity watermark extract ORIGINAL SUSPECT --key K [options]",
          about("watermark"),
          {{"options", extract_options() + shared_options("no warnings or summary on stderr")}}};
}

uint64_t key_of(const Args& args) {
  if (!args.value("--key")) throw UsageError("missing --key K");
  return parse_key(*args.value("--key"));
}
std::optional<Mark> bits_of(const Args& args) {
  return args.value("--bits") ? std::optional(parse_mark(*args.value("--bits"))) : std::nullopt;
}

// The roughness, segmentation and spectral basis of the original (what embed and extract
// share), with the warning of a roughness map whose windows are below one ring.
WatermarkAnalysis analyse(const Context& c, const PreparedMesh& in) {
  const RoughnessOptions ro = roughness(c.args, kRadius);
  WatermarkAnalysis a = analyse_for_watermark(in, ro, read_fields<SegmentationOptions>(c.args));
  c.warn_below_ring(in.path, a.roughness);
  return a;
}

int run_embed(Context& c) {
  const std::string input = c.args.input(), out = c.args.output();
  WatermarkOptions wo = read_fields<WatermarkOptions>(c.args);
  wo.key = key_of(c.args);
  const Mark bits = bits_of(c.args).value_or(mark_from_key(wo.key));
  c.threads();
  c.inputs({input});
  const std::string tmp_out = c.output(out);
  const auto tmp_json = c.optional("--json");
  const PreparedMesh in = c.load(input);
  const EmbedRun run = embed_mark(in, roughness(c.args, kRadius),
                                  read_fields<SegmentationOptions>(c.args), wo, bits);
  c.warn_below_ring(input, run.analysis.roughness);
  write_mesh(tmp_out, run.marked);
  if (tmp_json)
    c.json(tmp_json,
           Json()
               .add("input", input)
               .add("output", out)
               .merge(embed_json(run, wo, compute_msdm2(in, run.marked).value)),
           false);
  c.commit();
  if (!c.quiet)
    std::fprintf(stderr, "asperity: %s: mark %s in %d regions, RMS %.4g L, %.2f s -> %s\n",
                 input.c_str(), mark_hex(bits).c_str(), run.analysis.segmentation.regions(),
                 run.rms_displacement, run.seconds, out.c_str());
  return 0;
}

int run_extract(Context& c) {
  if (c.args.positional().size() != 2) throw UsageError("expected ORIGINAL and SUSPECT");
  const std::string original = c.args.positional()[0], suspect_path = c.args.positional()[1];
  const uint64_t key = key_of(c.args);
  const auto truth = bits_of(c.args);
  c.threads();
  c.inputs({original, suspect_path});
  const auto tmp_json = c.optional("--json");
  const PreparedMesh in = c.load(original);
  TriMesh suspect = c.load(suspect_path).mesh;
  if (suspect.V.rows() != in.mesh.V.rows() || suspect.F != in.mesh.F)
    throw InvalidInput(suspect_path + ": connectivity differs from " + original +
                       " (extraction is non-blind: same vertices and faces needed)");
  const auto t0 = std::chrono::steady_clock::now();
  if (c.args.flag("--register")) suspect.V = register_similarity(in.mesh, suspect);
  const WatermarkAnalysis a = analyse(c, in);
  const Extraction e = extract_watermark(in.mesh, suspect, *a.basis, key);
  const double seconds = seconds_since(t0);
  std::printf("%s\n", mark_hex(e.bits).c_str());
  Json j;
  j.add("original", original).add("suspect", suspect_path).add("bits", mark_hex(e.bits));
  if (truth) {
    const double corr = mark_correlation(*truth, e.bits), ber = bit_error_rate(*truth, e.bits);
    std::printf("correlation %.2f %%\nbit error rate %.4f\n", corr, ber);
    j.add("true_bits", mark_hex(*truth)).add("correlation", corr).add("bit_error_rate", ber);
  }
  c.json(tmp_json,
         j.add("regions", static_cast<int64_t>(a.segmentation.regions()))
             .add("registered", std::string(c.args.flag("--register") ? "true" : "false"))
             .add("seconds", seconds),
         false);
  c.commit();
  if (!c.quiet) std::fprintf(stderr, "asperity: extracted in %.2f s\n", seconds);
  return 0;
}

Help attack_help() {
  return {
      "asperity attack INPUT -o OUT ATTACK [--seed S]",
      "One seeded, connectivity-preserving attack (same vertices and faces in OUT).\n",
      {{"attacks",
        {{"--noise", "E", "U(-E, E) added to each coordinate, E fraction of L (0-1)"},
         {"--scale-nonuniform", "S",
          "per-axis factors in [1 - S, 1 + S] about the bbox centre, S in [0, 0.999]"},
         {"--smooth", "N", "N umbrella smoothing steps, gamma 0.5 (0-100000)"},
         {"--quantize", "B", "B-bit uniform quantization on the cubic grid, cell centres (1-30)"},
         {"--similarity", "",
          "random rotation, translation (each component in [-L, L]) and uniform scale in "
          "[1/2, 2]"}}},
       {"options",
        {{"-o, --output", "FILE", "output mesh (.off, .obj, .ply or .stl; required)"},
         {"--seed", "S", "seed; the same seed gives the same output [default 1, 0-2^31-1]"},
         {"--quiet", "", "no warnings on stderr"}}}}};
}

int run_attack(Context& c) {
  const std::string input = c.args.input(), out = c.args.output();
  int chosen = c.args.flag("--similarity");
  for (const char* a : {"--noise", "--scale-nonuniform", "--smooth", "--quantize"})
    chosen += c.args.value(a).has_value();
  if (chosen != 1)
    throw UsageError(
        "choose exactly one of --noise, --scale-nonuniform, --smooth, --quantize, --similarity");
  const auto seed = static_cast<uint64_t>(c.args.integer("--seed", 1, 0, 2147483647));
  c.inputs({input});
  const std::string tmp = c.output(out);
  const TriMesh mesh = c.load(input).mesh;
  Positions V;
  if (c.args.value("--noise"))
    V = attack_noise(mesh, c.args.number("--noise", 0, 0, 1), seed);
  else if (c.args.value("--scale-nonuniform"))
    V = attack_scale_nonuniform(mesh, c.args.number("--scale-nonuniform", 0, 0, 0.999), seed);
  else if (c.args.value("--smooth"))
    V = attack_smooth(mesh, c.args.integer("--smooth", 0, 0, 100000));
  else if (c.args.value("--quantize"))
    V = attack_quantize(mesh, c.args.integer("--quantize", 0, 1, 30));
  else
    V = attack_similarity(mesh, seed);
  write_mesh(tmp, TriMesh{V, mesh.F});
  c.commit();
  if (!c.quiet) std::fprintf(stderr, "asperity: %s -> %s\n", input.c_str(), out.c_str());
  return 0;
}

}  // namespace

const Command kSegment{"segment", segment_help, run_segment};
const Command kWatermark{
    "watermark", watermark_help, [](Context&) -> int {
      throw UsageError("watermark needs embed or extract (see asperity watermark --help)");
    }};
const Command kEmbed{"watermark embed", embed_help, run_embed};
const Command kExtract{"watermark extract", extract_help, run_extract};
const Command kAttack{"attack", attack_help, run_attack};

}  // namespace asperity::cli
