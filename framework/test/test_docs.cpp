// docs/graph-format.md is held to the loader: every key the loader accepts
// is documented, and every example in it parses.
#include <catch2/catch.hpp>

#include <regex>

#include "../cli/eval_doc.hpp"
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

TEST_CASE("tipflow eval keeps the hand-written sections of the results document it rewrites") {
  const std::string generated = "# Results\n\n| a | b |\n| --- | --- |\n| 1 | 2 |\n\n";
  // No earlier document, or one without sections: the generated part alone.
  CHECK(cli::results_doc(generated, "") == generated);
  CHECK(cli::results_doc(generated, "# Results\n\n| old | table |\n") == generated);
  // The earlier tables go, its sections stay, after the new tables.
  const std::string old = "# Results\n\n| old | table |\n\n## Reading the results\n\n- by hand\n\n## More\n\ntext\n";
  CHECK(cli::written_by_hand(old) == "## Reading the results\n\n- by hand\n\n## More\n\ntext\n");
  const std::string doc = cli::results_doc(generated, old);
  CHECK(doc.find("| old | table |") == std::string::npos);
  CHECK(doc.rfind("# Results\n\n| a | b |", 0) == 0);
  CHECK(doc.find("| 1 | 2 |\n\n## Reading the results\n\n- by hand\n\n## More\n\ntext\n") != std::string::npos);
  // A re-run on its own output changes nothing.
  CHECK(cli::results_doc(generated, doc) == doc);
  // The repository's own document has such sections.
  const std::string repo = tipflow::test::read_file(
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "docs/results.md");
  CHECK(cli::written_by_hand(repo).rfind("## Reading the results", 0) == 0);
}
