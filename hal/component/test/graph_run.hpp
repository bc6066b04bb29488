#pragma once

// Helpers for component tests: run a graph text deterministically against the
// real component libraries (build/lib/tipflow) and the probes, and read the
// probes' logs back.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"
#include "tipflow/testing/graph_run.hpp"

namespace tipflow::component_test {

inline const Registry& registry() {
  static Registry r = [] {
    Registry reg;
    reg.load_plugins({std::filesystem::path(TIPFLOW_BINARY_DIR) / "lib/tipflow",
                      std::filesystem::path(TIPFLOW_COMPONENT_PROBES_DIR)});
    return reg;
  }();
  return r;
}

inline ResolvedGraph resolve(const std::string& yaml) {
  return resolve_graph(parse_graph(yaml, "test.yaml"), registry());
}

inline RunResult run(const std::string& yaml, double duration_s = 0.0) {
  return testing::run_deterministic(registry(), yaml, {}, duration_s);
}

// A fresh, empty directory under the system's temporary directory.
inline std::filesystem::path temp_dir(const std::string& name) {
  return testing::fresh_temp_dir("tipflow_component_tests", name);
}

using testing::read_rows;

inline const ComponentStats* stats(const RunResult& r, const std::string& name) {
  for (const auto& s : r.stats)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace tipflow::component_test
