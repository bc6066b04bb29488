#pragma once

// The participant's QoS, built in code from the graph's transport section:
// nobody writes Fast DDS XML.
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "tipflow/transport/config.hpp"

namespace tipflow::transport {

eprosima::fastdds::dds::DomainParticipantQos participant_qos(const TransportConfig& c, const std::string& name,
                                                             const std::string& host, bool is_server);

}  // namespace tipflow::transport
