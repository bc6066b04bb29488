#include <arpa/inet.h>

#include <algorithm>
#include <cstdlib>
#include <set>

#include "tipflow/transport/config.hpp"

namespace tipflow::transport {
namespace {

const std::vector<std::string> kKeys = {"domain",        "discovery",           "hosts",
                                        "initial_peers", "server",              "data_sharing",
                                        "read_in_place", "socket_buffer_bytes", "shm_segment_bytes", "peer_timeout"};

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

class Reader {
 public:
  explicit Reader(const GraphDecl& g) : g_(g) {}

  TransportConfig read() {
    const YAML::Node& t = g_.transport;
    if (t && !t.IsNull()) {
      if (!t.IsMap()) fail(t, "'transport' must be a map (keys: " + join(kKeys) + ")");
      else parse(t);
    }
    check_hosts();
    if (const char* env = std::getenv("TIPFLOW_DDS_DOMAIN")) {
      char* end = nullptr;
      const long d = std::strtol(env, &end, 10);
      if (!*env || *end || d < 0 || d > 232)
        diags_.push_back({{"TIPFLOW_DDS_DOMAIN", 0, 0}, "TIPFLOW_DDS_DOMAIN must be a domain id 0..232, not '" + std::string(env) + "'", ""});
      else c_.domain = static_cast<int>(d);
    }
    if (!diags_.empty()) throw GraphError(diags_);
    return c_;
  }

 private:
  void parse(const YAML::Node& t) {
    for (const auto& kv : t) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end())
        fail(kv.first, "unknown key '" + key + "' in 'transport'", "accepted keys: " + join(kKeys));
    }
    c_.domain = integer(t["domain"], "domain", 0, 232, c_.domain);
    if (const auto& d = t["discovery"]) {
      const std::string v = d.IsScalar() ? d.Scalar() : "";
      if (v == "local") c_.discovery = Discovery::Local;
      else if (v == "multicast") c_.discovery = Discovery::Multicast;
      else if (v == "initial_peers") c_.discovery = Discovery::InitialPeers;
      else if (v == "server") c_.discovery = Discovery::Server;
      else fail(d, "'transport.discovery' must be local, multicast, initial_peers or server, not '" + v + "'");
    }
    if (const auto& h = t["hosts"]) {
      if (!h.IsMap()) fail(h, "'transport.hosts' must map each host name to its interface address");
      else
        for (const auto& kv : h) {
          const std::string addr = kv.second.IsScalar() ? kv.second.Scalar() : "";
          if (!is_ipv4(addr)) fail(kv.second, "host '" + kv.first.as<std::string>() + "': '" + addr + "' is not an IPv4 address");
          else c_.host_address[kv.first.as<std::string>()] = addr;
        }
    }
    if (const auto& p = t["initial_peers"]) {
      if (!p.IsSequence()) fail(p, "'transport.initial_peers' must be a list of IPv4 addresses");
      else
        for (const auto& a : p) {
          const std::string addr = a.IsScalar() ? a.Scalar() : "";
          if (!is_ipv4(addr)) fail(a, "initial peer '" + addr + "' is not an IPv4 address");
          else c_.initial_peers.push_back(addr);
        }
    }
    if (const auto& s = t["server"]) parse_server(s);
    c_.data_sharing = boolean(t["data_sharing"], "data_sharing", c_.data_sharing);
    c_.read_in_place = boolean(t["read_in_place"], "read_in_place", c_.read_in_place);
    c_.socket_buffer_bytes = integer(t["socket_buffer_bytes"], "socket_buffer_bytes", 65536, 1 << 30, c_.socket_buffer_bytes);
    c_.shm_segment_bytes = integer(t["shm_segment_bytes"], "shm_segment_bytes", 65536, 1 << 30, c_.shm_segment_bytes);
    if (const auto& pt = t["peer_timeout"]) {
      double v = -1;
      if (!pt.IsScalar() || !YAML::convert<double>::decode(pt, v) || v < 0) fail(pt, "'transport.peer_timeout' must be seconds >= 0 (0: forever)");
      else c_.peer_timeout_s = v;
    }
    if (c_.discovery == Discovery::InitialPeers && c_.initial_peers.empty())
      fail(t, "'transport.discovery: initial_peers' needs 'initial_peers: [address, ...]'");
    if (c_.discovery == Discovery::Server && c_.server_process.empty())
      fail(t, "'transport.discovery: server' needs 'server: {process: NAME, port: N}'");
  }

