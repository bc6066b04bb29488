#pragma once

// Graph runs and CLI runs for the perception tests.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"
#include "tipflow/testing/cli_run.hpp"
#include "tipflow/testing/graph_run.hpp"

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
  return testing::run_deterministic(registry(), yaml, lo);
}

inline std::filesystem::path temp_dir(const std::string& name) {
  return testing::fresh_temp_dir("tipflow_perception_tests", name);
}

using testing::read_rows;

using testing::CliResult;
// build/bin/tipflow with `args` (already shell-quoted where needed).
inline CliResult tipflow_cli(const std::string& args) { return testing::run_tipflow(args); }

}  // namespace tipflow::perception_test
