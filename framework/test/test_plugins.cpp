// Plugin loading: every failure is a clear problem report, never a crash.
#include <catch2/catch.hpp>

#include "test_support.hpp"

using namespace tipflow;
namespace fs = std::filesystem;

namespace {

fs::path dir(const char* name) { return fs::path(TIPFLOW_TEST_PLUGIN_DIR) / name; }

std::string problems_of(const Registry& r) {
  std::string s;
  for (const auto& p : r.problems()) s += p.library + ": " + p.message + "\n";
  return s;
}

}  // namespace

TEST_CASE("the test components load with their declarations") {
  Registry r;
  r.load_plugins({dir("good")});
  INFO(problems_of(r));
  CHECK(r.problems().empty());
  const ComponentType* t = r.find("counter_source");
  REQUIRE(t);
  CHECK(t->spec.timer_param() == "rate_hz");
  CHECK(t->spec.port("out")->type == "tipflow/TipDetection");
  CHECK(t->spec.param_spec("count")->type == ParamType::Int);
  CHECK(t->library.find("libtest_components.so") != std::string::npos);
}

TEST_CASE("a plugin built against another framework ABI is refused") {
  Registry r;
  r.load_plugins({dir("abi")});
  CHECK(r.find("future_component") == nullptr);
  const std::string p = problems_of(r);
  CHECK(p.find("libbad_abi.so") != std::string::npos);
  CHECK(p.find("built against tipflow 9.9.9") != std::string::npos);
  CHECK(p.find("rebuild the plugin") != std::string::npos);
}

TEST_CASE("a plugin with a missing symbol is reported") {
  Registry r;
  r.load_plugins({dir("symbol")});
  CHECK(r.find("needs_symbol") == nullptr);
  const std::string p = problems_of(r);
  CHECK(p.find("libbad_symbol.so: cannot be loaded") != std::string::npos);
  CHECK(p.find("tipflow_test_function_that_does_not_exist") != std::string::npos);
}

TEST_CASE("a plugin whose dependency library is missing is reported") {
  Registry r;
  r.load_plugins({dir("dep")});
  CHECK(r.find("needs_dep") == nullptr);
  const std::string p = problems_of(r);
  CHECK(p.find("libbad_dep.so: cannot be loaded") != std::string::npos);
  CHECK(p.find("libtipflow_test_dep.so") != std::string::npos);
}

TEST_CASE("a missing plugin file is reported") {
  Registry r;
  CHECK_FALSE(r.load_library(dir("good") / "libno_such_plugin.so"));
  CHECK(problems_of(r).find("libno_such_plugin.so: cannot be loaded") != std::string::npos);
}

TEST_CASE("two libraries offering one type name are reported, the first kept") {
  Registry r;
  r.load_plugins({dir("dup")});
  const ComponentType* t = r.find("duplicate_type");
  REQUIRE(t);
  CHECK(t->library.find("libdup_a.so") != std::string::npos);
  const std::string p = problems_of(r);
  CHECK(p.find("libdup_b.so: offers component type 'duplicate_type'") != std::string::npos);
  CHECK(p.find("libdup_a.so already offers") != std::string::npos);
}

TEST_CASE("a shared library that registers nothing is reported") {
  Registry r;
  r.load_plugins({dir("empty")});
  CHECK(problems_of(r).find("registers no component") != std::string::npos);
}

TEST_CASE("the same file name in a later directory is shadowed") {
  Registry r;
  r.load_plugins({dir("good"), dir("good")});
  CHECK(r.problems().empty());
  CHECK(r.libraries().size() == 1);
}

TEST_CASE("an unknown type hint mentions plugin problems") {
  Registry r;
  r.load_plugins({dir("good"), dir("symbol")});
  try {
    resolve_graph(parse_graph("components:\n  x: {type: needs_symbol}\n", "p.yaml"), r);
    FAIL("accepted");
  } catch (const GraphError& e) {
    const std::string m = e.what();
    CHECK(m.find("p.yaml:2") != std::string::npos);
    CHECK(m.find("unknown type 'needs_symbol'") != std::string::npos);
    CHECK(m.find("plugin problem") != std::string::npos);
  }
}

TEST_CASE("edit distance") {
  CHECK(edit_distance("tip_voter", "tip_votr") == 1);
  CHECK(edit_distance("", "abc") == 3);
  CHECK(edit_distance("same", "same") == 0);
}
