#include "cli.h"

#include <cmath>
#include <cstdio>

#include "asperity/core/threads.h"
#include "asperity/core/timing.h"
#include "asperity/io/mesh_io.h"

namespace asperity::cli {

RoughnessOptions roughness(const Args& args, Names names, bool scale_list) {
  const std::vector<std::string_view> accepted(names);
  return read_roughness_options(
      [&](const Field<RoughnessOptions>& f) -> std::optional<std::string> {
        if (f.option.empty() || (scale_list && f.name == "scale")) return std::nullopt;
        const std::string option(f.option);
        if (f.type == FieldType::Flag)
          return args.flag(option) ? std::optional<std::string>("true") : std::nullopt;
        return args.value(option);
      },
      [](const Field<RoughnessOptions>& f) { return "option " + std::string(f.option); }, accepted);
}

std::vector<double> scales(const Args& args, double fallback) {
  const std::vector<double> out = args.numbers("--scale", {fallback}, kMinScale, kMaxScale);
  for (size_t k = 0; k < out.size(); ++k)
    for (size_t j = 0; j < k; ++j)
      if (out[j] == out[k]) throw UsageError("--scale lists " + num(out[k]) + " twice");
  return out;
}

std::string Help::str() const {
  std::string out = "usage: " + usage + "\n\n" + about;
  for (size_t k = 0; k < sections.size(); ++k) {
    out += (k == 0 ? "\n" : "") + sections[k].first + ":\n";
    for (const Option& o : sections[k].second) out += format_option(o.name, o.metavar, o.help);
  }
  return out;
}

Options Help::all() const {
  Options out;
  for (const auto& [title, options] : sections) out = out + options;
  return out;
}

void Context::progress(const char* stage, double fraction) const {
  if (quiet || seconds_since(start) < 1.0) return;
  std::fprintf(stderr, "asperity: [%3.0f%%] %s\n", 100 * fraction, stage);
}

PreparedMesh Context::load(const std::string& path) const {
  PreparedMesh in = read_prepared_mesh(path);
  warn(path, in.report);
  return in;
}

void Context::warn(const std::string& path, const MeshReport& report) const {
  if (!quiet && !report.clean())
    std::fprintf(stderr, "asperity: warning: %s: %s (handled as documented)\n", path.c_str(),
                 report.warnings().c_str());
}

void Context::warn_below_ring(const std::string& path, const Roughness& r) const {
  if (quiet || !r.windows_below_ring) return;
  std::fprintf(stderr,
               "asperity: warning: %s: mean edge length %.3g L exceeds 2 x scale (%.3g L): the "
               "windows are smaller than one ring and sharp edges may read as rough; use "
               "--scale auto (%.3g here) or --radius-rule auto\n",
               path.c_str(), r.mean_edge, 2 * r.scale, r.suggested_scale);
}

void Context::json(const std::optional<std::string>& tmp, Json j, bool threads, bool rss) const {
  if (!tmp) return;
  if (threads) j.add("threads", static_cast<int64_t>(thread_count()));
  if (rss) j.add("peak_rss_bytes", peak_rss_bytes());
  write_text_file(*tmp, j.add("version", std::string(ASPERITY_VERSION)).str() + "\n");
}

void Context::threads() const {
  set_thread_count(args.integer("--threads", 0, 1, kMaxThreads));
}

}  // namespace asperity::cli
