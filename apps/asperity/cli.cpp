#include "cli.h"

#include "asperity/core/errors.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/experiments/report.h"
#include "asperity/io/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace asperity::cli {
namespace fs = std::filesystem;

Args::Args(int argc, char** argv, int first, const Options& accepted) {
  std::vector<std::string> valued, flags;
  for (const Option& o : accepted) {
    std::vector<std::string>& list = o.metavar.empty() ? flags : valued;
    for (size_t at = 0; at < o.name.size();) {  // "-o, --output": both spellings
      const size_t comma = std::min(o.name.find(", ", at), o.name.size());
      list.push_back(o.name.substr(at, comma - at));
      at = comma + 2;
    }
  }
  auto known = [](const std::vector<std::string>& list, const std::string& name) {
    return std::find(list.begin(), list.end(), name) != list.end();
  };
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.size() > 1 && a[0] == '-' &&
        !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a, val;
      bool has_inline = false;
      if (const auto eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) == 0) {
        name = a.substr(0, eq);
        val = a.substr(eq + 1);
        has_inline = true;
      }
      if (known(flags, name)) {
        if (has_inline) throw UsageError("option " + name + " takes no value");
        flags_[name] = true;
      } else if (known(valued, name)) {
        if (!has_inline) {
          if (i + 1 >= argc) throw UsageError("option " + name + " needs a value");
          val = argv[++i];
        }
        values_[name] = val;
      } else {
        throw UsageError("unknown option " + name + " (see --help)");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

double Args::number(const std::string& name, double fallback, double lo, double hi) const {
  const auto v = value(name);
  if (!v) return fallback;
  const std::optional<double> parsed = to_number(*v);
  if (!parsed) throw UsageError("option " + name + " needs a number, got '" + *v + "'");
  const double x = *parsed;
  if (x < lo || x > hi) {
    std::ostringstream msg;
    msg << "option " << name << " must be in [" << lo << ", " << hi << "], got " << *v;
    throw UsageError(msg.str());
  }
  return x;
}

int Args::integer(const std::string& name, int fallback, int lo, int hi) const {
  const auto v = value(name);
  if (!v) return fallback;
  int x = 0;
  const char* end = v->data() + v->size();
  const auto [ptr, ec] = std::from_chars(v->data(), end, x);
  if (ec != std::errc() || ptr != end)
    throw UsageError("option " + name + " needs a whole number, got '" + *v + "'");
  if (x < lo || x > hi)
    throw UsageError("option " + name + " must be in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got " + *v);
  return x;
}

std::vector<double> Args::numbers(const std::string& name, std::vector<double> fallback, double lo,
                                  double hi) const {
  const auto text = value(name);
  if (!text) return fallback;
  std::vector<double> out;
  for (size_t at = 0; at <= text->size();) {
    const size_t comma = std::min(text->find(',', at), text->size());
    const std::optional<double> x = to_number(std::string_view(*text).substr(at, comma - at));
    if (!x || *x < lo || *x > hi)
      throw UsageError(name + " expects comma-separated numbers in [" + num(lo) + ", " + num(hi) +
                       "], got '" + *text + "'");
    out.push_back(*x);
    at = comma + 1;
  }
  return out;
}

std::vector<double> parse_scales(const Args& args, double fallback) {
  const std::vector<double> out = args.numbers("--scale", {fallback}, kMinScale, kMaxScale);
  for (size_t k = 0; k < out.size(); ++k)
    for (size_t j = 0; j < k; ++j)
      if (out[j] == out[k]) throw UsageError("--scale lists " + num(out[k]) + " twice");
  return out;
}

std::string Args::input() const {
  if (positional_.size() != 1)
    throw UsageError(positional_.empty() ? "missing INPUT" : "expected one INPUT");
  return positional_[0];
}

std::string Args::output(const std::string& what) const {
  auto o = value("-o");
  if (!o) o = value("--output");
  if (!o) throw UsageError("missing -o " + what);
  return *o;
}

std::string Args::output(const std::string& what, const std::string& extension) const {
  std::string o = output(what);
  require_extension("output", o, extension);
  return o;
}

bool ends_with(const std::string& path, const std::string& suffix) {
  return path.size() >= suffix.size() &&
         path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void require_extension(const std::string& what, const std::string& path,
                       const std::string& extension) {
  if (!ends_with(path, extension))
    throw UsageError(what + " '" + path + "' must end in " + extension);
}

std::optional<double> to_number(std::string_view text) {
  double x = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, x);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// --help: the option names in a column of kColumn characters, the help wrapped at kWidth.
constexpr size_t kColumn = 28, kWidth = 94;

std::string format_option(const Option& o) {
  std::string out = "  " + o.name + (o.metavar.empty() ? "" : " " + o.metavar);
  if (out.size() + 2 > kColumn)
    out += "\n" + std::string(kColumn, ' ');
  else
    out.append(kColumn - out.size(), ' ');
  size_t column = kColumn;
  // "[default X" stays on one line (a reader, and CliDefaults, look for it whole).
  std::string text = o.help;
  for (size_t at = text.find("[default "); at != std::string::npos; at = text.find("[default ", at))
    text[at + 8] = '\x1f';
  std::istringstream words(text);
  bool first = true;
  for (std::string word; words >> word; first = false) {
    if (!first && column + 1 + word.size() > kWidth) {
      out += "\n" + std::string(kColumn, ' ');
      column = kColumn;
    } else if (!first) {
      out += ' ';
      ++column;
    }
    out += word;
    column += word.size();
  }
  std::replace(out.begin(), out.end(), '\x1f', ' ');
  return out + "\n";
}

std::string Help::str() const {
  std::string out = "usage: " + usage + "\n\n" + about;
  for (size_t k = 0; k < sections.size(); ++k) {
    out += (k == 0 ? "\n" : "") + sections[k].first + ":\n";
    for (const Option& o : sections[k].second) out += format_option(o);
  }
  return out;
}

Options Help::all() const {
  Options out;
  for (const auto& [title, options] : sections) out = out + options;
  return out;
}

bool help_asked(int argc, char** argv, int first, const Help& help) {
  if (!wants_help(argc, argv, first)) return false;
  std::fputs(help.str().c_str(), stdout);
  return true;
}

namespace opt {
Option output(const std::string& metavar, const std::string& what) {
  return {"-o, --output", metavar, what};
}
Option json(const std::string& what) {
  return {"--json", "FILE", what};
}
Option csv(const std::string& what) {
  return {"--csv", "FILE", what};
}
Option threads(const std::string& what) {
  return {"--threads", "N", what};
}
Option quiet(const std::string& what) {
  return {"--quiet", "", what};
}
Option scale(const std::string& metavar, const std::string& what) {
  return {"--scale", metavar, what + " [default " + num(RoughnessOptions{}.scale) + "]"};
}
Options radius_rule() {
  return {{"--radius-rule", "RULE",
           "curvature ball radius rho: scale: eps/2 (default); auto: max(R, mean edge length), "
           "the paper's rule; fixed: exactly R"},
          {"--curvature-radius", "R",
           "R for auto and fixed, fraction of L [default " +
               num(RoughnessOptions{}.curvature_radius) + "]; alone it means --radius-rule fixed"}};
}
Options smoothing(bool fix_boundary) {
  Options out = {
      {"--smoothing", "VARIANT", "robust, literal or feature (see asperity roughness --help)"},
      {"--iterations", "N",
       "Taubin iterations [default " + num(RoughnessOptions{}.smoothing.iterations) + ", 0-1000]"}};
  if (fix_boundary)
    out.push_back({"--fix-boundary", "", "keep boundary vertices in place while smoothing"});
  return out;
}
Options segmentation(bool iterations) {
  const SegmentationOptions d;
  Options out = {{"--regions", "K", "VSA proxies [default " + num(d.regions) + ", >= 1]"}};
  if (iterations)
    out.push_back({"--iterations", "N",
                   "flooding + fitting iterations [default " + num(d.iterations) + ", 0-1000]"});
  out.push_back(
      {"--max-region", "N",
       "largest region, vertices [default " + num(d.max_region_vertices) + ", 100-100000]"});
  return out;
}
Option seed(const std::string& what, uint64_t fallback) {
  return {"--seed", "S", what + " [default " + std::to_string(fallback) + ", 0-2^31-1]"};
}
}  // namespace opt

void Progress::operator()(const char* stage, double fraction) {
  if (quiet_ || seconds_since(start_) < 1.0) return;
  std::fprintf(stderr, "asperity: [%3.0f%%] %s\n", 100 * fraction, stage);
}

void write_json(const std::string& path, const Json& json) {
  write_text_file(path, json.str() + "\n");
}

}  // namespace asperity::cli

namespace asperity::cli {

bool wants_help(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") return true;
  return false;
}

Loaded load(const std::string& path, bool quiet) {
  Loaded in;
  const auto t0 = std::chrono::steady_clock::now();
  in.mesh = read_mesh(path);
  in.read_seconds = seconds_since(t0);
  in.report = check(path, in.mesh, quiet);
  return in;
}

MeshReport check(const std::string& path, const TriMesh& mesh, bool quiet) {
  require_valid(mesh);
  MeshReport report = analyze(mesh);
  if (!quiet && !report.clean())
    std::fprintf(stderr, "asperity: warning: %s: %s (handled as documented)\n", path.c_str(),
                 report.warnings().c_str());
  return report;
}

RadiusRule radius_rule(const Args& args) {
  const std::string rule = args.value("--radius-rule").value_or("auto");
  if (rule == "auto") return RadiusRule::AtLeastMeanEdge;
  if (rule == "fixed") return RadiusRule::Fixed;
  if (rule == "scale")
    throw UsageError("--radius-rule scale applies to roughness (rho = eps/2); use auto or fixed");
  throw UsageError("--radius-rule must be auto or fixed, got '" + rule + "'");
}

namespace {
void roughness_radius_options(const Args& args, RoughnessOptions& ro) {
  std::optional<RoughnessRadiusRule> rule;
  if (args.value("--radius-rule"))
    rule = args.choice("--radius-rule", ro.radius_rule, roughness_radius_rule_names());
  // The library's rule: a radius alone means fixed (its refusal in the CLI's words).
  try {
    ro.radius_rule = resolve_radius_rule(rule, args.value("--curvature-radius").has_value());
  } catch (const InvalidInput&) {
    throw UsageError(
        "--curvature-radius does not apply to --radius-rule scale (rho = eps/2); use "
        "--radius-rule fixed or auto");
  }
  ro.curvature_radius =
      args.number("--curvature-radius", ro.curvature_radius, kMinCurvatureRadius, 1.0);
}
}  // namespace

void scale_option(const Args& args, RoughnessOptions& o) {
  o.auto_scale = args.value("--scale") == "auto";
  if (!o.auto_scale) o.scale = args.number("--scale", o.scale, kMinScale, kMaxScale);
}

RoughnessOptions roughness_args(const Args& args, bool smoothing, bool scale) {
  RoughnessOptions o;
  if (scale) scale_option(args, o);
  roughness_radius_options(args, o);
  if (smoothing) {
    o.smoothing.iterations = args.integer("--iterations", o.smoothing.iterations, 0, 1000);
    o.smoothing.fix_boundary = args.flag("--fix-boundary");
    o.smoothing.variant =
        args.choice("--smoothing", o.smoothing.variant, smoothing_variant_names());
  }
  return o;
}

SegmentationOptions segmentation_args(const Args& args, SegmentationOptions so) {
  so.regions = args.integer("--regions", so.regions, 1, 1000000);
  so.iterations = args.integer("--iterations", so.iterations, 0, 1000);
  so.max_region_vertices = args.integer("--max-region", so.max_region_vertices, 100, 100000);
  return so;
}

void warn_below_ring(const std::string& input, const Roughness& r, bool quiet) {
  if (quiet || !r.windows_below_ring) return;
  std::fprintf(stderr,
               "asperity: warning: %s: mean edge length %.3g L exceeds 2 x scale (%.3g L): the "
               "windows are smaller than one ring and sharp edges may read as rough; use "
               "--scale auto (%.3g here) or --radius-rule auto\n",
               input.c_str(), r.mean_edge, 2 * r.scale, r.suggested_scale);
}

void apply_threads(const Args& args) {
  set_thread_count(args.integer("--threads", 0, 1, kMaxThreads));
}

}  // namespace asperity::cli
