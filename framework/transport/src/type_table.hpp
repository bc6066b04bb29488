#pragma once

// Maps each message type's MessageTraits name to its generated DDS type
// support and typed write/take functions.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <functional>
#include <string_view>

#include "tipflow/framework/component.hpp"
#include "tipflow_msgsPubSubTypes.h"

namespace tipflow::transport {

struct TypeOps {
  std::string_view name;  // MessageTraits<T>::name
  int version;
  bool plain;             // fixed size: loaned and data-shared
  eprosima::fastdds::dds::TopicDataType* (*make)();
  // Writes the message; false on failure (e.g. timed out while the history is full).
  bool (*write)(eprosima::fastdds::dds::DataWriter&, const AnyMessage&);
  // Takes one valid sample, its SampleInfo into `info` (which writer sent
  // it, its sequence number); an empty AnyMessage when there is none.
  AnyMessage (*take)(eprosima::fastdds::dds::DataReader&, eprosima::fastdds::dds::SampleInfo& info);
  // The IDL type on the wire when it is not the message's own ("" = derived
  // from `name`): set for compact forms.
  std::string_view idl = {};
  // The message's compact wire form, for edges without data-sharing: only
  // Image has one (CompactImage, the used bytes only); null otherwise.
  const TypeOps* compact = nullptr;
  // Readies a buffer loaned for a plain type without constructing it (for
  // Image: the header cleared, the 3.6 MB of pixels not zeroed); null: the
  // loan is constructed.
  void (*clear_loan)(void* sample) = nullptr;
};

// The ops of a message type (its own wire form); null if it has no DDS support.
const TypeOps* find_type(std::string_view name);

// The type support of the compact form: CompactImage on the wire (its
// generated name, size bounds and CDR layout), msg::Image in memory.
class ImageAsCompactType : public tipflow::msg::CompactImagePubSubType {
 public:
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
};

// Fast DDS's ReturnCode_t compares ambiguously with its enum under C++20.
inline bool ok(const eprosima::fastrtps::types::ReturnCode_t& r) {
  return r == eprosima::fastrtps::types::ReturnCode_t{eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK};
}

}  // namespace tipflow::transport
