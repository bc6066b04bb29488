// The graph commands: plugins, check, dot, run.
#include <iomanip>
#include <optional>
#include <string>

#include "options.hpp"
#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"

namespace tipflow::cli {

void add_graph_options(po::options_description& desc) {
  desc.add_options()("help,h", "show this help")("graph", po::value<std::string>()->required(), "graph file (YAML)")(
      "set", po::value<std::vector<std::string>>()->composing(),
      "override COMPONENT.KEY=VALUE; KEY is type, process or a parameter (repeatable)")(
      "arg", po::value<std::vector<std::string>>()->composing(), "graph argument NAME=VALUE (repeatable)");
  add_plugin_options(desc);
}

LoadOptions load_options(const po::variables_map& vm) {
  LoadOptions o;
  if (vm.count("set")) o.sets = vm["set"].as<std::vector<std::string>>();
  if (vm.count("arg")) o.args = vm["arg"].as<std::vector<std::string>>();
  return o;
}

// Loads and validates; prints the diagnostics and returns nullopt on error.
std::optional<ResolvedGraph> load_checked(const po::variables_map& vm) {
  Registry& reg = load_registry(vm);
  try {
    return resolve_graph(load_graph(vm["graph"].as<std::string>(), load_options(vm)), reg);
  } catch (const GraphError& e) {
    std::cerr << e.what() << "\n";
    std::cerr << e.diagnostics().size() << " error(s); nothing was run\n";
    return std::nullopt;
  }
}

namespace {

void print_port(const PortSpec& p) {
  std::cout << "    " << (p.is_input ? "in  " : "out ") << std::left << std::setw(14) << p.name << std::setw(28)
            << (p.type + " v" + std::to_string(p.type_version)) << p.doc;
  std::vector<std::string> flags;
  if (p.is_input && !p.required) flags.push_back("optional");
  if (p.is_input && !p.trigger) flags.push_back("latched");
  if (!p.sync_group.empty()) flags.push_back("paired by stamp in '" + p.sync_group + "'");
  if (!flags.empty()) {
    std::cout << " [";
    for (std::size_t i = 0; i < flags.size(); ++i) std::cout << (i ? ", " : "") << flags[i];
    std::cout << "]";
  }
  std::cout << "\n";
}

void print_param(const ParamSpec& p) {
  std::cout << "    " << std::left << std::setw(18) << p.name << std::setw(16) << to_string(p.type)
            << "default " << format_value(p.default_value);
  if (p.min || p.max)
    std::cout << ", range [" << (p.min ? format_value(*p.min) : "-inf") << ", " << (p.max ? format_value(*p.max) : "inf")
              << "]";
  if (!p.choices.empty()) {
    std::cout << ", one of {";
    for (std::size_t i = 0; i < p.choices.size(); ++i) std::cout << (i ? ", " : "") << p.choices[i];
    std::cout << "}";
  }
  std::cout << "\n      " << p.doc << "\n";
}

}  // namespace

static int cmd_plugins(const Args& args) {
  po::options_description desc("tipflow plugins options");
  desc.add_options()("help,h", "show this help")("type", po::value<std::string>(), "show only this component type");
  add_plugin_options(desc);
  po::positional_options_description pos;
  pos.add("type", 1);
  po::variables_map vm;
  if (!parse(args, desc, pos, vm, "tipflow plugins [TYPE] [--plugin-path DIR]...")) return 0;
  Registry& reg = load_registry(vm);
  const std::string only = vm.count("type") ? vm["type"].as<std::string>() : "";
  if (!only.empty() && !reg.find(only)) {
    std::cerr << "tipflow plugins: no component type '" << only << "'";
    auto close = reg.closest(only);
    if (!close.empty()) std::cerr << " (did you mean '" << close.front() << "'?)";
    std::cerr << "\n";
    return 1;
  }
  for (const auto* t : reg.types()) {
    if (!only.empty() && t->name != only) continue;
    std::cout << t->name << "  (" << t->library << ")\n  " << t->spec.description() << "\n";
    if (!t->spec.timer_param().empty()) std::cout << "  runs on a timer at parameter '" << t->spec.timer_param() << "' Hz\n";
    std::cout << "  ports:\n";
    for (const auto& p : t->spec.ports()) print_port(p);
    if (!t->spec.params().empty()) std::cout << "  parameters:\n";
    for (const auto& p : t->spec.params()) print_param(p);
    std::cout << "\n";
  }
  if (only.empty() && reg.types().empty()) std::cout << "no component types found\n";
  for (const auto& p : reg.problems()) std::cerr << "problem: " << p.library << ": " << p.message << "\n";
  return reg.problems().empty() ? 0 : 1;
}

// check and dot: parse the graph options, then load and resolve the graph.
// Nullopt with nothing more to do: --help was shown, or the errors printed.
static std::optional<ResolvedGraph> graph_from_args(const Args& args, const char* name, const char* usage,
                                                    int& exit_code) {
  po::options_description desc(std::string("tipflow ") + name + " options");
  add_graph_options(desc);
  po::positional_options_description pos;
  pos.add("graph", 1);
  po::variables_map vm;
  exit_code = 0;
  if (!parse(args, desc, pos, vm, usage)) return std::nullopt;
  auto g = load_checked(vm);
  if (!g) exit_code = 1;
  return g;
}

static int cmd_check(const Args& args) {
  int code = 0;
  const auto g = graph_from_args(args, "check", "tipflow check GRAPH.yaml [--set C.K=V]... [--arg N=V]...", code);
  if (!g) return code;
  std::cout << to_yaml(*g);
  std::cerr << g->decl.file.string() << ": ok (" << g->components.size() << " components, "
            << g->decl.connections.size() << " connections)\n";
  return 0;
}

static int cmd_dot(const Args& args) {
  int code = 0;
  const auto g = graph_from_args(args, "dot", "tipflow dot GRAPH.yaml [--set C.K=V]... | dot -Tpng > graph.png", code);
  if (!g) return code;
  std::cout << to_dot(*g);
  return 0;
}

TIPFLOW_CLI_COMMAND("check", "validate a graph file and print it resolved", cmd_check, 20)
TIPFLOW_CLI_COMMAND("dot", "print a graph file as Graphviz", cmd_dot, 30)
TIPFLOW_CLI_COMMAND("plugins", "list every component type with its ports and parameters", cmd_plugins, 40)

}  // namespace tipflow::cli
