// `asperity segment`, `asperity watermark embed|extract` and `asperity attack`: the
// roughness-adaptive spectral watermark of Lavoue 2009 section 5.2 (docs/watermarking.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "asperity/applications/attacks.h"
#include "asperity/applications/registration.h"
#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/core/threads.h"
#include "asperity/core/toolkit.h"
#include "asperity/experiments/result_json.h"
#include "asperity/io/colormap.h"
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/roughness/roughness.h"
#include "cli.h"
#include "commands.h"

namespace asperity::cli {
namespace {

using Clock = std::chrono::steady_clock;

Help segment_help() {
  return {
      "asperity segment INPUT -o OUT.ply [options]",
      R"(Variational shape approximation driven by roughness (Lavoue 2009 section 5.2): connected
regions of similar mean roughness, then regions above the size cap split in connected halves.
Writes a binary PLY with a float vertex property `scalar_region` (majority of the incident faces)
and a colour per region.
)",
      {{"options", Options{opt::output("FILE", "output PLY (required)")} + opt::segmentation(true) +
                       Options{opt::scale("E|auto", "roughness scale eps, fraction of L")} +
                       opt::radius_rule() +
                       Options{opt::threads(), opt::quiet("no warnings on stderr")}}}};
}

// The options that embed and extract share.
Options watermark_common() {
  return opt::segmentation(true) +
         Options{opt::scale("E|auto", "roughness scale eps, fraction of L")} + opt::radius_rule() +
         Options{opt::threads(), opt::quiet("no warnings or summary on stderr")};
}

// The own options of embed and of extract (each also accepts watermark_common()).
Options embed_options() {
  return {opt::output("FILE", "watermarked mesh (.off, .obj, .ply or .stl; required)"),
          {"--key", "K", "key, unsigned 64-bit integer (required)"},
          {"--bits", "HEX16", "the mark, 1 to 16 hex digits [default: drawn from the key]"},
          {"--strength", "A",
           "alpha, fraction of L [default " + num(WatermarkOptions{}.strength) + ", 0-1]"},
          {"--adaptive", "", "alpha_j = A (R_j - R_min) / (R_mean - R_min) (eq. 13)"},
          opt::json("bits, regions, strengths, RMS displacement, MSDM2 vs INPUT")};
}

Options extract_options() {
  return {{"--key", "K", "key used at embedding (required)"},
          {"--bits", "HEX16", "the true mark: also print correlation (%) and bit error rate"},
          {"--register", "", "first fit a similarity (Umeyama) of SUSPECT onto ORIGINAL"},
          opt::json("bits, correlation, bit error rate")};
}

Help watermark_help() {
  return {
      "asperity watermark embed INPUT -o OUT --key K [options]\n"
      "       asperity watermark extract ORIGINAL SUSPECT --key K [options]",
      R"(Ohbuchi's spectral watermark, 64 bits repeated in every roughness region (eigenvectors of
each region's Kirchhoff Laplacian, chip rate floor((n_j - 1) / 64), keyed +-1 chips).
Extraction is non-blind: it needs the original (same vertices and faces) and the key, and
prints the 64 bits as 16 hex digits (bit k = bit k of the number).
)",
      {{"embed options", embed_options()},
       {"extract options", extract_options()},
       {"common options", watermark_common()}}};
}

Help attack_help() {
  return {
      "asperity attack INPUT -o OUT ATTACK [--seed S]",
      "One seeded, connectivity-preserving attack (same vertices and faces in OUT).\n",
      {{"attacks",
        {{"--noise", "E", "U(-E, E) added to each coordinate, E fraction of L (0-1)"},
         {"--scale-nonuniform", "S",
          "per-axis factors in [1 - S, 1 + S] about the bbox centre (0-1)"},
         {"--smooth", "N", "N umbrella smoothing steps, gamma 0.5 (0-100000)"},
         {"--quantize", "B", "B-bit uniform quantization on the cubic grid, cell centres (1-30)"},
         {"--similarity", "",
          "random rotation, translation (each component in [-L, L]) and uniform scale in "
          "[1/2, 2]"}}},
       {"options",
        {opt::output("FILE", "output mesh (.off, .obj, .ply or .stl; required)"),
         opt::seed("seed; the same seed gives the same output", 1),
         opt::quiet("no warnings on stderr")}}}};
}

uint64_t parse_key(const Args& args) {
  const auto k = args.value("--key");
  if (!k) throw UsageError("missing --key K");
  if (k->empty() || k->find_first_not_of("0123456789") != std::string::npos || k->size() > 20)
    throw UsageError("--key must be an unsigned 64-bit integer, got '" + *k + "'");
  try {
    return std::stoull(*k);
  } catch (const std::exception&) {
    throw UsageError("--key must be an unsigned 64-bit integer, got '" + *k + "'");
  }
}

