// Malformed graphs: each must be refused before anything runs, with a
// message that names the file, the line and the offending key or port.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"

using namespace tipflow;
using tipflow::test::resolve_text;

namespace {

struct Expect {
  int line;                         // 0: a command-line location
  std::vector<std::string> words;   // all must appear in that diagnostic
};

// Returns the diagnostics of a graph that must fail.
std::vector<Diagnostic> errors_of(const std::string& yaml, LoadOptions opts = {}) {
  try {
    resolve_text(yaml, opts);
  } catch (const GraphError& e) {
    return e.diagnostics();
  }
  FAIL("the graph was accepted:\n" << yaml);
  return {};
}

void check(const std::string& yaml, const Expect& want, LoadOptions opts = {}) {
  auto diags = errors_of(yaml, opts);
  bool found = false;
  std::string all;
  for (const auto& d : diags) {
    const std::string text = to_string(d.where) + ": " + d.message + " | " + d.hint;
    all += text + "\n";
    bool ok = d.where.line == want.line;
    for (const auto& w : want.words) ok = ok && text.find(w) != std::string::npos;
    found = found || ok;
  }
  INFO("diagnostics:\n" << all);
  CHECK(found);
  // Every diagnostic from the file names the file.
  for (const auto& d : diags)
    if (d.where.line > 0) CHECK(d.where.file == "test.yaml");
}

const std::string kGood = R"(components:
  src:
    type: counter_source
    params: {count: 3}
  rec:
    type: recorder
    params: {path: /tmp/x}
connections:
  - src.out -> rec.in
)";

}  // namespace

TEST_CASE("the reference graph is valid") {
  auto g = resolve_text(kGood);
  CHECK(g.components.size() == 2);
  CHECK(g.find("src")->params.get<int>("count") == 3);
  CHECK(g.find("src")->params.get<double>("rate_hz") == 100.0);
}

TEST_CASE("malformed YAML names the line") {
  check("components:\n  src: {type: counter_source\n  rec: x\n", {3, {"test.yaml:3", "malformed YAML"}});
}

TEST_CASE("a graph that is not a map") {
  check("- a\n- b\n", {1, {"must be a YAML map"}});
}

TEST_CASE("no components section") {
  check("name: x\nconnections: []\n", {1, {"no 'components'"}});
}

TEST_CASE("empty components") {
  check("components: {}\n", {1, {"'components' must be a non-empty map"}});
}

TEST_CASE("unknown top-level key with a hint") {
  check(kGood + "connection: []\n", {10, {"unknown key 'connection'", "did you mean 'connections'"}});
}

TEST_CASE("unknown component type suggests the closest names") {
  std::string y = kGood;
  y.replace(y.find("counter_source"), 14, "counter_sorce");
  check(y, {3, {"component 'src'", "unknown type 'counter_sorce'", "did you mean 'counter_source'"}});
}

TEST_CASE("component without a type") {
  check("components:\n  src:\n    params: {count: 3}\n", {2, {"component 'src' has no 'type'"}});
}

TEST_CASE("component that is not a map") {
  check("components:\n  src: counter_source\n", {2, {"component 'src' must be a map"}});
}

TEST_CASE("unknown component key") {
  check("components:\n  src:\n    type: counter_source\n    parms: {count: 3}\n",
        {4, {"unknown key 'parms'", "did you mean 'params'"}});
}

TEST_CASE("unknown parameter with a hint") {
  check("components:\n  src:\n    type: counter_source\n    params:\n      cout: 3\n",
        {5, {"has no parameter 'cout'", "did you mean 'count'"}});
}

TEST_CASE("parameter of the wrong type") {
  check("components:\n  src:\n    type: counter_source\n    params:\n      count: many\n",
        {5, {"parameter 'count'", "expects int", "'many'"}});
}

TEST_CASE("parameter out of range") {
  check("components:\n  src:\n    type: counter_source\n    params:\n      count: -1\n",
        {5, {"parameter 'count'", "out of range"}});
}

