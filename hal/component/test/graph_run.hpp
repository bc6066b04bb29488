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
  const ResolvedGraph g = resolve(yaml);
  RunOptions o;
  o.deterministic = true;
  o.duration_s = duration_s;
  Executor ex(g, registry(), o);
  return ex.run();
}

// A fresh, empty directory under the system's temporary directory.
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "tipflow_component_tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Every line of a probe's log as numbers.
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

inline const ComponentStats* stats(const RunResult& r, const std::string& name) {
  for (const auto& s : r.stats)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace tipflow::component_test
