// The argument reader of the CLI (runs/command_line.h).

#include "asperity/runs/command_line.h"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "asperity/core/fields.h"

namespace asperity::cli {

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
    const std::string a = argv[i];
    if (a.size() < 2 || a[0] != '-' || std::isdigit(static_cast<unsigned char>(a[1])) ||
        a[1] == '.') {
      positional_.push_back(a);
      continue;
    }
    std::string name = a, val;
    const auto eq = a.rfind("--", 0) == 0 ? a.find('=') : std::string::npos;
    if (eq != std::string::npos) name = a.substr(0, eq), val = a.substr(eq + 1);
    if (known(flags, name)) {
      if (eq != std::string::npos) throw UsageError("option " + name + " takes no value");
      flags_[name] = true;
    } else if (known(valued, name)) {
      if (eq == std::string::npos) {
        if (i + 1 >= argc) throw UsageError("option " + name + " needs a value");
        val = argv[++i];
      }
      values_[name] = val;
    } else {
      throw UsageError("unknown option " + name + " (see --help)");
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
  double x = fallback;
  if (v && !detail::parse_number(*v, x))
    throw UsageError("option " + name + " needs a number, got '" + *v + "'");
  if (v && (x < lo || x > hi))
    throw UsageError("option " + name + " must be in [" + num(lo) + ", " + num(hi) + "], got " +
                     *v);
  return x;
}

int Args::integer(const std::string& name, int fallback, int lo, int hi) const {
  const auto v = value(name);
  if (v && v->find_first_not_of("-0123456789") != std::string::npos)
    throw UsageError("option " + name + " needs a whole number, got '" + *v + "'");
  return static_cast<int>(number(name, fallback, lo, hi));
}

std::vector<double> Args::numbers(const std::string& name, std::vector<double> fallback, double lo,
                                  double hi) const {
  const auto text = value(name);
  if (!text) return fallback;
  std::vector<double> out;
  for (size_t at = 0; at <= text->size();) {
    const size_t comma = std::min(text->find(',', at), text->size());
    double x = 0;
    if (!detail::parse_number(std::string_view(*text).substr(at, comma - at), x) || x < lo ||
        x > hi)
      throw UsageError(name + " expects comma-separated numbers in [" + num(lo) + ", " + num(hi) +
                       "], got '" + *text + "'");
    out.push_back(x);
    at = comma + 1;
  }
  return out;
}

std::string Args::input() const {
  if (positional_.size() != 1)
    throw UsageError(positional_.empty() ? "missing INPUT" : "expected one INPUT");
  return positional_[0];
}

std::string Args::output(const std::string& what, const std::string& extension) const {
  auto o = value("-o");
  if (!o) o = value("--output");
  if (!o) throw UsageError("missing -o " + what);
  if (!extension.empty()) require_extension("output", *o, extension);
  return *o;
}

void require_extension(const std::string& what, const std::string& path,
                       const std::string& extension) {
  if (path.size() < extension.size() ||
      path.compare(path.size() - extension.size(), extension.size(), extension) != 0)
    throw UsageError(what + " '" + path + "' must end in " + extension);
}

std::string num(double x) {
  return detail::format_number(x);
}

}  // namespace asperity::cli
