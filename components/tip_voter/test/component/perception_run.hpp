#pragma once

// Graph runs and CLI runs for the perception tests.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"

namespace tipflow::perception_test {

inline const Registry& registry() {
  static Registry r = [] {
    Registry reg;
    reg.load_plugins({std::filesystem::path(TIPFLOW_BINARY_DIR) / "lib/tipflow",
                      std::filesystem::path(TIPFLOW_PERCEPTION_PROBES_DIR),
                      std::filesystem::path(TIPFLOW_COMPONENT_PROBES_DIR)});
    return reg;
  }();
  return r;
}

inline RunResult run(const std::string& yaml, const LoadOptions& lo = {}) {
  const ResolvedGraph g = resolve_graph(parse_graph(yaml, "test.yaml", lo), registry());
  RunOptions o;
  o.deterministic = true;
  Executor ex(g, registry(), o);
  return ex.run();
}

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "tipflow_perception_tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::vector<std::vector<double>> read_rows(const std::filesystem::path& file) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    std::vector<double> row;
    for (double v; ss >> v;) row.push_back(v);
    rows.push_back(std::move(row));
  }
  return rows;
}

struct CliResult {
  int exit_code = 0;
  std::string output;  // stdout and stderr
};

// Runs build/bin/tipflow with `args` (already shell-quoted where needed).
inline CliResult tipflow_cli(const std::string& args) {
  const auto log = std::filesystem::temp_directory_path() / "tipflow_perception_tests" / "cli_output.txt";
  std::filesystem::create_directories(log.parent_path());
  const std::string cmd = std::string(TIPFLOW_BINARY_DIR) + "/bin/tipflow " + args + " > " +
                          log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

}  // namespace tipflow::perception_test
