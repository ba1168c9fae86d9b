#pragma once
// Runs the asperity binary (ASPERITY_CLI) for the command-line tests.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace asperity::test_support {

struct CliResult {
  int code = -1;    ///< exit code, or 128 + signal
  std::string out;  ///< stdout and stderr together
};

inline CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string(ASPERITY_CLI) + " " + args + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace asperity::test_support
