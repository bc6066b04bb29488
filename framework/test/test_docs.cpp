// docs/graph-format.md is held to the loader: every key the loader accepts
// is documented, and every example in it parses.
#include <catch2/catch.hpp>

#include <regex>

#include "test_support.hpp"

using namespace tipflow;

namespace {
// The repository root, from this file's own path (framework/test/).
std::string doc() {
  return tipflow::test::read_file(std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "docs/graph-format.md");
}
}  // namespace

TEST_CASE("every graph key the loader accepts is documented") {
  const std::string d = doc();
  REQUIRE_FALSE(d.empty());
  for (const char* section : {"graph", "component", "settings", "process", "connection"}) {
    for (const auto& key : graph_keys(section)) {
      INFO("section " << section << ", key " << key);
      CHECK(d.find("`" + key + "`") != std::string::npos);
    }
  }
}

TEST_CASE("every YAML example in the format doc parses") {
  const std::string d = doc();
  std::regex block("```yaml\n([\\s\\S]*?)```");
  int n = 0;
  for (auto it = std::sregex_iterator(d.begin(), d.end(), block); it != std::sregex_iterator(); ++it) {
    std::string text = (*it)[1];
    // A fragment that shows one section only is completed with a component.
    if (text.find("components:") == std::string::npos) text += "components: {x: {type: y}}\n";
    INFO("example:\n" << text);
    CHECK_NOTHROW(parse_graph(text, "docs/graph-format.md"));
    ++n;
  }
  CHECK(n >= 2);
}
