// `asperity segment`, `asperity watermark embed|extract` and `asperity attack`: the
// roughness-adaptive spectral watermark of Lavoue 2009 section 5.2 (docs/watermarking.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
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
#include "asperity/io/mesh_io.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/roughness/roughness.h"
#include "cli.h"
#include "commands.h"

namespace asperity::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::string segment_help() {
  const SegmentationOptions d;
  return help_text(R"(usage: asperity segment INPUT -o OUT.ply [options]

Variational shape approximation driven by roughness (Lavoue 2009 section 5.2): connected
regions of similar mean roughness, then regions above the size cap split in connected halves.
Writes a binary PLY with a float vertex property `region` (majority of the incident faces)
and a colour per region.

options:
  -o, --output FILE         output PLY (required)
  --regions K               VSA proxies [default {regions}, >= 1]
  --iterations N            flooding + fitting iterations [default {iterations}, 0..1000]
  --max-region N            largest region, vertices [default {max}, 100..100000]
  --scale E                 roughness scale eps, fraction of L [default {scale}, (0, 0.25]]
)" + radius_rule_help() +
                       R"(  --threads N               threads [default: all cores]
  --quiet                   no warnings on stderr
)",
                   {{"regions", num(d.regions)},
                    {"iterations", num(d.iterations)},
                    {"max", num(d.max_region_vertices)},
                    {"scale", num(RoughnessOptions{}.scale)}});
}

std::string watermark_help() {
  const SegmentationOptions d;
  return help_text(R"(usage: asperity watermark embed INPUT -o OUT --key K [options]
       asperity watermark extract ORIGINAL SUSPECT --key K [options]

Ohbuchi's spectral watermark, 64 bits repeated in every roughness region (eigenvectors of
each region's Kirchhoff Laplacian, chip rate floor((n_j - 1) / 64), keyed +-1 chips).
Extraction is non-blind: it needs the original (same vertices and faces) and the key, and
prints the 64 bits as 16 hex digits (bit k = bit k of the number).

embed options:
  -o, --output FILE         watermarked mesh (.off, .obj, .ply or .stl; required)
  --key K                   key, unsigned 64-bit integer (required)
  --bits HEX16              the mark, 1 to 16 hex digits [default: drawn from the key]
  --strength A              alpha, fraction of L [default {strength}, 0..1]
  --adaptive                alpha_j = A (R_j - R_min) / (R_mean - R_min) (eq. 13)
  --json FILE               bits, regions, strengths, RMS displacement, MSDM2 vs INPUT
extract options:
  --key K                   key used at embedding (required)
  --bits HEX16              the true mark: also print correlation (%) and bit error rate
  --register                first fit a similarity (Umeyama) of SUSPECT onto ORIGINAL
  --json FILE               bits, correlation, bit error rate
common options:
  --regions K               VSA proxies [default {regions}]
  --iterations N            flooding + fitting iterations [default {iterations}, 0..1000]
  --max-region N            largest region, vertices [default {max}, 100..100000]
  --scale E                 roughness scale eps, fraction of L [default {scale}, (0, 0.25]]
)" + radius_rule_help() +
                       R"(  --threads N               threads [default: all cores]
  --quiet                   no warnings or summary on stderr
)",
                   {{"strength", num(WatermarkOptions{}.strength)},
                    {"regions", num(d.regions)},
                    {"iterations", num(d.iterations)},
                    {"max", num(d.max_region_vertices)},
                    {"scale", num(RoughnessOptions{}.scale)}});
}

const char* kAttackHelp = R"(usage: asperity attack INPUT -o OUT ATTACK [--seed S]

One seeded, connectivity-preserving attack (same vertices and faces in OUT):
  --noise E                 U(-E, E) added to each coordinate, E fraction of L (0..1)
  --scale-nonuniform S      per-axis factors in [1 - S, 1 + S] about the bbox centre (0..1)
  --smooth N                N umbrella smoothing steps, gamma 0.5 (0..100000)
  --quantize B              B-bit uniform quantization on the cubic grid, cell centres (1..30)
  --similarity              random rotation, translation (each component in [-L, L]) and
                            uniform scale in [1/2, 2]
options:
  -o, --output FILE         output mesh (.off, .obj, .ply or .stl; required)
  --seed S                  seed [default 1, 0..2^31-1]; the same seed gives the same output
  --quiet                   no warnings on stderr
)";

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

std::string hex(Mark m) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(m));
  return buf;
}

SegmentationOptions segmentation_options(const Args& args) {
  SegmentationOptions so;
  so.regions = args.integer("--regions", so.regions, 1, 1000000);
  so.iterations = args.integer("--iterations", so.iterations, 0, 1000);
  so.max_region_vertices = args.integer("--max-region", so.max_region_vertices, 100, 100000);
  return so;
}