std::optional<Mark> parse_bits(const Args& args) {
  const auto b = args.value("--bits");
  if (!b) return std::nullopt;
  std::string h = *b;
  if (h.size() > 2 && (h.substr(0, 2) == "0x" || h.substr(0, 2) == "0X")) h = h.substr(2);
  if (h.empty() || h.size() > 16 ||
      h.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw UsageError("--bits must be 1 to 16 hex digits, got '" + *b + "'");
  return std::stoull(h, nullptr, 16);
}

// The roughness, segmentation and spectral basis of the original (what embed and extract
// share), with the warning of a roughness map whose windows are below one ring.
WatermarkAnalysis analyse(const std::string& name, const TriMesh& mesh, const MeshReport& report,
                          const Args& args, bool quiet) {
  const RoughnessOptions ro = roughness_args(args, false);
  WatermarkAnalysis a = analyse_for_watermark(mesh, ro, segmentation_args(args), &report);
  warn_below_ring(name, a.roughness, quiet);
  return a;
}

int run_embed(int argc, char** argv) {
  const Args args(argc, argv, 3, embed_options() + watermark_common());
  const std::string input = args.input();
  const bool quiet = args.flag("--quiet");
  const std::string out = args.output();
  WatermarkOptions wo;
  wo.key = parse_key(args);
  wo.strength = args.number("--strength", wo.strength, 0, 1);
  wo.adaptive = args.flag("--adaptive");
  const Mark bits = parse_bits(args).value_or(mark_from_key(wo.key));
  apply_threads(args);
  Outputs outputs({input});
  const std::string tmp_out = outputs.add(out);
  const auto tmp_json = outputs.add(args.value("--json"));
  const Loaded in = load(input, quiet);
  const TriMesh& mesh = in.mesh;
  const auto t0 = Clock::now();
  const WatermarkAnalysis a = analyse(input, mesh, in.report, args, quiet);
  const Eigen::VectorXd strengths = region_strengths(a.segmentation, a.roughness.roughness, wo);
  const TriMesh marked{embed_watermark(mesh, *a.basis, bits, strengths, wo.key), mesh.F};
  const double seconds_embed = seconds_since(t0);
  write_mesh(tmp_out, marked);
  const double rms = rms_displacement(mesh.V, marked.V) / bounding_box(mesh).max_side();
  if (tmp_json) {
    const double msdm2 = compute_msdm2(mesh, marked, {}, &in.report).value;
    Json j;
    j.add("input", input)
        .add("output", out)
        .add("bits", mark_hex(bits))
        .add("key", std::to_string(wo.key))
        .add("strength", wo.strength)
        .add("adaptive", std::string(wo.adaptive ? "true" : "false"))
        .add("regions", static_cast<int64_t>(a.segmentation.regions()))
        .add("vsa_regions", static_cast<int64_t>(a.segmentation.vsa_regions))
        .add("rms_displacement", rms)
        .add("msdm2", msdm2)
        .add("seconds", Json()
                            .add("roughness", a.seconds_roughness)
                            .add("segmentation", a.seconds_segmentation)
                            .add("eigen", a.seconds_basis)
                            .add("embed_total", seconds_embed))
        .add("region", experiments::region_table(a.segmentation, *a.basis, strengths))
        .add("version", std::string(ASPERITY_VERSION));
    write_json(*tmp_json, j);
  }
  outputs.commit();
  if (!quiet)
    std::fprintf(stderr, "asperity: %s: mark %s in %d regions, RMS %.4g L, %.2f s -> %s\n",
                 input.c_str(), mark_hex(bits).c_str(), a.segmentation.regions(), rms,
                 seconds_embed, out.c_str());
  return 0;
}

int run_extract(int argc, char** argv) {
  const Args args(argc, argv, 3, extract_options() + watermark_common());
  if (args.positional().size() != 2) throw UsageError("expected ORIGINAL and SUSPECT");
  const std::string original = args.positional()[0], suspect_path = args.positional()[1];
  const bool quiet = args.flag("--quiet");
  const uint64_t key = parse_key(args);
  const auto truth = parse_bits(args);
  apply_threads(args);
  Outputs outputs({original, suspect_path});
  const auto tmp_json = outputs.add(args.value("--json"));
  const Loaded in = load(original, quiet);
  const TriMesh& mesh = in.mesh;
  TriMesh suspect = load(suspect_path, quiet).mesh;
  if (suspect.V.rows() != mesh.V.rows() || suspect.F != mesh.F)
    throw InvalidInput(suspect_path + ": connectivity differs from " + original +
                       " (extraction is non-blind: same vertices and faces needed)");
  const auto t0 = Clock::now();
  if (args.flag("--register")) suspect.V = register_similarity(mesh, suspect);
  const WatermarkAnalysis a = analyse(original, mesh, in.report, args, quiet);
  const Extraction e = extract_watermark(mesh, suspect, *a.basis, key);
  const double seconds = seconds_since(t0);
  std::printf("%s\n", mark_hex(e.bits).c_str());
  Json j;
  j.add("original", original).add("suspect", suspect_path).add("bits", mark_hex(e.bits));
  if (truth) {
    const double corr = mark_correlation(*truth, e.bits), ber = bit_error_rate(*truth, e.bits);
    std::printf("correlation %.2f %%\nbit error rate %.4f\n", corr, ber);
    j.add("true_bits", mark_hex(*truth)).add("correlation", corr).add("bit_error_rate", ber);
  }
  j.add("regions", static_cast<int64_t>(a.segmentation.regions()))
      .add("registered", std::string(args.flag("--register") ? "true" : "false"))
      .add("seconds", seconds)
      .add("version", std::string(ASPERITY_VERSION));
  if (tmp_json) write_json(*tmp_json, j);
  outputs.commit();
  if (!quiet) std::fprintf(stderr, "asperity: extracted in %.2f s\n", seconds);
  return 0;
}

}  // namespace

