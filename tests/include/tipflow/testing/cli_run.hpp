#pragma once

// Runs the built `tipflow` binary from a test, as a user would.
#include <sys/wait.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace tipflow::testing {

struct CliResult {
  int exit_code = -1;  // -1 when the process did not exit normally
  std::string output;  // stdout and stderr, interleaved
};

// build/bin/tipflow with `args` (already shell-quoted where needed).
inline CliResult run_tipflow(const std::string& args) {
  const std::string cmd = std::string(TIPFLOW_BINARY_DIR) + "/bin/tipflow " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot start: " + cmd);
  CliResult r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace tipflow::testing
