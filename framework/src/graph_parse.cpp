// Reading a graph file into a GraphDecl: syntax, source positions, --arg and
// --set. Checking it against the component declarations is graph_resolve.cpp.
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "tipflow/framework/graph.hpp"

namespace tipflow {
namespace {

const std::vector<std::string> kTopKeys = {"tipflow", "name", "description", "args", "settings",
                                           "components", "connections", "processes", "transport"};
const std::vector<std::string> kComponentKeys = {"type", "params", "process", "on_error", "doc"};
const std::vector<std::string> kSettingsKeys = {"on_error", "max_restarts", "deterministic", "duration"};
const std::vector<std::string> kProcessKeys = {"host", "restart", "max_restarts"};
const std::vector<std::string> kConnectionKeys = {"depth", "policy", "reliability", "deadline"};

std::string closest_of(const std::string& key, const std::vector<std::string>& options) {
  std::string best;
  std::size_t best_d = 1000;
  for (const auto& o : options) {
    std::size_t d = edit_distance(key, o);
    if (d < best_d) { best_d = d; best = o; }
  }
  return best_d <= std::max<std::size_t>(2, key.size() / 3) ? best : std::string();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

// The one built-in argument: the directory holding the graph file.
constexpr const char* kGraphDir = "graph_dir";

class Parser {
 public:
  Parser(std::string file, const LoadOptions& opts) : file_(std::move(file)), opts_(opts) {}

  GraphDecl parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      fail({file_, e.mark.line + 1, e.mark.column + 1}, "malformed YAML: " + e.msg,
           "check indentation, colons and brackets on this line");
      throw GraphError(diags_);
    }
    g_.file = file_;
    if (!root.IsMap()) {
      fail(at(root), "a graph file must be a YAML map with at least 'components'",
           "start from one of the files in graphs/");
      throw GraphError(diags_);
    }
    check_keys(root, kTopKeys, "graph");
    parse_args(root["args"]);
    apply_arg_overrides();
    g_.name = scalar_or(root["name"], std::filesystem::path(file_).stem().string());
    g_.description = scalar_or(root["description"], "");
    parse_settings(root["settings"]);
    parse_processes(root["processes"]);
    parse_components(root["components"], root);
    parse_connections(root["connections"]);
    if (root["transport"]) g_.transport = root["transport"];
    apply_sets();
    if (!diags_.empty()) throw GraphError(diags_);
    return std::move(g_);
  }

 private:
  SourceMark at(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.line < 0) return {file_, 0, 0};
    return {file_, m.line + 1, m.column + 1};
  }
  void fail(SourceMark where, std::string msg, std::string hint = {}) {
    diags_.push_back({std::move(where), std::move(msg), std::move(hint)});
  }

