#pragma once

// The DDS bridge: every edge of a graph between a component of this process
// and one of another process is a Fast DDS topic
// `tipflow/<graph>/<from_component>/<from_port>` carrying the generated type,
// whose type name also carries the message version and the framework
// version, so that mismatched peers never match (and are reported).
#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipflow/framework/executor.hpp"
#include "tipflow/transport/config.hpp"

namespace tipflow::transport {

struct BridgeOptions {
  std::string process;   // this process
  std::string host;      // this host's name in the graph ("" = local)
  TransportConfig config;
  // Lock-step (deterministic) runs: reliable, keep-all, lossless edges, and
  // the token that the processes pass among them (StepToken).
  bool lockstep = false;
};

// A remote edge as seen by this process.
struct RemoteEdgeInfo {
  std::string topic;
  std::string type_name;   // on the wire
  std::string peer_process;
  bool outgoing = false;
};

// What one DDS reader of this process took (seq_gaps.hpp).
struct ReaderTally {
  std::string topic;
  std::string peer_process;  // the process writing it
  int depth = 0;             // the edge's history depth
  std::uint64_t taken = 0;
  std::uint64_t missing = 0;       // skipped between samples of one writer: never reached this process
  std::uint64_t before_first = 0;  // written before the first sample taken from each writer
  std::size_t writers = 0;         // writers it took from (a restarted peer is a new one)
  // Written after the last sample taken from each writer, by the count the
  // writer's process announced when it finished (0 until then): lost.
  std::uint64_t after_last = 0;
  // Images handed to the components in the writer's shared pool, not copied
  // (transport.read_in_place), and of those, how many the writer reused
  // before the components let go of them: what they read of those may be
  // another image's.
  std::uint64_t in_place = 0;
  std::uint64_t overwritten = 0;
};

// How many of the writer's images after its arrival a component may keep
// an image read in place from an edge of this depth before the writer may
// reuse it: the extra samples DdsBridge gives the writer's pool beyond its
// history (depth + 4).
int in_place_hold(int depth);

// A process feeding this one that gave up (DdsBridge::give_up), and why.
struct GaveUp {
  std::string process;
  std::string reason;
};

// A process feeding this one whose every DDS participant has gone while it
// had not said it finished: it ended without its end reaching this process,
// or it died (see DdsBridge::upstreams_gone).
struct GoneUpstream {
  std::string process;
  bool lease_expired = false;  // dropped when its lease ran out (killed, hung, cut off), not removed by itself
  double seconds_gone = 0.0;   // since its last participant went
};

class DdsBridge final : public EdgeBridge {
 public:
  // Creates the participant and one writer (reader) per topic that this
  // process writes (reads). Throws TransportError.
  DdsBridge(const ResolvedGraph& graph, BridgeOptions opts);
  ~DdsBridge() override;
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  void send(const ConnectionDecl& edge, const AnyMessage& m) override;
  void attach(const ConnectionDecl& edge, std::function<void(AnyMessage)> deliver) override;
  // A reader of images in place (one local target, drop_oldest, no
  // deadline): its data-sharing listener thread serves it alone.
  bool delivers_on_own_thread(const ConnectionDecl& edge) const override;
  // True while such a reader delivers an image that came by data-sharing
  // and lies in place.
  bool on_own_thread_now() const override;
  void detach() override;
  // A loaned sample of the one data-shared writer of `edges` (a plain type
  // on this host): the component fills it in place and finish(true) writes
  // it, without the copy send() makes. Empty when the edges need another
  // topic too (a compact one to another host), the type is not plain,
  // data-sharing is off, or the writer's pool is lent out.
  LoanAny loan(const std::vector<const ConnectionDecl*>& edges, std::string_view type) override;

  // Blocks until every remote edge has matched its peer processes, telling
  // `log` whom it waits for. False if stopped, timed out or refused.
  bool wait_for_peers(std::ostream& log);
  // Every message sent is acknowledged, then this process says it finished.
  // A writer or the end itself not acknowledged in time is said on `log`
  // (a reader that may be missing messages, a peer that may never hear of
  // the end), one line each.
  void finish(std::ostream& log);
  // Wakes every wait (signals). With `peer_died` (the supervisor's stop
  // after a process of this host died) the last lock-step token is not
  // waited on for acknowledgments: the dead process never sends its own,
  // and the 5 s wait outlasted the supervisor's grace period under load
  // (a deterministic run's source was killed after it, once in a test run).
  void stop(bool peer_died = false);
  bool stopped() const { return stop_.load(); }

  // Why a peer was refused (type, version or framework mismatch); "" if none.
  std::string refusal() const;
  // After a refusal: says so on the control topic and waits (at most
  // `max_s`) until the refused process says so too, so that a side that
  // exits first does not leave the other unaware of the mismatch.
  void linger_after_refusal(double max_s);
  // True when every process that feeds this one has announced it finished.
  bool upstreams_finished() const;
  // The processes feeding this one that have not announced they finished
  // and have no DDS participant now (each is known from its participant's
  // discovery; a restarted one has a new participant, and is back as soon
  // as that is discovered). Empty while each has one.
  std::vector<GoneUpstream> upstreams_gone() const;
  // This process ends without its work done because a process feeding it
  // was lost: says so, with `reason`, on the control topic (in place of
  // finish()), so that the processes it feeds stop at once, naming the
  // cause, instead of waiting for it to come back. An unacknowledged
  // announcement is said on `log`.
  void give_up(const std::string& reason, std::ostream& log);
  // A process feeding this one that gave up (the first found), if any.
  std::optional<GaveUp> upstream_gave_up() const;
  bool has_remote_inputs() const;

  // Lock-step (see EdgeBridge).
  bool lockstep() const override;
  void pass_token(const StepToken& t) override;
  bool next_token(std::uint64_t round, StepToken& out, std::string& why) override;
  AnyMessage take(const ConnectionDecl& edge, std::uint64_t publish_key, std::string& why) override;

  std::vector<RemoteEdgeInfo> edges() const;
  // Each reader's tally so far (callable while it runs).
  std::vector<ReaderTally> reader_tallies() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> peer_died_{false};
};

// How a message travels on an edge: as its own IDL type, or in its compact
// form (images only: CompactImage, a bounded sequence of the used bytes).
enum class WireForm { Native, Compact };

// The topic an output port is published on in its native form.
std::string topic_name(const GraphDecl& g, const Endpoint& from);
// The wire type name of a message type: "<IDL name>@v<version>@tipflow-<framework version>";
// for the compact form the IDL name is the compact type's (e.g. tipflow::msg::CompactImage).
std::string wire_type_name(std::string_view message_name, const char* framework_version = nullptr,
                           WireForm form = WireForm::Native);

// What the graph decides for one edge between two processes. Every process
// derives it from the same graph file, so both sides agree without asking.
struct EdgeWire {
  std::string topic;      // the DDS topic
  std::string type_name;  // its wire type name
  WireForm form = WireForm::Native;
  bool crosses_hosts = false;  // the two processes are on different hosts (UDP)
};
// An image goes in its compact form on topic "<topic_name>/compact" when the
// edge cannot use data-sharing: its processes are placed on different named
// hosts (and discovery is not `local`), or `transport.data_sharing` is off.
// Every other edge carries its message's own type on topic_name().
EdgeWire edge_wire(const ResolvedGraph& g, const TransportConfig& c, const ConnectionDecl& e);

}  // namespace tipflow::transport