// Roughness, segmentation and spectral basis of the original: what embed and extract share.
struct Analysis {
  Roughness roughness;
  Segmentation segmentation;
  std::unique_ptr<SpectralBasis> basis;
  double seconds_roughness = 0, seconds_segment = 0, seconds_basis = 0;
};

Analysis analyse(const std::string& name, const TriMesh& mesh, const MeshReport& report,
                 const Args& args, bool quiet) {
  Analysis a;
  RoughnessOptions ro;
  ro.scale = args.number("--scale", ro.scale, 1e-6, 0.25);
  roughness_radius_options(args, ro);
  auto t = Clock::now();
  a.roughness = compute_roughness(mesh, ro);
  warn_below_ring(name, a.roughness, ro.scale, quiet);
  a.seconds_roughness = seconds_since(t);
  t = Clock::now();
  const auto& r = a.roughness.roughness;
  a.segmentation = segment_by_roughness(mesh, {r.data(), static_cast<size_t>(r.size())},
                                        segmentation_options(args));
  a.seconds_segment = seconds_since(t);
  t = Clock::now();
  a.basis = std::make_unique<SpectralBasis>(mesh, a.segmentation, &report);
  a.seconds_basis = seconds_since(t);
  return a;
}

Rgb region_colour(int32_t j) {
  uint64_t z = static_cast<uint64_t>(j) * 0x9e3779b97f4a7c15ULL + 0x1234567ULL;
  z = (z ^ (z >> 29)) * 0xbf58476d1ce4e5b9ULL;
  return {static_cast<uint8_t>(64 + (z & 0xbf)), static_cast<uint8_t>(64 + ((z >> 8) & 0xbf)),
          static_cast<uint8_t>(64 + ((z >> 16) & 0xbf))};
}

int run_embed(int argc, char** argv) {
  const Args args(
      argc, argv, 3,
      {"-o", "--output", "--key", "--bits", "--strength", "--json", "--regions", "--iterations",
       "--max-region", "--scale", "--radius-rule", "--curvature-radius", "--threads"},
      {"--adaptive", "--quiet"});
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
  const auto json = args.value("--json");
  const std::string tmp_json = json ? outputs.add(*json) : "";
  const Loaded in = load(input, quiet);
  const TriMesh& mesh = in.mesh;
  const auto t0 = Clock::now();
  const Analysis a = analyse(input, mesh, in.report, args, quiet);
  const Eigen::VectorXd strengths = region_strengths(a.segmentation, a.roughness.roughness, wo);
  const TriMesh marked{embed_watermark(mesh, *a.basis, bits, strengths, wo.key), mesh.F};
  const double seconds_embed = seconds_since(t0);
  write_mesh(tmp_out, marked);
  const double L = bounding_box(mesh).max_side();
  const double rms =
      std::sqrt((marked.V - mesh.V).squaredNorm() / static_cast<double>(mesh.V.rows())) / L;
  if (json) {
    const double msdm2 = compute_msdm2(mesh, marked, {}, &in.report).value;
    Json s;
    for (int32_t j = 0; j < strengths.size(); ++j)
      s.add(std::to_string(j),
            Json()
                .add("strength", strengths[j])
                .add("roughness", a.segmentation.region_roughness[j])
                .add("vertices", static_cast<int64_t>(a.segmentation.region_vertices[j]))
                .add("chip_rate", static_cast<int64_t>(a.basis->chip_rate(j))));
    Json j;
    j.add("input", input)
        .add("output", out)
        .add("bits", hex(bits))
        .add("key", std::to_string(wo.key))
        .add("strength", wo.strength)
        .add("adaptive", std::string(wo.adaptive ? "true" : "false"))
        .add("regions", static_cast<int64_t>(a.segmentation.regions()))
        .add("vsa_regions", static_cast<int64_t>(a.segmentation.vsa_regions))
        .add("rms_displacement", rms)
        .add("msdm2", msdm2)
        .add("seconds", Json()
                            .add("roughness", a.seconds_roughness)
                            .add("segmentation", a.seconds_segment)
                            .add("eigen", a.seconds_basis)
                            .add("embed_total", seconds_embed))
        .add("region", s)
        .add("version", std::string(ASPERITY_VERSION));
    write_text_file(tmp_json, j.str() + "\n");
  }
  outputs.commit();
  if (!quiet)
    std::fprintf(stderr, "asperity: %s: mark %s in %d regions, RMS %.4g L, %.2f s -> %s\n",
                 input.c_str(), hex(bits).c_str(), a.segmentation.regions(), rms, seconds_embed,
                 out.c_str());
  return 0;
}

