// asperity command-line tool: dispatches to the subcommands listed in kUsage below.
//
// Exit codes: 0 success, 1 internal error, 2 bad input or usage.

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "asperity/core/errors.h"
#include "cli.h"
#include "commands.h"

namespace {

const char* kUsage =
    R"(asperity )" ASPERITY_VERSION R"( - local roughness of triangle meshes (Lavoue 2009)

usage:
  asperity roughness INPUT -o OUT.ply [options]   roughness map (PLY with colours, CSV, JSON)
  asperity curvature INPUT -o OUT.ply [options]   normal-cycle principal curvatures
  asperity info INPUT [--json FILE]               what the file holds and what is wrong with it
  asperity compare REF TEST --metric M [options]  msdm, msdm2, rms or hausdorff distance
  asperity mask-noise INPUT -o OUT --on rough|smooth --rms R
                                                  noise on one roughness class at equal RMS
  asperity experiment masking|simplification|estimators|watermark|compression MESH... -o DIR
                                                  the paper's evaluation experiments
  asperity segment INPUT -o OUT.ply [--regions K]  regions of similar roughness (VSA)
  asperity watermark embed INPUT -o OUT --key K   roughness-adaptive spectral watermark
  asperity watermark extract ORIGINAL SUSPECT --key K
                                                  the 64 bits (non-blind)
  asperity attack INPUT -o OUT --noise E|...      seeded attacks on a watermarked mesh
  asperity render INPUT -o OUT.png [--view V]      picture of a map (PNG, colour bar)
  asperity report INPUT... -o OUT.html             interactive page of the maps (three.js)
  asperity batch INPUT... -o DIR [--jobs N]       maps of many meshes, summary, resumable
  asperity compress INPUT -o OUT.asp [--mode M]   roughness-adaptive mesh codec
  asperity decompress IN.asp -o OUT.ply           decode an .asp stream
  asperity experiment compression MESH... -o DIR  the codec against Draco and meshoptimizer
  asperity COMMAND --help                         the options of a command
  asperity --version

Inputs: OFF, PLY (ASCII/binary), OBJ, STL (ASCII/binary).
Lengths are fractions of L, the largest side of the bounding box, unless named -absolute.
Exit codes: 0 success, 1 internal error, 2 bad input or usage.
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace asperity;
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = argv[1];
  try {
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (command == "--version") {
      std::puts("asperity " ASPERITY_VERSION);
      return 0;
    }
    if (command == "roughness") return cli::run_roughness(argc, argv);
    if (command == "curvature") return cli::run_curvature(argc, argv);
    if (command == "info") return cli::run_info(argc, argv);
    if (command == "compare") return cli::run_compare(argc, argv);
    if (command == "mask-noise") return cli::run_mask_noise(argc, argv);
    if (command == "experiment") return cli::run_experiment(argc, argv);
    if (command == "segment") return cli::run_segment(argc, argv);
    if (command == "watermark") return cli::run_watermark(argc, argv);
    if (command == "attack") return cli::run_attack(argc, argv);
    if (command == "compress") return cli::run_compress(argc, argv);
    if (command == "render") return cli::run_render(argc, argv);
    if (command == "report") return cli::run_report(argc, argv);
    if (command == "batch") return cli::run_batch(argc, argv);
    if (command == "decompress") return cli::run_decompress(argc, argv);
    throw cli::UsageError("unknown command '" + command + "' (see asperity --help)");
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "asperity: error: %s\n", e.what());
    return 2;
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "asperity: error: %s\n", e.what());
    return 2;
  } catch (const FormatError& e) {
    std::fprintf(stderr, "asperity: error: %s\n", e.what());
    return 2;
  } catch (const IoError& e) {
    std::fprintf(stderr, "asperity: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "asperity: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asperity: internal error: %s\n", e.what());
    return 1;
  }
}
