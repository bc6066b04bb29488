#pragma once

// The `tipflow` subcommands. Each lives in its own cmd_*.cpp and registers
// itself with TIPFLOW_CLI_COMMAND; it takes its own arguments (args[0] is the
// subcommand's name) and returns the process exit code.
#include <string>
#include <vector>

namespace tipflow::cli {

using Args = std::vector<std::string>;

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Args& args);
  int order;  // position in `tipflow --help`
};

std::vector<Command>& commands();

struct CommandRegistrar {
  explicit CommandRegistrar(Command c) { commands().push_back(c); }
};

}  // namespace tipflow::cli

#define TIPFLOW_CLI_COMMAND(name, summary, fn, order) \
  static const ::tipflow::cli::CommandRegistrar tipflow_cli_command_##fn{{name, summary, fn, order}};
