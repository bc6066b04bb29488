// Validation of a parsed graph against the declared component contracts,
// and the resolved graph's YAML and Graphviz forms.
#include <cmath>
#include <set>
#include <sstream>

#include "tipflow/framework/graph.hpp"

namespace tipflow {
namespace {

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

class Resolver {
 public:
  Resolver(GraphDecl decl, const Registry& reg) : reg_(reg) { g_.decl = std::move(decl); }

  ResolvedGraph run() {
    for (const auto& c : g_.decl.components) resolve_component(c);
    for (const auto& e : g_.decl.connections) check_connection(e);
    check_required_inputs();
    if (!diags_.empty()) throw GraphError(diags_);
    return std::move(g_);
  }

 private:
  void fail(SourceMark w, std::string m, std::string h = {}) { diags_.push_back({std::move(w), std::move(m), std::move(h)}); }

  void resolve_component(const ComponentDecl& c) {
    ResolvedComponent rc;
    rc.decl = &c;
    if (c.type.empty()) {
      g_.components.push_back(std::move(rc));
      return;  // already reported by the parser
    }
    rc.type = reg_.find(c.type);
    if (!rc.type) {
      auto close = reg_.closest(c.type);
      std::string hint = close.empty() ? "run 'tipflow plugins' for the available types"
                                       : "did you mean " + quote_all(close) + "?";
      if (!reg_.problems().empty())
        hint += " (" + std::to_string(reg_.problems().size()) +
                " plugin problem(s) while loading; 'tipflow plugins' lists them)";
      fail(c.type_where, "component '" + c.name + "': unknown type '" + c.type + "'", hint);
      g_.components.push_back(std::move(rc));
      return;
    }
    if (!c.process.empty() && !g_.decl.processes.empty() && !g_.decl.processes.count(c.process)) {
      std::vector<std::string> names;
      for (const auto& [n, p] : g_.decl.processes) names.push_back(n);
      fail(c.where, "component '" + c.name + "' is placed in process '" + c.process + "', which 'processes' does not declare",
           "declared processes: " + join_names(names));
    }
    const Spec& spec = rc.type->spec;
    for (const auto& p : spec.params()) rc.params.set(p.name, p.default_value);
    for (const auto& [key, pd] : c.params) {
      const ParamSpec* ps = spec.param_spec(key);
      if (!ps) {
        std::vector<std::string> names;
        std::string best;
        std::size_t best_d = 1000;
        for (const auto& p : spec.params()) {
          names.push_back(p.name);
          if (auto d = edit_distance(key, p.name); d < best_d) { best_d = d; best = p.name; }
        }
        std::string hint = best_d <= std::max<std::size_t>(2, key.size() / 3)
                               ? "did you mean '" + best + "'?"
                               : (names.empty() ? "type '" + c.type + "' has no parameters"
                                                : "its parameters: " + join_names(names));
        fail(pd.where, "component '" + c.name + "' (type " + c.type + ") has no parameter '" + key + "'", hint);
        continue;
      }
      if (auto v = convert(c, *ps, pd)) rc.params.set(key, *v);
    }
    g_.components.push_back(std::move(rc));
  }

  static std::string quote_all(const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? (i + 1 == v.size() ? " or " : ", ") : "") + ("'" + v[i] + "'");
    return s;
  }

  std::optional<ParamValue> convert(const ComponentDecl& c, const ParamSpec& ps, const ParamDecl& pd) {
    const std::string who = "component '" + c.name + "': parameter '" + ps.name + "'";
    const YAML::Node& n = pd.value;
    try {
      switch (ps.type) {
        case ParamType::Bool:
          if (!n.IsScalar()) break;
          return ParamValue(n.as<bool>());
        case ParamType::Int: {
          if (!n.IsScalar()) break;
          const auto v = n.as<std::int64_t>();
          if (!in_range(ps, static_cast<double>(v), pd, who)) return std::nullopt;
          return ParamValue(v);
        }
        case ParamType::Double: {
          if (!n.IsScalar()) break;
          const double v = n.as<double>();
          if (!std::isfinite(v)) break;
          if (!in_range(ps, v, pd, who)) return std::nullopt;
          return ParamValue(v);
        }
        case ParamType::String: {
          if (!n.IsScalar()) break;
          const std::string v = n.Scalar();
          if (!ps.choices.empty() && std::find(ps.choices.begin(), ps.choices.end(), v) == ps.choices.end()) {
            fail(pd.where, who + " is '" + v + "', not one of its choices", "choices: " + join_names(ps.choices));
            return std::nullopt;
          }
          return ParamValue(v);
        }
        case ParamType::DoubleList: {
          if (!n.IsSequence()) break;
          return ParamValue(n.as<std::vector<double>>());
        }
      }
    } catch (const YAML::Exception&) {
    }
    fail(pd.where, who + " expects " + std::string(to_string(ps.type)) + ", got " + describe(n),
         "default: " + format_value(ps.default_value) + (ps.doc.empty() ? "" : " (" + ps.doc + ")"));
    return std::nullopt;
  }

