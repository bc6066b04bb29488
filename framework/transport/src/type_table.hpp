#pragma once

// Maps each message type's MessageTraits name to its generated DDS type
// support and typed write/take functions.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string_view>

#include "tipflow/framework/component.hpp"
#include "tipflow_msgsPubSubTypes.h"

namespace tipflow::transport {

// A reader's images read in place (TypeOps::take_in_place): its own
// read-only mappings of the writers' data-sharing pools, and what it counted.
//
// Why its own mappings: Fast DDS unmaps a writer's pool from the reader's
// process as soon as the writer is gone (its process ended or restarted),
// loaned samples or not, and a component may keep an image longer than
// that (edge motion keeps the previous frame). A mapping of the same file
// made here stays valid for as long as a message points into it, whatever
// Fast DDS does with its own. The loan itself is returned at once: it never
// kept the writer from reusing the sample anyway (Fast DDS counts a
// data-shared sample as acknowledged when it is first taken).
//
// The writer reuses its pool's samples in turn, so an image read in place
// stays as written only while the components keep up (DdsBridge sizes the
// pool); from the first one found reused under its holder on, the reader
// copies its images out.
class InPlaceReads {
 public:
  struct Segment {
    const char* theirs = nullptr;  // Fast DDS's mapping of the pool, in this process
    std::size_t size = 0;
    const char* ours = nullptr;    // this reader's mapping of the same bytes
    ~Segment();
  };
  // The segment holding [p, p + n) of `writer`'s pool, mapped here; null when
  // it cannot be (the caller copies the sample out instead).
  std::shared_ptr<const Segment> segment(const eprosima::fastrtps::rtps::GUID_t& writer, const void* p, std::size_t n);
  // Drops this reader's hold on a writer's mapping (it unmatched): the
  // messages still pointing into it keep it.
  void forget(const eprosima::fastrtps::rtps::GUID_t& writer);

  void handed_out() { in_place_.fetch_add(1, std::memory_order_relaxed); }
  // The last holder of an image let go; `intact`: its header was still the
  // one taken. The first one that was not turns the reader to copying its
  // images out for the rest of the run (the components are too slow for
  // the writer's pool) and calls `on_first_reused` (which says so at once).
  void let_go(bool intact) {
    if (intact) return;
    overwritten_.fetch_add(1, std::memory_order_relaxed);
    if (!copying_.exchange(true) && on_first_reused) on_first_reused();
  }
  bool copying() const { return copying_.load(std::memory_order_relaxed); }
  std::uint64_t in_place() const { return in_place_.load(); }
  std::uint64_t overwritten() const { return overwritten_.load(); }
  std::function<void()> on_first_reused;  // set before the first take

 private:
  struct Known {
    std::shared_ptr<const Segment> segment;
    bool unmappable = false;
  };
  std::mutex m_;
  std::map<eprosima::fastrtps::rtps::GUID_t, Known> by_writer_;
  std::atomic<std::uint64_t> in_place_{0};
  // Of those, the images the writer reused before their last holder let go.
  std::atomic<std::uint64_t> overwritten_{0};
  std::atomic<bool> copying_{false};
};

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
  // Takes one valid sample of a data-shared plain type without copying it:
  // the message points into the writer's pool (through `reads`' own mapping
  // of it), and `in_place` says so; a sample that cannot be mapped is copied
  // out as take() does. Null: the type is always copied.
  AnyMessage (*take_in_place)(eprosima::fastdds::dds::DataReader&, eprosima::fastdds::dds::SampleInfo& info,
                              const std::shared_ptr<InPlaceReads>& reads, bool& in_place) = nullptr;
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