  void parse_server(const YAML::Node& s) {
    if (!s.IsMap() || !s["process"]) return fail(s, "'transport.server' must be a map {process: NAME, port: N}");
    c_.server_process = s["process"].as<std::string>();
    c_.server_port = integer(s["port"], "server.port", 1024, 65535, c_.server_port);
    const auto procs = graph_processes(g_);
    auto it = std::find_if(procs.begin(), procs.end(), [&](const ProcessDecl& p) { return p.name == c_.server_process; });
    if (it != procs.end()) c_.server_host = it->host;
    else
      fail(s["process"], "'transport.server.process' names '" + c_.server_process + "', which is not a process of the graph");
  }

  // A graph placed on named hosts must say which interface each one uses.
  void check_hosts() {
    if (c_.discovery == Discovery::Local) {
      for (const auto& p : graph_processes(g_))
        if (!p.host.empty() && !c_.host_address.count(p.host))
          diags_.push_back({p.where, "process '" + p.name + "' is placed on host '" + p.host +
                                         "', but 'transport' does not name the hosts' interfaces",
                            "add transport: {discovery: initial_peers, hosts: {" + p.host + ": ADDRESS}, initial_peers: [...]}"});
      return;
    }
    for (const auto& p : graph_processes(g_))
      if (!p.host.empty() && !c_.host_address.count(p.host))
        diags_.push_back({p.where, "process '" + p.name + "' is placed on host '" + p.host + "', which 'transport.hosts' does not list", ""});
  }

  int integer(const YAML::Node& n, const std::string& key, long lo, long hi, int def) {
    if (!n) return def;
    long v = 0;
    if (!n.IsScalar() || !YAML::convert<long>::decode(n, v) || v < lo || v > hi) {
      fail(n, "'transport." + key + "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return def;
    }
    return static_cast<int>(v);
  }

  bool boolean(const YAML::Node& n, const std::string& key, bool def) {
    if (!n) return def;
    bool v = def;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      fail(n, "'transport." + key + "' must be true or false");
      return def;
    }
    return v;
  }

  void fail(const YAML::Node& n, std::string msg, std::string hint = "") {
    const auto m = n.Mark();
    diags_.push_back({{g_.file.string(), m.line + 1, m.column + 1}, std::move(msg), std::move(hint)});
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }

  const GraphDecl& g_;
  TransportConfig c_;
  std::vector<Diagnostic> diags_;
};

}  // namespace

TransportConfig parse_transport(const GraphDecl& g) { return Reader(g).read(); }

const std::vector<std::string>& transport_keys() { return kKeys; }

std::string process_of(const ComponentDecl& c) { return c.process.empty() ? "main" : c.process; }

std::vector<ProcessDecl> graph_processes(const GraphDecl& g) {
  std::vector<ProcessDecl> out;
  std::set<std::string> seen;
  for (const auto& c : g.components) {
    const std::string p = process_of(c);
    if (!seen.insert(p).second) continue;
    auto it = g.processes.find(p);
    if (it != g.processes.end()) out.push_back(it->second);
    else out.push_back(ProcessDecl{p, "", "never", 3, c.where});
  }
  return out;
}

std::string graph_wire_name(const GraphDecl& g) {
  if (!g.name.empty()) return g.name;
  const std::string stem = g.file.stem().string();
  return stem.empty() ? "graph" : stem;
}

}  // namespace tipflow::transport