  bool in_range(const ParamSpec& ps, double v, const ParamDecl& pd, const std::string& who) {
    if ((ps.min && v < *ps.min) || (ps.max && v > *ps.max)) {
      std::ostringstream r;
      r << "range: [" << (ps.min ? std::to_string(*ps.min) : "-inf") << ", "
        << (ps.max ? std::to_string(*ps.max) : "inf") << "]";
      fail(pd.where, who + " = " + pd.value.Scalar() + " is out of range", r.str());
      return false;
    }
    return true;
  }

  const ResolvedComponent* comp(const std::string& name) const {
    for (const auto& c : g_.components)
      if (c.decl->name == name) return &c;
    return nullptr;
  }

  const PortSpec* port_of(const ConnectionDecl& e, const Endpoint& ep, bool want_input) {
    const ResolvedComponent* c = comp(ep.component);
    if (!c) {
      std::vector<std::string> names;
      std::string best;
      std::size_t best_d = 1000;
      for (const auto& rc : g_.components) {
        names.push_back(rc.decl->name);
        if (auto d = edit_distance(ep.component, rc.decl->name); d < best_d) { best_d = d; best = rc.decl->name; }
      }
      fail(e.where, "connection " + e.from.str() + " -> " + e.to.str() + ": no component '" + ep.component + "'",
           best_d <= 3 ? "did you mean '" + best + "'?" : "components: " + join_names(names));
      return nullptr;
    }
    if (!c->type) return nullptr;  // unknown type, already reported
    const PortSpec* p = c->type->spec.port(ep.port);
    const char* dir = want_input ? "input" : "output";
    if (!p || p->is_input != want_input) {
      std::vector<std::string> names;
      for (const auto& q : c->type->spec.ports())
        if (q.is_input == want_input) names.push_back(q.name);
      std::string msg = "connection " + e.from.str() + " -> " + e.to.str() + ": component '" + ep.component +
                        "' (type " + c->decl->type + ") has no " + dir + " port '" + ep.port + "'";
      if (p) msg += " ('" + ep.port + "' is an " + (p->is_input ? "input" : "output") + ")";
      fail(e.where, msg, names.empty() ? std::string("it has no ") + dir + " ports" : std::string(dir) + "s: " + join_names(names));
      return nullptr;
    }
    return p;
  }

  void check_connection(const ConnectionDecl& e) {
    const PortSpec* out = port_of(e, e.from, false);
    const PortSpec* in = port_of(e, e.to, true);
    if (!out || !in) return;
    if (out->type != in->type || out->type_version != in->type_version) {
      fail(e.where,
           "port type mismatch: " + e.from.str() + " (" + comp(e.from.component)->decl->type + ") writes " + out->type +
               " v" + std::to_string(out->type_version) + ", but " + e.to.str() + " (" +
               comp(e.to.component)->decl->type + ") reads " + in->type + " v" + std::to_string(in->type_version),
           "connect " + e.to.str() + " to an output of type " + in->type);
      return;
    }
    const std::string key = e.to.str();
    if (auto w = writers_.find(key); w != writers_.end()) {
      fail(e.where, "input " + key + " has two writers: " + w->second.first + " and " + e.from.str(),
           "an input takes one connection; the first is at " + to_string(w->second.second));
      return;
    }
    writers_[key] = {e.from.str(), e.where};
  }

  void check_required_inputs() {
    for (const auto& c : g_.components) {
      if (!c.type) continue;
      for (const auto& p : c.type->spec.ports()) {
        if (!p.is_input || !p.required) continue;
        if (!writers_.count(c.decl->name + "." + p.name))
          fail(c.decl->where, "required input " + c.decl->name + "." + p.name + " (" + p.type + ") is not connected",
               "add a connection 'X.out -> " + c.decl->name + "." + p.name + "'");
      }
    }
  }