  void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed, const std::string& what) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string hint = closest_of(key, allowed);
      fail(at(it->first), "unknown key '" + key + "' in " + what,
           hint.empty() ? "allowed keys: " + join(allowed) : "did you mean '" + hint + "'?");
    }
  }

  std::string scalar_or(const YAML::Node& n, std::string def) {
    if (!n) return def;
    if (!n.IsScalar()) {
      fail(at(n), "expected a single value here");
      return def;
    }
    return n.as<std::string>();
  }

  template <class T>
  bool read_number(const YAML::Node& n, const std::string& key, T& out) {
    try {
      out = n.as<T>();
      return true;
    } catch (const YAML::Exception&) {
      fail(at(n), "'" + key + "' must be a number, got '" + (n.IsScalar() ? n.Scalar() : std::string("a non-scalar")) + "'");
      return false;
    }
  }

  void parse_args(const YAML::Node& args) {
    if (!args) return;
    if (!args.IsMap()) return fail(at(args), "'args' must be a map of name: default");
    for (auto it = args.begin(); it != args.end(); ++it) {
      ArgDecl a;
      a.name = it->first.as<std::string>();
      const YAML::Node& v = it->second;
      if (v.IsMap()) {
        a.default_value = scalar_or(v["default"], "");
        a.doc = scalar_or(v["doc"], "");
      } else if (v.IsScalar()) {
        a.default_value = v.as<std::string>();
      } else if (!v.IsNull()) {
        fail(at(v), "argument '" + a.name + "' must have a scalar default or {default, doc}");
      }
      a.value = a.default_value;
      g_.args[a.name] = a;
    }
  }

  void apply_arg_overrides() {
    for (const auto& s : opts_.args) {
      const SourceMark where{"--arg " + s, 0, 0};
      auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0) {
        fail(where, "expected --arg NAME=VALUE");
        continue;
      }
      const std::string name = s.substr(0, eq);
      auto it = g_.args.find(name);
      if (it == g_.args.end()) {
        std::vector<std::string> known;
        for (const auto& [k, v] : g_.args) known.push_back(k);
        std::string hint = closest_of(name, known);
        fail(where, "the graph has no argument '" + name + "'",
             hint.empty() ? (known.empty() ? "this graph declares no args" : "its args: " + join(known))
                          : "did you mean '" + hint + "'?");
        continue;
      }
      it->second.value = s.substr(eq + 1);
    }
  }

  // Replaces ${name} by the argument's value; unknown names are errors.
  std::string substitute(const std::string& text, const SourceMark& where) {
    static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)\})");
    std::string out;
    auto begin = std::sregex_iterator(text.begin(), text.end(), var);
    std::size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
      out += text.substr(last, it->position() - last);
      const std::string name = (*it)[1];
      auto a = g_.args.find(name);
      if (a == g_.args.end() && name == kGraphDir) {
        // Built in: files that travel with a graph (robot models, calibrations)
        // are named relative to it, wherever tipflow is started from.
        out += std::filesystem::absolute(std::filesystem::path(file_)).parent_path().lexically_normal().string();
      } else if (a == g_.args.end()) {
        fail(where, "unknown argument '${" + name + "}'", "declare it under 'args:' with a default");
      } else {
        out += a->second.value;
      }
      last = it->position() + it->length();
    }
    out += text.substr(last);
    return out;
  }

  YAML::Node substitute_node(const YAML::Node& n) {
    if (n.IsScalar()) {
      if (n.Scalar().find("${") == std::string::npos) return n;
      return YAML::Node(substitute(n.Scalar(), at(n)));
    }
    if (n.IsSequence()) {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& e : n) out.push_back(substitute_node(e));
      return out;
    }
    return n;
  }

  void parse_settings(const YAML::Node& s) {
    if (!s) return;
    if (!s.IsMap()) return fail(at(s), "'settings' must be a map");
    check_keys(s, kSettingsKeys, "settings");
    if (s["on_error"]) parse_policy(s["on_error"], g_.on_error);
    if (s["max_restarts"]) read_number(s["max_restarts"], "max_restarts", g_.max_restarts);
    if (s["deterministic"]) {
      try {
        g_.deterministic = s["deterministic"].as<bool>();
      } catch (const YAML::Exception&) {
        fail(at(s["deterministic"]), "'deterministic' must be true or false");
      }
    }
    if (s["duration"] && read_number(s["duration"], "duration", g_.duration_s) && g_.duration_s < 0)
      fail(at(s["duration"]), "'duration' must be >= 0 seconds (0 = until done)");
  }

  void parse_policy(const YAML::Node& n, ErrorPolicy& out) {
    const std::string v = n.IsScalar() ? n.Scalar() : "";
    if (v == "stop") out = ErrorPolicy::Stop;
    else if (v == "restart") out = ErrorPolicy::Restart;
    else fail(at(n), "'on_error' must be 'stop' or 'restart', got '" + v + "'");
  }

  void parse_processes(const YAML::Node& ps) {
    if (!ps) return;
    if (!ps.IsMap()) return fail(at(ps), "'processes' must be a map of process name to settings");
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      ProcessDecl p;
      p.name = it->first.as<std::string>();
      p.where = at(it->first);
      const YAML::Node& v = it->second;
      if (v.IsMap()) {
        check_keys(v, kProcessKeys, "process '" + p.name + "'");
        p.host = scalar_or(v["host"], "");
        p.restart = scalar_or(v["restart"], "never");
        if (p.restart != "never" && p.restart != "on_failure" && p.restart != "always")
          fail(at(v["restart"]), "process '" + p.name + "': 'restart' must be never, on_failure or always");
        if (v["max_restarts"]) read_number(v["max_restarts"], "max_restarts", p.max_restarts);
      } else if (!v.IsNull()) {
        fail(at(v), "process '" + p.name + "' must be a map (host, restart, max_restarts) or empty");
      }
      g_.processes[p.name] = p;
    }
  }

  void parse_components(const YAML::Node& cs, const YAML::Node& root) {
    if (!cs) return fail(at(root), "the graph has no 'components' section", "add 'components:' with at least one component");
    if (!cs.IsMap() || cs.size() == 0)
      return fail(at(cs), "'components' must be a non-empty map of name: {type, params}");
    std::map<std::string, SourceMark> seen;
    for (auto it = cs.begin(); it != cs.end(); ++it) {
      ComponentDecl c;
      c.name = it->first.as<std::string>();
      c.where = at(it->first);
      static const std::regex ident("[A-Za-z_][A-Za-z0-9_]*");
      if (!std::regex_match(c.name, ident))
        fail(c.where, "component name '" + c.name + "' must be an identifier (letters, digits, _)");
      if (auto s = seen.find(c.name); s != seen.end()) {
        fail(c.where, "duplicate component name '" + c.name + "'", "first defined at " + to_string(s->second));
        continue;
      }
      seen[c.name] = c.where;
      const YAML::Node& v = it->second;
      if (!v.IsMap()) {
        fail(at(v), "component '" + c.name + "' must be a map with 'type' (and 'params')");
        continue;
      }
      check_keys(v, kComponentKeys, "component '" + c.name + "'");
      if (!v["type"]) {
        fail(c.where, "component '" + c.name + "' has no 'type'", "run 'tipflow plugins' for the available types");
      } else {
        c.type = substitute(scalar_or(v["type"], ""), at(v["type"]));
        c.type_where = at(v["type"]);
      }
      if (v["process"]) c.process = substitute(scalar_or(v["process"], ""), at(v["process"]));
      if (v["on_error"]) {
        ErrorPolicy p = ErrorPolicy::Stop;
        parse_policy(v["on_error"], p);
        c.on_error = p;
      }
      if (const YAML::Node& ps = v["params"]) {
        if (!ps.IsMap() && !ps.IsNull()) {
          fail(at(ps), "'params' of component '" + c.name + "' must be a map of name: value");
        } else if (ps.IsMap()) {
          for (auto p = ps.begin(); p != ps.end(); ++p) {
            const std::string key = p->first.as<std::string>();
            if (c.params.count(key)) fail(at(p->first), "parameter '" + key + "' given twice in component '" + c.name + "'");
            c.params[key] = ParamDecl{substitute_node(p->second), at(p->second), false};
          }
        }
      }
      g_.components.push_back(std::move(c));
    }
  }

  bool parse_endpoint(const std::string& s, Endpoint& e) {
    static const std::regex ep(R"(\s*([A-Za-z_][A-Za-z0-9_]*)\.([A-Za-z_][A-Za-z0-9_]*)\s*)");
    std::smatch m;
    if (!std::regex_match(s, m, ep)) return false;
    e.component = m[1];
    e.port = m[2];
    return true;
  }

  void parse_connections(const YAML::Node& cs) {
    if (!cs) return;
    if (!cs.IsSequence()) return fail(at(cs), "'connections' must be a list of 'a.out -> b.in' entries");
    for (const auto& entry : cs) {
      ConnectionDecl c;
      c.where = at(entry);
      std::string text;
      YAML::Node options;
      if (entry.IsScalar()) {
        text = entry.Scalar();
      } else if (entry.IsMap() && entry.size() == 1) {
        text = entry.begin()->first.as<std::string>();
        options = entry.begin()->second;
      } else {
        fail(c.where, "a connection is 'a.out -> b.in' or 'a.out -> b.in: {depth, policy, reliability, deadline}'");
        continue;
      }
      auto arrow = text.find("->");
      if (arrow == std::string::npos || !parse_endpoint(text.substr(0, arrow), c.from) ||
          !parse_endpoint(text.substr(arrow + 2), c.to)) {
        fail(c.where, "connection '" + text + "' must look like 'component.port -> component.port'");
        continue;
      }
      if (options) parse_connection_options(options, c);
      g_.connections.push_back(std::move(c));
    }
  }

  void parse_connection_options(const YAML::Node& o, ConnectionDecl& c) {
    if (o.IsNull()) return;
    if (!o.IsMap()) return fail(at(o), "connection options must be a map {depth, policy, reliability, deadline}");
    check_keys(o, kConnectionKeys, "connection '" + c.from.str() + " -> " + c.to.str() + "'");
    if (o["depth"] && read_number(o["depth"], "depth", c.depth) && (c.depth < 1 || c.depth > 100000))
      fail(at(o["depth"]), "'depth' must be between 1 and 100000, got " + std::to_string(c.depth));
    if (const auto p = o["policy"]) {
      const std::string v = scalar_or(p, "");
      if (v == "drop_oldest") c.policy = QueuePolicy::DropOldest;
      else if (v == "drop_newest") c.policy = QueuePolicy::DropNewest;
      else fail(at(p), "'policy' must be drop_oldest or drop_newest, got '" + v + "'");
    }
    if (const auto r = o["reliability"]) {
      const std::string v = scalar_or(r, "");
      if (v == "reliable") c.reliable = true;
      else if (v == "best_effort") c.reliable = false;
      else fail(at(r), "'reliability' must be reliable or best_effort, got '" + v + "'");
    }
    if (o["deadline"] && read_number(o["deadline"], "deadline", c.deadline_s) && c.deadline_s < 0)
      fail(at(o["deadline"]), "'deadline' must be >= 0 seconds");
  }

  void apply_sets() {
    for (const auto& s : opts_.sets) {
      const SourceMark where{"--set " + s, 0, 0};
      auto eq = s.find('=');
      auto dot = s.find('.');
      if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
        fail(where, "expected --set COMPONENT.KEY=VALUE (KEY: type, process or a parameter)");
        continue;
      }
      const std::string comp = s.substr(0, dot), key = s.substr(dot + 1, eq - dot - 1), value = s.substr(eq + 1);
      auto c = std::find_if(g_.components.begin(), g_.components.end(),
                            [&](const ComponentDecl& d) { return d.name == comp; });
      if (c == g_.components.end()) {
        std::vector<std::string> names;
        for (const auto& d : g_.components) names.push_back(d.name);
        std::string hint = closest_of(comp, names);
        fail(where, "the graph has no component '" + comp + "'",
             hint.empty() ? "its components: " + join(names) : "did you mean '" + hint + "'?");
        continue;
      }
      if (key == "type") {
        c->type = value;
        c->type_where = where;
      } else if (key == "process") {
        c->process = value;
      } else {
        YAML::Node v;
        try {
          v = YAML::Load(value);
        } catch (const YAML::Exception&) {
          v = YAML::Node(value);
        }
        if (!v || v.IsNull()) v = YAML::Node(value);
        c->params[key] = ParamDecl{v, where, true};
      }
    }
  }

  std::string file_;
  const LoadOptions& opts_;
  GraphDecl g_;
  std::vector<Diagnostic> diags_;
};

}  // namespace

