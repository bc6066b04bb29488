#pragma once

// The `transport:` section of a graph file: which DDS domain, which network
// interfaces and peers the processes use. Without the section, DDS stays on
// this machine: shared memory and UDP on 127.0.0.1 only.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipflow/framework/graph.hpp"

namespace tipflow::transport {

// A problem in the transport's use (not in the graph file: those throw
// tipflow::GraphError with file:line).
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Discovery {
  Local,         // loopback only: initial peer 127.0.0.1, no multicast
  Multicast,     // SPDP multicast, restricted to the hosts' interfaces
  InitialPeers,  // unicast discovery to the listed addresses
  Server         // a Fast DDS discovery server run by one of the processes
};

struct TransportConfig {
  int domain = 0;
  Discovery discovery = Discovery::Local;
  std::map<std::string, std::string> host_address;  // host name -> its interface address
  std::vector<std::string> initial_peers;           // addresses, for InitialPeers
  std::string server_process;                       // for Server: the process that hosts it
  std::string server_host;                          // and its host
  int server_port = 11811;
  bool data_sharing = true;                         // loaned plain samples between processes of one host
  // Data-shared images reach the components in the writer's pool, not copied
  // out (threaded runs; lock-step runs copy).
  bool read_in_place = true;
  int socket_buffer_bytes = 4 << 20;
  int shm_segment_bytes = 4 << 20;
  double peer_timeout_s = 0.0;                      // 0: wait for peers forever
};

// Reads and validates g.transport; throws GraphError naming file:line.
// The env variable TIPFLOW_DDS_DOMAIN overrides the domain (parallel tests).
TransportConfig parse_transport(const GraphDecl& g);

// The keys the `transport:` section accepts (documented in docs/distributed.md).
const std::vector<std::string>& transport_keys();

// The process a component runs in ("main" when the graph does not say).
std::string process_of(const ComponentDecl& c);
// Every process that runs a component, with its settings (declared or default).
std::vector<ProcessDecl> graph_processes(const GraphDecl& g);
// The graph's name on the wire: its `name:`, else the file's stem.
std::string graph_wire_name(const GraphDecl& g);

}  // namespace tipflow::transport
