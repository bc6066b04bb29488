#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tipflow/framework/graph.hpp"

namespace tipflow::test {

// A registry holding the test components (loaded once per process).
inline const Registry& test_registry() {
  static Registry r = [] {
    Registry reg;
    reg.load_plugins({std::filesystem::path(TIPFLOW_TEST_PLUGIN_DIR) / "good"});
    return reg;
  }();
  return r;
}

inline ResolvedGraph resolve_text(const std::string& yaml, LoadOptions opts = {}) {
  return resolve_graph(parse_graph(yaml, "test.yaml", opts), test_registry());
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::filesystem::path temp_path(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "tipflow_framework_tests";
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace tipflow::test
