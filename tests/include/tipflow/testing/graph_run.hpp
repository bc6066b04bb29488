#pragma once

// Test support shared by the component test suites: run a graph text
// deterministically against a registry, make a fresh temporary directory,
// and read a probe's log of numbers back.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"

namespace tipflow::testing {

inline RunResult run_deterministic(const Registry& registry, const std::string& yaml, const LoadOptions& lo = {},
                                   double duration_s = 0.0) {
  const ResolvedGraph g = resolve_graph(parse_graph(yaml, "test.yaml", lo), registry);
  RunOptions o;
  o.deterministic = true;
  o.duration_s = duration_s;
  Executor ex(g, registry, o);
  return ex.run();
}

// A fresh, empty directory <tmp>/<suite>/<name>.
inline std::filesystem::path fresh_temp_dir(const std::string& suite, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / suite / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Every line of a file as numbers.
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

}  // namespace tipflow::testing