int run_segment(int argc, char** argv) {
  const Help help = segment_help();
  if (help_asked(argc, argv, 2, help)) return 0;
  const Args args(argc, argv, 2, help.all());
  const std::string input = args.input();
  const bool quiet = args.flag("--quiet");
  const std::string out = args.output("OUT", ".ply");
  const SegmentationOptions so = segmentation_args(args);
  const RoughnessOptions ro = roughness_args(args, false);
  apply_threads(args);
  Outputs outputs({input});
  const std::string tmp = outputs.add(out);
  const TriMesh mesh = load(input, quiet).mesh;
  const Roughness r = compute_roughness(mesh, ro);
  warn_below_ring(input, r, quiet);
  const Segmentation s = segment_by_roughness(mesh, span_of(r.roughness), so);
  const std::vector<double> region(s.vertex_region.begin(), s.vertex_region.end());
  const ScalarField fields[] = {{"region", region}};
  write_ply(tmp, mesh, fields, label_colours(s.vertex_region));
  outputs.commit();
  if (!quiet)
    std::fprintf(stderr, "asperity: %s: %d regions (%d from VSA) -> %s\n", input.c_str(),
                 s.regions(), s.vsa_regions, out.c_str());
  return 0;
}

int run_watermark(int argc, char** argv) {
  const std::string sub = argc > 2 ? argv[2] : "";
  if (help_asked(argc, argv, 2, watermark_help())) return 0;
  if (sub == "embed") return run_embed(argc, argv);
  if (sub == "extract") return run_extract(argc, argv);
  throw UsageError("watermark needs embed or extract (see asperity watermark --help)");
}

int run_attack(int argc, char** argv) {
  const Help help = attack_help();
  if (help_asked(argc, argv, 2, help)) return 0;
  const Args args(argc, argv, 2, help.all());
  const std::string input = args.input();
  const bool quiet = args.flag("--quiet");
  const std::string out = args.output();
  const int chosen = static_cast<int>(args.value("--noise").has_value()) +
                     static_cast<int>(args.value("--scale-nonuniform").has_value()) +
                     static_cast<int>(args.value("--smooth").has_value()) +
                     static_cast<int>(args.value("--quantize").has_value()) +
                     static_cast<int>(args.flag("--similarity"));
  if (chosen != 1)
    throw UsageError(
        "choose exactly one of --noise, --scale-nonuniform, --smooth, --quantize, --similarity");
  const auto seed = static_cast<uint64_t>(args.integer("--seed", 1, 0, 2147483647));
  Outputs outputs({input});
  const std::string tmp = outputs.add(out);
  const TriMesh mesh = load(input, quiet).mesh;
  Positions V;
  if (args.value("--noise"))
    V = attack_noise(mesh, args.number("--noise", 0, 0, 1), seed);
  else if (args.value("--scale-nonuniform"))
    V = attack_scale_nonuniform(mesh, args.number("--scale-nonuniform", 0, 0, 0.999), seed);
  else if (args.value("--smooth"))
    V = attack_smooth(mesh, args.integer("--smooth", 0, 0, 100000));
  else if (args.value("--quantize"))
    V = attack_quantize(mesh, args.integer("--quantize", 0, 1, 30));
  else
    V = attack_similarity(mesh, seed);
  write_mesh(tmp, TriMesh{V, mesh.F});
  outputs.commit();
  if (!quiet) std::fprintf(stderr, "asperity: %s -> %s\n", input.c_str(), out.c_str());
  return 0;
}

}  // namespace asperity::cli
