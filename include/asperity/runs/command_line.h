#pragma once
/// \file command_line.h
/// \brief The argument reader of the asperity CLI's command runtime (apps/asperity/cli.h):
/// the options a command accepts, as its --help lists them, and the arguments read against
/// them; usage errors are one-line InvalidInput errors.
/// Part of the runs layer, not of the paper's experiments (docs/design.md, "Layers").

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "asperity/core/errors.h"

namespace asperity::cli {

/// Bad usage: "asperity: error: ...", exit code 2 (main.cpp), as for bad input.
struct UsageError : InvalidInput {
  using InvalidInput::InvalidInput;
};

/// One option as --help lists it; a flag has no metavar. "-o, --output" accepts both.
struct Option {
  std::string name, metavar, help;
};
using Options = std::vector<Option>;
inline Options operator+(Options a, const Options& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class Args {
 public:
  /// Accepts exactly `accepted` (a flag takes no value; every other option one value).
  Args(int argc, char** argv, int first, const Options& accepted);
  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  bool given(const std::string& name) const { return flag(name) || values_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  /// Options that no table describes: absent -> fallback; else a number (a comma list) in
  /// [lo, hi]. input(): the one positional INPUT.
  double number(const std::string& name, double fallback, double lo, double hi) const;
  int integer(const std::string& name, int fallback, int lo, int hi) const;
  std::vector<double> numbers(const std::string& name, std::vector<double> fallback, double lo,
                              double hi) const;
  std::string input() const;
  /// -o / --output FILE, which must end in `extension` when it is given.
  std::string output(const std::string& what = "OUT", const std::string& extension = "") const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
};

/// A number as --help prints it ("%g"); a usage error unless `path` ends in `extension`.
std::string num(double x);
void require_extension(const std::string& what, const std::string& path,
                       const std::string& extension);

}  // namespace asperity::cli