TEST_CASE("a list where a number is expected") {
  check("components:\n  src:\n    type: counter_source\n    params:\n      rate_hz: [1, 2]\n",
        {5, {"parameter 'rate_hz'", "expects double", "a list"}});
}

TEST_CASE("unknown output port") {
  std::string y = kGood;
  y.replace(y.find("src.out ->"), 10, "src.output ->");
  check(y, {9, {"src.output", "no output port 'output'", "outputs: out"}});
}

TEST_CASE("an input used as a source of a connection") {
  check(kGood + "  - rec.in -> src.out\n",
        {10, {"no output port 'in'", "'in' is an input"}});
}

TEST_CASE("unknown component in a connection") {
  std::string y = kGood;
  y.replace(y.find("src.out ->"), 10, "srcc.out ->");
  check(y, {9, {"no component 'srcc'", "did you mean 'src'"}});
}

TEST_CASE("port type mismatch names both components, ports and types") {
  check(R"(components:
  poses: {type: pose_source}
  rec: {type: recorder, params: {path: /tmp/x}}
connections:
  - poses.out -> rec.in
)",
        {5, {"type mismatch", "poses.out", "pose_source", "tipflow/HandPose", "rec.in", "recorder", "tipflow/TipDetection"}});
}

TEST_CASE("required input left unconnected") {
  check("components:\n  src: {type: counter_source}\n  rec: {type: recorder}\n",
        {3, {"required input rec.in", "not connected"}});
}

TEST_CASE("two writers on one input") {
  check(R"(components:
  a: {type: counter_source}
  b: {type: counter_source}
  rec: {type: recorder}
connections:
  - a.out -> rec.in
  - b.out -> rec.in
)",
        {7, {"rec.in has two writers", "a.out", "b.out", "test.yaml:6"}});
}

TEST_CASE("duplicate component names") {
  check("components:\n  src: {type: counter_source}\n  src: {type: counter_source}\n",
        {3, {"duplicate component name 'src'", "test.yaml:2"}});
}

TEST_CASE("a connection that is not 'a.b -> c.d'") {
  std::string y = kGood;
  y.replace(y.find("->"), 2, "=>");
  check(y, {9, {"connection 'src.out => rec.in' must look like"}});
}

TEST_CASE("queue depth out of range") {
  std::string y = kGood;
  y.replace(y.find("  - src.out -> rec.in"), 21, "  - src.out -> rec.in: {depth: 0}");
  check(y, {9, {"'depth' must be between 1"}});
}

TEST_CASE("unknown queue policy") {
  std::string y = kGood;
  y.replace(y.find("  - src.out -> rec.in"), 21, "  - src.out -> rec.in: {policy: drop_all}");
  check(y, {9, {"'policy' must be drop_oldest or drop_newest", "drop_all"}});
}

TEST_CASE("unknown connection option") {
  std::string y = kGood;
  y.replace(y.find("  - src.out -> rec.in"), 21, "  - src.out -> rec.in: {deepth: 3}");
  check(y, {9, {"unknown key 'deepth'", "did you mean 'depth'"}});
}

TEST_CASE("undeclared graph argument in a parameter") {
  check("components:\n  rec:\n    type: recorder\n    params: {path: \"out/${tool}.txt\"}\n  src: {type: counter_source}\n"
        "connections: [src.out -> rec.in]\n",
        {4, {"unknown argument '${tool}'"}});
}

TEST_CASE("a --arg naming an argument the graph lacks") {
  LoadOptions o;
  o.args = {"tol=cup"};
  check("args: {tool: bottle}\n" + kGood, {0, {"--arg tol=cup", "no argument 'tol'", "did you mean 'tool'"}}, o);
}

TEST_CASE("a --set naming an unknown component") {
  LoadOptions o;
  o.sets = {"tip.type=edge_max_detector"};
  check(kGood, {0, {"--set tip.type=edge_max_detector", "no component 'tip'"}}, o);
}

