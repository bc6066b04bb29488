// A subscriber built on Cyclone DDS, not Fast DDS: it reads tipflow's images
// off the wire and checks them, proving the topics interoperate with other
// DDS implementations. The type is the one idlc generated from
// framework/msg/tipflow_msgs.idl, registered under tipflow's wire type name.
//
// usage: cyclone_image_sub DOMAIN TOPIC TYPE_NAME COUNT TIMEOUT_S [compact ADDRESS PEER]
// Without the options it reads Image on loopback; with them it reads
// CompactImage (what tipflow sends between hosts) on the interface with
// ADDRESS, discovering the writer's host PEER.
// The source (the framework's image_source test component) sends COUNT
// 640x480 BGR images, image k filled with (k, 2k, 3k). Exit 0 when images
// up to the last arrived intact and in order, at most the first one missing:
// a volatile reader that the writer matches before it matches the writer
// misses what was sent meanwhile (DDS semantics, not damage).
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tipflow_msgs.h"

namespace {

// One interface, unicast discovery, no multicast: what tipflow's
// participants use (loopback by default; a host's address between hosts).
std::string config(const std::string& address, const std::string& peer) {
  return "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"" + address +
         "\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
         "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"" + peer + "\"/></Peers></Discovery></Domain></CycloneDDS>";
}

// The fields checked, from either wire form.
struct View {
  std::int64_t stamp;
  std::uint32_t width, height, encoding, step, size;
  const unsigned char* data;
};
View view(const tipflow_msg_Image& m) {
  return {m.stamp.nanosec, m.width, m.height, m.encoding, m.step, m.data_size, m.data};
}
View view(const tipflow_msg_CompactImage& m) {
  return {m.stamp.nanosec, m.width, m.height, m.encoding, m.step, m.data._length, m.data._buffer};
}

// "" if image k is what the source sent, else what is wrong.
std::string check(const View& m, unsigned k) {
  if (m.width != 640 || m.height != 480) return "size " + std::to_string(m.width) + "x" + std::to_string(m.height);
  if (m.encoding != tipflow_msg_ENCODING_BGR8 || m.step != 640 * 3) return "encoding/step";
  if (m.size != 640u * 480u * 3u) return "data_size " + std::to_string(m.size);
  const unsigned char want[3] = {static_cast<unsigned char>(k), static_cast<unsigned char>(2 * k),
                                 static_cast<unsigned char>(3 * k)};
  for (std::uint32_t i = 0; i < m.size; ++i)
    if (m.data[i] != want[i % 3]) return "byte " + std::to_string(i) + " is " + std::to_string(m.data[i]);
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  const bool compact = argc == 9 && std::string(argv[6]) == "compact";
  if (argc != 6 && !compact) {
    std::fprintf(stderr, "usage: %s DOMAIN TOPIC TYPE_NAME COUNT TIMEOUT_S [compact ADDRESS PEER]\n", argv[0]);
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const unsigned count = static_cast<unsigned>(std::atoi(argv[4]));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::atof(argv[5]));

  const std::string cfg = compact ? config(argv[7], argv[8]) : config("127.0.0.1", "127.0.0.1");
  if (dds_create_domain(domain, cfg.c_str()) < 0) return std::fprintf(stderr, "cannot create domain\n"), 2;
  const dds_entity_t pp = dds_create_participant(domain, nullptr, nullptr);
  dds_topic_descriptor_t desc = compact ? tipflow_msg_CompactImage_desc : tipflow_msg_Image_desc;
  desc.m_typename = argv[3];  // tipflow's versioned wire name
  const dds_entity_t topic = dds_create_topic(pp, &desc, argv[2], nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(pp, topic, q, nullptr);
  dds_delete_qos(q);
  if (pp < 0 || topic < 0 || reader < 0) return std::fprintf(stderr, "cannot create the reader\n"), 2;
  std::printf("cyclone: reading %s as %s\n", argv[2], argv[3]);
  std::fflush(stdout);

  dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, reader, reader);
  unsigned got = 0;
  int bad = 0;
  int last = -1;  // index of the last image received
  while (last + 1 < static_cast<int>(count) && std::chrono::steady_clock::now() < deadline) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(200));
    while (true) {
      void* samples[1] = {nullptr};  // null: Cyclone lends its own buffer
      dds_sample_info_t info[1];
      if (dds_take(reader, samples, info, 1, 1) <= 0) break;
      if (info[0].valid_data) {
        const View m = compact ? view(*static_cast<const tipflow_msg_CompactImage*>(samples[0]))
                               : view(*static_cast<const tipflow_msg_Image*>(samples[0]));
        // The index is the first pixel's blue value; the rest must agree.
        const int k = m.size > 0 ? m.data[0] : -1;
        std::string why = check(m, static_cast<unsigned>(k));
        if (why.empty() && k != last + 1 && !(last == -1 && k == 1)) why = "out of order after " + std::to_string(last);
        std::printf("cyclone: image %d stamp %lld: %s\n", k, static_cast<long long>(m.stamp),
                    why.empty() ? "intact" : why.c_str());
        bad += !why.empty();
        last = k;
        ++got;
      }
      dds_return_loan(reader, samples, 1);
    }
  }
  std::printf("cyclone: received %u of %u images, the last %d, %d damaged\n", got, count, last, bad);
  dds_delete(pp);
  return last + 1 == static_cast<int>(count) && got + 1 >= count && bad == 0 ? 0 : 1;
}
