#include "participant.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <filesystem>
#include <sstream>

#include "tipflow/transport/supervisor.hpp"

namespace tipflow::transport {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

// Fixed prefix of the discovery server: clients find it by this and its address.
constexpr const char* kServerPrefix = "44.53.74.69.70.66.6c.6f.77.2e.64.73";

Locator_t udp_locator(const std::string& addr, int port) {
  Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(l, addr);
  l.port = static_cast<uint32_t>(port);  // 0: the domain's well-known port
  return l;
}

std::string server_address(const TransportConfig& c, const std::string& server_host) {
  auto it = c.host_address.find(server_host);
  return it == c.host_address.end() ? "127.0.0.1" : it->second;
}

// The lowest participant number among those the initial peers cover whose
// user-traffic shared-memory port has no file in /dev/shm: neither a live
// participant's nor one left by a killed process. -1 (Fast DDS chooses) if
// every one has a file.
int fresh_participant_id(const DomainParticipantQos& q, int domain, int count) {
  const auto& port = q.wire_protocol().port;
  for (int id = 0; id < count; ++id) {
    const unsigned n = port.portBase + port.domainIDGain * static_cast<unsigned>(domain) + port.offsetd3 +
                       port.participantIDGain * static_cast<unsigned>(id);
    std::error_code ec;
    if (!std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(n), ec) && !ec) return id;
  }
  return -1;
}

}  // namespace

DomainParticipantQos participant_qos(const TransportConfig& c, const std::string& name, const std::string& host,
                                     bool is_server) {
  DomainParticipantQos q;
  q.name(name);
  auto& builtin = q.wire_protocol().builtin;
  const bool local = c.discovery == Discovery::Local || host.empty() || !c.host_address.count(host);
  const std::string iface = local ? "127.0.0.1" : c.host_address.at(host);

  q.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(static_cast<uint32_t>(c.shm_segment_bytes));
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back(iface);
  udp->sendBufferSize = static_cast<uint32_t>(c.socket_buffer_bytes);
  udp->receiveBufferSize = static_cast<uint32_t>(c.socket_buffer_bytes);
  udp->maxInitialPeersRange = 32;  // several processes (participants) per host
  q.transport().user_transports = {shm, udp};
  // A restarted process (kRestartEnv): a shared-memory port of its own, not
  // the one its killed predecessor left.
  if (restart_number() > 0)
    q.wire_protocol().participant_id = fresh_participant_id(q, c.domain, static_cast<int>(udp->maxInitialPeersRange));
  q.transport().send_socket_buffer_size = static_cast<uint32_t>(c.socket_buffer_bytes);
  q.transport().listen_socket_buffer_size = static_cast<uint32_t>(c.socket_buffer_bytes);

  if (local || c.discovery == Discovery::InitialPeers) {
    // A unicast metatraffic locator and initial peers, and no multicast list:
    // discovery never leaves the named interface.
    builtin.metatrafficUnicastLocatorList.push_back(udp_locator(iface, 0));
    if (local) builtin.initialPeersList.push_back(udp_locator("127.0.0.1", 0));
    else
      for (const auto& p : c.initial_peers) builtin.initialPeersList.push_back(udp_locator(p, 0));
  } else if (c.discovery == Discovery::Server) {
    if (is_server) {
      builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::SERVER;
      std::istringstream(kServerPrefix) >> q.wire_protocol().prefix;
      builtin.metatrafficUnicastLocatorList.push_back(udp_locator(iface, c.server_port));
    } else {
      builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
      builtin.metatrafficUnicastLocatorList.push_back(udp_locator(iface, 0));
      eprosima::fastrtps::rtps::RemoteServerAttributes srv;
      srv.ReadguidPrefix(kServerPrefix);
      srv.metatrafficUnicastLocatorList.push_back(udp_locator(server_address(c, c.server_host), c.server_port));
      builtin.discovery_config.m_DiscoveryServers.push_back(srv);
    }
  }
  return q;
}

}  // namespace tipflow::transport
