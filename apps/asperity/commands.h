#pragma once
// One function per subcommand; each returns the exit code or throws (see main.cpp).

namespace asperity::cli {

int run_roughness(int argc, char** argv);
int run_curvature(int argc, char** argv);
int run_info(int argc, char** argv);
int run_compare(int argc, char** argv);
int run_mask_noise(int argc, char** argv);
/// `asperity experiment masking|simplification|estimators|watermark|compression`
/// (experiments.cpp, on the experiments layer).
int run_experiment(int argc, char** argv);
/// `asperity segment`, `watermark embed|extract`, `attack` (watermark_commands.cpp).
int run_segment(int argc, char** argv);
int run_watermark(int argc, char** argv);
int run_attack(int argc, char** argv);
/// `asperity compress` and `decompress` (codec_commands.cpp).
int run_compress(int argc, char** argv);
/// `asperity render` (render_command.cpp).
int run_render(int argc, char** argv);
/// `asperity batch` (batch_command.cpp).
int run_batch(int argc, char** argv);
int run_decompress(int argc, char** argv);
/// `asperity report` (report_command.cpp).
int run_report(int argc, char** argv);

}  // namespace asperity::cli
