#pragma once

// The `tipflow` subcommands. Each takes its own arguments (argv[0] is the
// subcommand's name) and returns the process exit code.
#include <string>
#include <vector>

namespace tipflow::cli {

using Args = std::vector<std::string>;

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Args& args);
};

const std::vector<Command>& commands();

int cmd_plugins(const Args& args);
int cmd_check(const Args& args);
int cmd_dot(const Args& args);
int cmd_run(const Args& args);

}  // namespace tipflow::cli
