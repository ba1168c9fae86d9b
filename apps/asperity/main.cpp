// asperity command-line tool: dispatches to kCommands; exit codes 0 ok, 1 internal, 2 bad input.

#include <cstdio>
#include <exception>
#include <string>
#include <utility>

#include "asperity/core/errors.h"
#include "asperity/core/process_heap.h"
#include "cli.h"

namespace {

const std::string kUsage = std::string(asperity::cli::command_description("asperity"));

// The commands; a name of two words is a subcommand of a group (its help names them).
using namespace asperity::cli;  // NOLINT: the table below names every command
const Command* const kCommands[] = {
    &kRoughness, &kCurvature,      &kInfo,       &kCompare,        &kMaskNoise,   &kExperiment,
    &kMasking,   &kSimplification, &kEstimators, &kWatermarkExp,   &kCompression, &kSegment,
    &kWatermark, &kEmbed,          &kExtract,    &kAttack,         &kCompress,    &kDecompress,
    &kRender,    &kReport,         &kBatch,      &kWatermarkBench, &kTile,        &kTileSplit,
    &kTileRun,   &kTileStitch};

// The command of argv (the longest name that matches), and where its arguments start.
std::pair<const Command*, int> find_command(int argc, char** argv) {
  for (const Command* c : kCommands)
    if (argc > 2 && std::string(argv[1]) + " " + argv[2] == c->name) return {c, 3};
  for (const Command* c : kCommands)
    if (argv[1] == std::string(c->name)) return {c, 2};
  return {nullptr, 0};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace asperity;
  tune_process_heap();  // before anything allocates: see its header
  if (argc < 2) return std::fputs(kUsage.c_str(), stderr), 2;
  const std::string command = argv[1];
  try {
    if (command == "--help" || command == "-h" || command == "help")
      return std::fputs(kUsage.c_str(), stdout), 0;
    if (command == "--version") return std::puts("asperity " ASPERITY_VERSION), 0;
    const auto [c, first] = find_command(argc, argv);
    if (!c) throw cli::UsageError("unknown command '" + command + "' (see asperity --help)");
    const cli::Help help = c->help();
    for (int i = first; i < argc; ++i)
      if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h")
        return std::fputs(help.str().c_str(), stdout), 0;
    const cli::Args args(argc, argv, first, help.all());
    cli::Context context(args);
    return c->run(context);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "asperity: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    // Exit code 2 for every error a user can cause (bad usage or input, a file that cannot be
    // read or written; cli::UsageError is an InvalidInput), 1 for the others.
    const bool user = dynamic_cast<const InvalidInput*>(&e) ||
                      dynamic_cast<const FormatError*>(&e) || dynamic_cast<const IoError*>(&e);
    std::fprintf(stderr, user ? "asperity: error: %s\n" : "asperity: internal error: %s\n",
                 e.what());
    return user ? 2 : 1;
  }
}