int run_extract(int argc, char** argv) {
  const Args args(argc, argv, 3,
                  {"--key", "--bits", "--json", "--regions", "--iterations", "--max-region",
                   "--scale", "--radius-rule", "--curvature-radius", "--threads"},
                  {"--register", "--quiet"});
  if (args.positional().size() != 2) throw UsageError("expected ORIGINAL and SUSPECT");
  const std::string original = args.positional()[0], suspect_path = args.positional()[1];
  const bool quiet = args.flag("--quiet");
  const uint64_t key = parse_key(args);
  const auto truth = parse_bits(args);
  apply_threads(args);
  Outputs outputs({original, suspect_path});
  const auto json = args.value("--json");
  const std::string tmp_json = json ? outputs.add(*json) : "";
  const Loaded in = load(original, quiet);
  const TriMesh& mesh = in.mesh;
  TriMesh suspect = load(suspect_path, quiet).mesh;
  if (suspect.V.rows() != mesh.V.rows() || suspect.F != mesh.F)
    throw InvalidInput(suspect_path + ": connectivity differs from " + original +
                       " (extraction is non-blind: same vertices and faces needed)");
  const auto t0 = Clock::now();
  if (args.flag("--register")) suspect.V = register_similarity(mesh, suspect);
  const Analysis a = analyse(original, mesh, in.report, args, quiet);
  const Extraction e = extract_watermark(mesh, suspect, *a.basis, key);
  const double seconds = seconds_since(t0);
  std::printf("%s\n", hex(e.bits).c_str());
  Json j;
  j.add("original", original).add("suspect", suspect_path).add("bits", hex(e.bits));
  if (truth) {
    const double corr = mark_correlation(*truth, e.bits), ber = bit_error_rate(*truth, e.bits);
    std::printf("correlation %.2f %%\nbit error rate %.4f\n", corr, ber);
    j.add("true_bits", hex(*truth)).add("correlation", corr).add("bit_error_rate", ber);
  }
  j.add("regions", static_cast<int64_t>(a.segmentation.regions()))
      .add("registered", std::string(args.flag("--register") ? "true" : "false"))
      .add("seconds", seconds)
      .add("version", std::string(ASPERITY_VERSION));
  if (json) write_text_file(tmp_json, j.str() + "\n");
  outputs.commit();
  if (!quiet) std::fprintf(stderr, "asperity: extracted in %.2f s\n", seconds);
  return 0;
}

}  // namespace

int run_segment(int argc, char** argv) {
  if (wants_help(argc, argv, 2)) return std::fputs(segment_help().c_str(), stdout), 0;
  const Args args(argc, argv, 2,
                  {"-o", "--output", "--regions", "--iterations", "--max-region", "--scale",
                   "--radius-rule", "--curvature-radius", "--threads"},
                  {"--quiet"});
  const std::string input = args.input();
  const bool quiet = args.flag("--quiet");
  const std::string out = args.output();
  if (out.size() < 4 || out.substr(out.size() - 4) != ".ply")
    throw UsageError("output '" + out + "' must end in .ply");
  const SegmentationOptions so = segmentation_options(args);
  RoughnessOptions ro;
  ro.scale = args.number("--scale", ro.scale, 1e-6, 0.25);
  roughness_radius_options(args, ro);
  apply_threads(args);
  Outputs outputs({input});
  const std::string tmp = outputs.add(out);
  const TriMesh mesh = load(input, quiet).mesh;
  const Roughness r = compute_roughness(mesh, ro);
  warn_below_ring(input, r, ro.scale, quiet);
  const Segmentation s =
      segment_by_roughness(mesh, {r.roughness.data(), static_cast<size_t>(r.roughness.size())}, so);
  std::vector<double> region(s.vertex_region.begin(), s.vertex_region.end());
  std::vector<Rgb> colours;
  for (const int32_t j : s.vertex_region)
    colours.push_back(j < 0 ? Rgb{0, 0, 0} : region_colour(j));
  const ScalarField fields[] = {{"region", region}};
  write_ply(tmp, mesh, fields, colours);
  outputs.commit();
  if (!quiet)
    std::fprintf(stderr, "asperity: %s: %d regions (%d from VSA) -> %s\n", input.c_str(),
                 s.regions(), s.vsa_regions, out.c_str());
  return 0;
}

int run_watermark(int argc, char** argv) {
  const std::string sub = argc > 2 ? argv[2] : "";
  if (sub == "embed" || sub == "extract") {
    if (wants_help(argc, argv, 3)) return std::fputs(watermark_help().c_str(), stdout), 0;
    return sub == "embed" ? run_embed(argc, argv) : run_extract(argc, argv);
  }
  if (sub == "--help" || sub == "-h") return std::fputs(watermark_help().c_str(), stdout), 0;
  throw UsageError("watermark needs embed or extract (see asperity watermark --help)");
}

int run_attack(int argc, char** argv) {
  if (wants_help(argc, argv, 2)) return std::fputs(kAttackHelp, stdout), 0;
  const Args args(
      argc, argv, 2,
      {"-o", "--output", "--noise", "--scale-nonuniform", "--smooth", "--quantize", "--seed"},
      {"--similarity", "--quiet"});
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
