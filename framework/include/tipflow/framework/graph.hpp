#pragma once

// Graph files: parsing (with source positions), command-line overrides,
// argument substitution, and validation against the component registry.
// docs/graph-format.md describes the format; tests hold the two together.
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tipflow/framework/params.hpp"
#include "tipflow/framework/registry.hpp"

namespace tipflow {

struct SourceMark {
  std::string file;  // graph file, or "--set" / "--arg" for command-line input
  int line = 0;      // 1-based; 0 when unknown
  int column = 0;
};
std::string to_string(const SourceMark& m);

struct Diagnostic {
  SourceMark where;
  std::string message;
  std::string hint;
};

// Every problem found in a graph, reported together: a user fixes them in one
// pass instead of one per run.
class GraphError : public std::runtime_error {
 public:
  explicit GraphError(std::vector<Diagnostic> d);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

enum class QueuePolicy { DropOldest, DropNewest };
enum class ErrorPolicy { Stop, Restart };

struct Endpoint {
  std::string component;
  std::string port;
  std::string str() const { return component + "." + port; }
};

struct ConnectionDecl {
  Endpoint from, to;
  int depth = 4;
  QueuePolicy policy = QueuePolicy::DropOldest;
  bool reliable = true;        // DDS QoS, when the edge crosses processes
  double deadline_s = 0.0;     // DDS QoS; 0 = none
  SourceMark where;
};

struct ParamDecl {
  YAML::Node value;
  SourceMark where;
  bool overridden = false;     // came from --set
};

struct ComponentDecl {
  std::string name;
  std::string type;
  std::string process;         // "" = the default process
  std::optional<ErrorPolicy> on_error;
  std::map<std::string, ParamDecl> params;
  SourceMark where, type_where;
};

struct ProcessDecl {
  std::string name;
  std::string host;            // "" = this host
  std::string restart = "never";  // never | on_failure | always
  int max_restarts = 3;
  SourceMark where;
};

struct ArgDecl {
  std::string name;
  std::string default_value;
  std::string doc;
  std::string value;           // default, or as given by --arg
};

struct GraphDecl {
  std::filesystem::path file;
  std::string name;
  std::string description;
  std::map<std::string, ArgDecl> args;
  std::vector<ComponentDecl> components;
  std::vector<ConnectionDecl> connections;
  std::map<std::string, ProcessDecl> processes;
  ErrorPolicy on_error = ErrorPolicy::Stop;
  int max_restarts = 3;
  bool deterministic = false;
  double duration_s = 0.0;     // 0 = until every source ends or a stop
  YAML::Node transport;        // read by the DDS transport
};

struct LoadOptions {
  std::vector<std::string> sets;   // "component.key=value"
  std::vector<std::string> args;   // "name=value"
};

// Parses a graph file and applies --arg and --set; throws GraphError.
GraphDecl load_graph(const std::filesystem::path& file, const LoadOptions& opts = {});
GraphDecl parse_graph(const std::string& text, const std::string& file_label, const LoadOptions& opts = {});

struct ResolvedComponent {
  const ComponentDecl* decl = nullptr;
  const ComponentType* type = nullptr;
  Params params;
};

struct ResolvedGraph {
  GraphDecl decl;
  std::vector<ResolvedComponent> components;  // in file order
  const ResolvedComponent* find(std::string_view name) const;
};

// Checks the graph against the registry's declarations; throws GraphError
// listing every problem. Cycles are allowed.
ResolvedGraph resolve_graph(GraphDecl decl, const Registry& registry);

// The keys the loader accepts in each section of a graph file ("graph",
// "component", "settings", "process", "connection"); docs are tested against it.
const std::vector<std::string>& graph_keys(const std::string& section);

// The resolved graph as YAML (every parameter with its final value) and as
// Graphviz.
std::string to_yaml(const ResolvedGraph& g);
std::string to_dot(const ResolvedGraph& g);

}  // namespace tipflow
