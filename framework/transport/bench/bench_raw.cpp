// The raw Fast DDS side of the latency benchmark: one writer, one reader, the
// same participant setup as tipflow's, and Fast DDS's best configuration for
// each payload: on one host the plain image through data-sharing from a
// loaned sample, read in place from a loan; between hosts (UDP) the image as
// a CompactImage, so that only its used bytes are serialised and sent, taken
// into a reused sample; the small message through shared memory or UDP.
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <type_traits>

#include "bench_common.hpp"
#include "participant.hpp"
#include "tipflow_msgsPubSubTypes.h"

namespace tipflow::transport::bench {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

bool ok(const ReturnCode_t& r) { return r == ReturnCode_t{ReturnCode_t::RETCODE_OK}; }

// The image in its plain form, data-shared: on one host.
bool shared_image(const Case& c) { return c.image && !c.netns; }

struct Endpoints {
  DomainParticipant* p = nullptr;
  Topic* topic = nullptr;

  Endpoints(const Case& c, bool sink) {
    TransportConfig cfg;
    if (c.netns) {
      cfg.discovery = Discovery::InitialPeers;
      cfg.host_address = {{"alpha", "198.18.0.1"}, {"beta", "198.18.0.2"}};
      cfg.initial_peers = {"198.18.0.1", "198.18.0.2"};
    }
    const std::string host = c.netns ? (sink ? "beta" : "alpha") : "";
    p = DomainParticipantFactory::get_instance()->create_participant(0, participant_qos(cfg, "raw", host, false));
    TypeSupport ts(!c.image   ? static_cast<TopicDataType*>(new msg::TipDetectionPubSubType())
                   : c.netns ? static_cast<TopicDataType*>(new msg::CompactImagePubSubType())
                             : static_cast<TopicDataType*>(new msg::ImagePubSubType()));
    ts.register_type(p);
    topic = p->create_topic("bench/raw", ts.get_type_name(), TOPIC_QOS_DEFAULT);
  }
  ~Endpoints() {
    p->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(p);
  }
  template <class Q>
  static void qos(Q& q, const Case& c) {
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 16;
    if constexpr (std::is_same_v<Q, DataWriterQos>) q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;  // as tipflow's
    if (shared_image(c)) q.data_sharing().automatic();
    else {
      q.data_sharing().off();
      q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    }
  }
};

bool write_one(DataWriter& w, const Case& c, msg::TipDetection& small, msg::CompactImage& compact, int i) {
  if (!c.image) {
    small.seq(static_cast<std::uint64_t>(i));
    small.stamp(make_time(mono_ns()));
    return w.write(&small);  // write(void*) returns bool
  }
  if (!shared_image(c)) {
    // The bytes go into the reused sample's vector (its capacity kept),
    // as a camera would fill its buffer; write() serialises the used bytes.
    compact.data().resize(640 * 480 * 3);
    std::memset(compact.data().data(), i & 0xff, compact.data().size());
    compact.seq(static_cast<std::uint64_t>(i));
    compact.stamp(make_time(mono_ns()));
    return w.write(&compact);
  }
  void* s = nullptr;
  if (!ok(w.loan_sample(s))) return false;
  auto& m = *static_cast<msg::Image*>(s);
  m.width(640);
  m.height(480);
  m.step(640 * 3);
  m.encoding(msg::ENCODING_BGR8);
  m.data_size(640 * 480 * 3);
  std::memset(m.data().data(), i & 0xff, m.data_size());
  m.seq(static_cast<std::uint64_t>(i));
  m.stamp(make_time(mono_ns()));
  return w.write(s);
}

struct Collector : public DataReaderListener {
  const Case* c = nullptr;
  std::vector<Sample> lat;
  bool done = false;  // the last seq arrived
  std::mutex m;
  std::condition_variable cv;
  msg::TipDetection small;
  msg::CompactImage compact;

  void on_data_available(DataReader* r) override {
    if (c->image && c->netns) {
      SampleInfo info;
      while (ok(r->take_next_sample(&compact, &info)))
        if (info.valid_data) record(static_cast<std::int64_t>(compact.seq()), mono_ns() - compact.stamp().nanosec());
    } else if (c->image) {
      LoanableSequence<msg::Image> data;
      SampleInfoSeq infos;
      while (ok(r->take(data, infos, 1))) {
        const std::int64_t t = mono_ns() - data[0].stamp().nanosec();
        const auto seq = static_cast<std::int64_t>(data[0].seq());
        if (infos[0].valid_data && r->is_sample_valid(&data[0], &infos[0])) record(seq, t);
        r->return_loan(data, infos);
      }
    } else {
      SampleInfo info;
      while (ok(r->take_next_sample(&small, &info)))
        if (info.valid_data) record(static_cast<std::int64_t>(small.seq()), mono_ns() - small.stamp().nanosec());
    }
  }
  void record(std::int64_t seq, std::int64_t t) {
    std::lock_guard lk(m);
    lat.push_back({seq, t});
    if (seq >= c->samples - 1) done = true, cv.notify_all();
  }
};

}  // namespace

int raw_source(const Case& c) {
  Endpoints e(c, false);
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  Endpoints::qos(q, c);
  DataWriter* w = e.p->create_publisher(PUBLISHER_QOS_DEFAULT)->create_datawriter(e.topic, q);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  PublicationMatchedStatus st;
  while (w->get_publication_matched_status(st), st.current_count < 1) {
    if (std::chrono::steady_clock::now() > give_up) return 3;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // bench pacing, not synchronisation of results
  }
  // The writer matches before the reader has matched it (for data-sharing,
  // before the reader has opened the writer's segment): samples written at
  // once are lost. tipflow's sink waits for its own reader to match; give
  // the raw reader the same head start.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  msg::TipDetection small;
  small.candidates().resize(1);
  msg::CompactImage compact;
  compact.width(640);
  compact.height(480);
  compact.step(640 * 3);
  compact.encoding(msg::ENCODING_BGR8);
  const auto period = std::chrono::duration<double>(1.0 / c.rate_hz);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < c.samples; ++i) {
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
    write_one(*w, c, small, compact, i);
  }
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10.0));
  return 0;
}

std::vector<Sample> raw_sink(const Case& c) {
  Endpoints e(c, true);
  Collector col;
  col.c = &c;
  col.lat.reserve(static_cast<std::size_t>(c.samples));
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  Endpoints::qos(q, c);
  DataReader* r = e.p->create_subscriber(SUBSCRIBER_QOS_DEFAULT)->create_datareader(e.topic, q, &col);
  {
    std::unique_lock lk(col.m);
    col.cv.wait_for(lk, std::chrono::duration<double>(c.sink_timeout_s()), [&] { return col.done; });
  }
  r->set_listener(nullptr);
  std::lock_guard lk(col.m);
  return col.lat;
}

}  // namespace tipflow::transport::bench
