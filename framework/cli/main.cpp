// tipflow: run, check and inspect component graphs, and the offline tools.
#include <algorithm>
#include <iostream>

#include "commands.hpp"
#include "crash_report.hpp"
#include "tipflow/framework/version.hpp"

namespace tipflow::cli {

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

}  // namespace tipflow::cli

static void usage(std::ostream& os) {
  auto cmds = tipflow::cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  os << "tipflow " << tipflow::kFrameworkVersion
     << " - component dataflow for robot perception and control\n\n"
        "usage: tipflow <command> [options]\n\ncommands:\n";
  for (const auto& c : cmds) {
    std::string n = c.name;
    n.resize(16, ' ');
    os << "  " << n << c.summary << "\n";
  }
  os << "\n'tipflow <command> --help' describes a command's options.\n"
        "Component libraries are searched in $TIPFLOW_PLUGIN_PATH (colon-separated),\n"
        "then lib/tipflow beside this executable, then the install prefix.\n";
}

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "tipflow " << tipflow::kFrameworkVersion << " (ABI " << tipflow::kAbiVersion << ")\n";
    return 0;
  }
  for (const auto& c : tipflow::cli::commands()) {
    if (name != c.name) continue;
    tipflow::cli::install_crash_report("tipflow " + name);
    tipflow::cli::Args args(argv + 1, argv + argc);
    int code = 1;
    try {
      code = c.run(args);
    } catch (const std::exception& e) {
      std::cerr << "tipflow " << name << ": error: " << e.what() << "\n";
    }
    tipflow::cli::end_process_if_crashing();
    return code;
  }
  std::cerr << "tipflow: unknown command '" << name << "'\n\n";
  usage(std::cerr);
  return 2;
}