const std::vector<std::string>& graph_keys(const std::string& section) {
  static const std::vector<std::string> none;
  if (section == "graph") return kTopKeys;
  if (section == "component") return kComponentKeys;
  if (section == "settings") return kSettingsKeys;
  if (section == "process") return kProcessKeys;
  if (section == "connection") return kConnectionKeys;
  return none;
}

std::string to_string(const SourceMark& m) {
  if (m.line <= 0) return m.file;
  return m.file + ":" + std::to_string(m.line) + ":" + std::to_string(m.column);
}

static std::string format_diagnostics(const std::vector<Diagnostic>& d) {
  std::ostringstream os;
  for (std::size_t i = 0; i < d.size(); ++i) {
    os << (i ? "\n" : "") << to_string(d[i].where) << ": error: " << d[i].message;
    if (!d[i].hint.empty()) os << "\n  hint: " << d[i].hint;
  }
  return os.str();
}

GraphError::GraphError(std::vector<Diagnostic> d)
    : std::runtime_error(format_diagnostics(d)), diagnostics_(std::move(d)) {}

GraphDecl parse_graph(const std::string& text, const std::string& file_label, const LoadOptions& opts) {
  return Parser(file_label, opts).parse(text);
}

GraphDecl load_graph(const std::filesystem::path& file, const LoadOptions& opts) {
  std::ifstream in(file);
  if (!in) {
    Diagnostic d;
    d.where.file = file.string();
    d.message = "cannot open the graph file";
    d.hint = "check the path";
    throw GraphError({d});
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_graph(ss.str(), file.string(), opts);
}

}  // namespace tipflow