TEST_CASE("a --set giving a parameter a bad value") {
  LoadOptions o;
  o.sets = {"src.count=abc"};
  check(kGood, {0, {"--set src.count=abc", "parameter 'count'", "expects int"}}, o);
}

TEST_CASE("a --set without KEY=VALUE") {
  LoadOptions o;
  o.sets = {"src.count"};
  check(kGood, {0, {"--set src.count", "COMPONENT.KEY=VALUE"}}, o);
}

TEST_CASE("bad error policy") {
  check("settings: {on_error: ignore}\n" + kGood, {1, {"'on_error' must be 'stop' or 'restart'", "ignore"}});
}

TEST_CASE("component placed in an undeclared process") {
  check("processes: {perception: {}}\ncomponents:\n  src: {type: counter_source, process: percepton}\n",
        {3, {"process 'percepton'", "does not declare", "perception"}});
}

TEST_CASE("component name that is not an identifier") {
  check("components:\n  my-src: {type: counter_source}\n", {2, {"'my-src' must be an identifier"}});
}

TEST_CASE("several problems are reported together") {
  auto d = errors_of("components:\n  a: {type: nope}\n  b: {type: recorder, params: {pth: x}}\n");
  CHECK(d.size() >= 3);  // unknown type, unknown parameter, unconnected input
}

TEST_CASE("graph arguments and overrides resolve") {
  LoadOptions o;
  o.args = {"n=7"};
  o.sets = {"rec.stop_after=2", "src.rate_hz=30"};
  auto g = resolve_text(R"(args:
  n: {default: 3, doc: how many}
components:
  src: {type: counter_source, params: {count: "${n}"}}
  rec: {type: recorder, params: {path: /tmp/x}}
connections: [src.out -> rec.in]
)", o);
  CHECK(g.find("src")->params.get<int>("count") == 7);
  CHECK(g.find("src")->params.get<double>("rate_hz") == 30.0);
  CHECK(g.find("rec")->params.get<int>("stop_after") == 2);
}

TEST_CASE("${graph_dir} is the graph file directory, and a declared arg of that name wins") {
  const auto dir = std::filesystem::temp_directory_path() / "tipflow_graph_dir_test" / "graphs";
  std::filesystem::create_directories(dir);
  const auto file = dir / "g.yaml";
  std::ofstream(file) << R"(components:
  src: {type: counter_source}
  rec: {type: recorder, params: {path: "${graph_dir}/../out/x.csv"}}
connections: [src.out -> rec.in]
)";
  auto g = resolve_graph(load_graph(file), tipflow::test::test_registry());
  CHECK(g.find("rec")->params.template get<std::string>("path") == (dir / "../out/x.csv").string());
  auto h = resolve_text(R"(args:
  graph_dir: /elsewhere
components:
  src: {type: counter_source}
  rec: {type: recorder, params: {path: "${graph_dir}/x"}}
connections: [src.out -> rec.in]
)");
  CHECK(h.find("rec")->params.template get<std::string>("path") == "/elsewhere/x");
}

TEST_CASE("a --set can swap a component type") {
  LoadOptions o;
  o.sets = {"mid.type=thrower"};
  auto g = resolve_text(R"(components:
  src: {type: counter_source}
  mid: {type: relay}
  rec: {type: recorder}
connections: [src.out -> mid.in, mid.out -> rec.in]
)", o);
  CHECK(g.find("mid")->decl->type == "thrower");
  CHECK(g.find("mid")->params.get<int>("fail_at") == 3);
}

TEST_CASE("the resolved graph prints as YAML that parses again") {
  auto g = resolve_text(kGood);
  const std::string y = to_yaml(g);
  auto again = resolve_text(y);
  CHECK(again.find("src")->params.get<int>("count") == 3);
  CHECK(to_dot(g).find("\"src\" -> \"rec\"") != std::string::npos);
}