  const Registry& reg_;
  ResolvedGraph g_;
  std::vector<Diagnostic> diags_;
  std::map<std::string, std::pair<std::string, SourceMark>> writers_;
};

void emit_value(YAML::Emitter& out, const ParamValue& v) {
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::vector<double>>) {
          out << YAML::Flow << YAML::BeginSeq;
          for (double d : x) out << d;
          out << YAML::EndSeq;
        } else {
          out << x;
        }
      },
      v);
}

}  // namespace

const ResolvedComponent* ResolvedGraph::find(std::string_view name) const {
  for (const auto& c : components)
    if (c.decl->name == name) return &c;
  return nullptr;
}

ResolvedGraph resolve_graph(GraphDecl decl, const Registry& registry) {
  return Resolver(std::move(decl), registry).run();
}

std::string to_yaml(const ResolvedGraph& g) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << g.decl.name;
  if (!g.decl.args.empty()) {
    out << YAML::Key << "args" << YAML::Value << YAML::BeginMap;
    for (const auto& [k, a] : g.decl.args) out << YAML::Key << k << YAML::Value << a.value;
    out << YAML::EndMap;
  }
  out << YAML::Key << "settings" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "on_error" << YAML::Value << (g.decl.on_error == ErrorPolicy::Stop ? "stop" : "restart");
  out << YAML::Key << "max_restarts" << YAML::Value << g.decl.max_restarts;
  out << YAML::Key << "deterministic" << YAML::Value << g.decl.deterministic;
  out << YAML::Key << "duration" << YAML::Value << g.decl.duration_s;
  out << YAML::EndMap;
  out << YAML::Key << "components" << YAML::Value << YAML::BeginMap;
  for (const auto& c : g.components) {
    out << YAML::Key << c.decl->name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "type" << YAML::Value << c.decl->type;
    if (!c.decl->process.empty()) out << YAML::Key << "process" << YAML::Value << c.decl->process;
    out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
    for (const auto& [k, v] : c.params.all()) {
      out << YAML::Key << k << YAML::Value;
      emit_value(out, v);
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "connections" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : g.decl.connections) {
    out << YAML::BeginMap << YAML::Key << (e.from.str() + " -> " + e.to.str()) << YAML::Value << YAML::Flow
        << YAML::BeginMap << YAML::Key << "depth" << YAML::Value << e.depth << YAML::Key << "policy" << YAML::Value
        << (e.policy == QueuePolicy::DropOldest ? "drop_oldest" : "drop_newest") << YAML::Key << "reliability"
        << YAML::Value << (e.reliable ? "reliable" : "best_effort") << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (!g.decl.processes.empty()) {
    out << YAML::Key << "processes" << YAML::Value << YAML::BeginMap;
    for (const auto& [n, p] : g.decl.processes) {
      out << YAML::Key << n << YAML::Value << YAML::Flow << YAML::BeginMap;
      if (!p.host.empty()) out << YAML::Key << "host" << YAML::Value << p.host;
      out << YAML::Key << "restart" << YAML::Value << p.restart << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string to_dot(const ResolvedGraph& g) {
  std::ostringstream os;
  os << "digraph \"" << g.decl.name << "\" {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  std::map<std::string, std::vector<const ResolvedComponent*>> by_process;
  for (const auto& c : g.components) by_process[c.decl->process].push_back(&c);
  int cluster = 0;
  for (const auto& [proc, comps] : by_process) {
    const bool boxed = !proc.empty();
    if (boxed) os << "  subgraph cluster_" << cluster++ << " {\n    label=\"process " << proc << "\";\n";
    for (const auto* c : comps)
      os << (boxed ? "    " : "  ") << '"' << c->decl->name << "\" [label=\"" << c->decl->name << "\\n("
         << c->decl->type << ")\"];\n";
    if (boxed) os << "  }\n";
  }
  for (const auto& e : g.decl.connections) {
    os << "  \"" << e.from.component << "\" -> \"" << e.to.component << "\" [label=\"" << e.from.port << " -> "
       << e.to.port << "\"";
    if (e.depth != 4) os << ", taillabel=\"" << e.depth << "\"";
    os << "];\n";
  }
  os << "}\n";
  return os.str();
}

}  // namespace tipflow
