#include "tipflow/transport/dds_bridge.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "participant.hpp"
#include "tipflow/transport/seq_gaps.hpp"
#include "tipflow/transport/supervisor.hpp"
#include "tipflow_controlPubSubTypes.h"
#include "type_table.hpp"

namespace tipflow::transport {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::string wire_type_name(std::string_view message_name, const char* framework_version, WireForm form) {
  const TypeOps* ops = find_type(message_name);
  if (form == WireForm::Compact) {
    if (!ops || !ops->compact) throw TransportError("message type '" + std::string(message_name) + "' has no compact form");
    ops = ops->compact;
  }
  // "tipflow/Image" -> "tipflow::msg::Image", unless the ops name their IDL type.
  std::string idl(message_name);
  if (ops && !ops->idl.empty()) idl = ops->idl;
  else if (auto slash = idl.find('/'); slash != std::string::npos)
    idl = idl.substr(0, slash) + "::msg::" + idl.substr(slash + 1);
  const int version = ops ? ops->version : 0;
  return idl + "@v" + std::to_string(version) + "@tipflow-" + (framework_version ? framework_version : kFrameworkVersion);
}

std::string topic_name(const GraphDecl& g, const Endpoint& from) {
  return "tipflow/" + graph_wire_name(g) + "/" + from.component + "/" + from.port;
}

namespace {

// Set by a reader's drain while it delivers an image it read in place
// (DdsBridge::on_own_thread_now).
thread_local bool t_own_thread = false;

const ComponentDecl* component(const GraphDecl& g, const std::string& name) {
  for (const auto& c : g.components)
    if (c.name == name) return &c;
  return nullptr;
}

std::string port_type(const ResolvedGraph& g, const Endpoint& e) {
  const ResolvedComponent* rc = g.find(e.component);
  for (const auto& p : rc->type->spec.ports())
    if (p.name == e.port) return p.type;
  throw TransportError("no port '" + e.str() + "'");
}

// "key=value;..." carried in the endpoints' USER_DATA, naming the side.
std::string field(const std::string& ud, const std::string& key) {
  const std::string k = key + "=";
  auto p = ud.find(k);
  if (p == std::string::npos) return "?";
  auto e = ud.find(';', p);
  return ud.substr(p + k.size(), e == std::string::npos ? std::string::npos : e - p - k.size());
}

std::string side(const std::string& ud) {
  return "process '" + field(ud, "process") + "' on host '" + field(ud, "host") + "'";
}

template <class Vec>
std::string to_string_ud(const Vec& v) {
  return std::string(v.begin(), v.end());
}

// A DDS writer's GUID as two numbers (its prefix and entity id, big-endian
// halves): how ProcessState.matched_writers names the writers a process's
// readers have matched. A participant's GUID, kept the same way, keys
// Impl::participants.
using WriterId = std::pair<std::uint64_t, std::uint64_t>;

WriterId writer_id(const eprosima::fastrtps::rtps::GUID_t& g) {
  std::array<std::uint8_t, 16> b{};
  std::copy(g.guidPrefix.value, g.guidPrefix.value + 12, b.begin());
  std::copy(g.entityId.value, g.entityId.value + 4, b.begin() + 12);
  std::uint64_t hi = 0, lo = 0;
  for (int i = 0; i < 8; ++i) hi = hi << 8 | b[static_cast<std::size_t>(i)], lo = lo << 8 | b[static_cast<std::size_t>(i + 8)];
  return {hi, lo};
}

std::string host_of(const GraphDecl& g, const std::string& process) {
  auto it = g.processes.find(process);
  return it == g.processes.end() ? "" : it->second.host;
}

// Whether the processes' traffic goes by UDP between two machines. A process
// without a host runs wherever `tipflow run` is started and keeps to
// loopback, and `local` discovery keeps every process on one machine.
bool crosses_hosts(const TransportConfig& c, const std::string& a, const std::string& b) {
  return c.discovery != Discovery::Local && !a.empty() && !b.empty() && a != b;
}

}  // namespace

EdgeWire edge_wire(const ResolvedGraph& g, const TransportConfig& c, const ConnectionDecl& e) {
  const ComponentDecl* from = component(g.decl, e.from.component);
  const ComponentDecl* to = component(g.decl, e.to.component);
  if (!from || !to) throw TransportError("no component at one end of the edge at " + to_string(e.where));
  const std::string type = port_type(g, e.from);
  EdgeWire w;
  w.crosses_hosts = crosses_hosts(c, host_of(g.decl, process_of(*from)), host_of(g.decl, process_of(*to)));
  const TypeOps* ops = find_type(type);
  // A plain type is worth its fixed size only when data-sharing passes it
  // by reference; otherwise it would be serialised and sent whole.
  if (ops && ops->compact && (w.crosses_hosts || !c.data_sharing)) w.form = WireForm::Compact;
  w.topic = topic_name(g.decl, e.from) + (w.form == WireForm::Compact ? "/compact" : "");
  w.type_name = wire_type_name(type, nullptr, w.form);
  return w;
}

struct DdsBridge::Impl : public DomainParticipantListener {
  struct Writer {
    DataWriter* w = nullptr;
    const TypeOps* ops = nullptr;
    std::string type_name;
    bool loanable = false;        // data-shared plain type: loan() lends its samples
    Endpoint primary_to;          // the one remote edge whose send() writes
    std::set<std::string> peers;  // processes reading it
    // Samples written (send() and loans), announced with FINISHED.
    std::shared_ptr<std::atomic<std::uint64_t>> written = std::make_shared<std::atomic<std::uint64_t>>(0);
  };
  struct Reader {
    DataReader* r = nullptr;
    const TypeOps* ops = nullptr;
    std::string type_name;
    std::string peer;             // the process writing it
    int local_targets = 0;
    std::vector<std::function<void(AnyMessage)>> deliver;
    // Guards the flags below only, never held across take(): Fast DDS calls
    // on_data_available with the reader's own mutex held, so a lock held
    // around take() by another thread (attach) would deadlock with it.
    std::mutex dm;
    bool ready = false;           // every local target attached
    bool draining = false;        // one thread takes and delivers at a time: the order holds
    bool again = false;           // data arrived while another thread was draining
    std::atomic<bool> closed{false};  // detach(): deliver to no one any more
    std::condition_variable drained;  // a drain has ended (for detach)
    // Lock-step: the listener takes every sample at once (so that a writer
    // never waits on a full history) into `queued`; take() hands them out.
    std::deque<AnyMessage> queued;     // guarded by Impl::m
    std::uint64_t last_key = UINT64_MAX;  // the publish the last sample handed out belongs to
    AnyMessage last;
    std::set<WriterId> matched;  // the writers it has matched now; guarded by Impl::m
    // What it took, by each writer's sequence numbers (seq_gaps.hpp); its own
    // mutex, because Fast DDS may call the listener from several threads.
    std::mutex gaps_m;
    SeqGaps<eprosima::fastrtps::rtps::GUID_t> gaps;
    int depth = 0;  // the edge's history depth, for the report
    // Set when its images are read in place (edge_reads_in_place, and see
    // settle_in_place).
    std::shared_ptr<InPlaceReads> in_place;
  };

  DdsBridge* self;
  const ResolvedGraph& graph;
  BridgeOptions opts;
  std::string user_data;
  DomainParticipant* participant = nullptr;
  Publisher* pub = nullptr;
  Subscriber* sub = nullptr;
  std::map<std::string, Writer> writers;
  // The edge whose send() writes each topic, by the edge's address in the
  // graph (the executor passes the graph's own ConnectionDecl): send() finds
  // its writer without building the topic name for every message; null for
  // the other edges of an output whose topic another edge writes. Filled in
  // create(), read-only afterwards.
  std::map<const ConnectionDecl*, Writer*> writer_of_edge;
  std::map<std::string, Reader> readers;
  // Likewise the reader each of the graph's edges into this process takes
  // from: take() runs for every lock-step message.
  std::map<const ConnectionDecl*, Reader*> reader_of_edge;
  std::map<std::string, Topic*> topics;
  DataWriter* ctl_writer = nullptr;
  DataReader* ctl_reader = nullptr;
  // Lock-step: the token topic, written and read by every process.
  std::string token_topic;
  DataWriter* token_writer = nullptr;
  DataReader* token_reader = nullptr;
  std::set<std::string> all_processes;
  std::map<std::uint64_t, StepToken> tokens;   // read, not yet asked for; guarded by m
  std::set<std::string> token_peers;           // processes whose token endpoints were discovered
  std::string lost_peer;                       // a process that left during the run
  // Each process of this graph's participants now (a restarted process's
  // new one may be discovered before its killed predecessor's lease ends),
  // and, for a process left with none, when and how its last one went.
  std::map<std::string, std::set<WriterId>> participants;  // guarded by m
  struct Departure {
    Clock::time_point when;
    bool lease_expired = false;
  };
  std::map<std::string, Departure> departed;  // guarded by m

  mutable std::mutex m;
  std::condition_variable cv;
  std::string refusal;
  std::string refused_process;
  std::map<std::string, std::uint32_t> states;  // process -> control::STATE_*
  std::map<std::string, std::string> reasons;   // process -> the reason of its last state (STATE_GAVE_UP)
  // Topic -> the tipflow processes of this graph discovered reading it (a
  // foreign reader, such as a Cyclone DDS tool, names no process).
  std::map<std::string, std::set<std::string>> tipflow_readers;
  // Process -> the writers its readers had matched at its last MATCHED.
  std::map<std::string, std::set<WriterId>> matched_by;
  // A finished process's data writers -> how many samples each wrote.
  std::map<WriterId, std::uint64_t> written_by;

  // This process's own announcements: one at a time (announce_m, taken
  // before m), so that a MATCHED sent again when a reader matches a new
  // writer never lands after FINISHED. The announcer thread sends it again.
  std::mutex announce_m;
  std::uint32_t my_state = control::STATE_RUNNING;  // guarded by m
  bool matches_changed = false;                      // guarded by m
  bool quitting = false;                             // guarded by m
  std::condition_variable announce_cv;
  std::thread announcer;

  // New data on a reader: delivered to its local targets (drain), or, in
  // lock-step, queued for take() (enqueue).
  struct DataListener : public DataReaderListener {
    Impl* impl;
    Reader* rd;
    void on_data_available(DataReader*) override {
      if (impl->opts.lockstep) impl->enqueue(*rd);
      else impl->drain(*rd);
    }
    // Which writers the reader has matched: announced with MATCHED, so that
    // a restarted writer waits for its own match, not its predecessor's.
    void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& st) override {
      // `st` is the reader's own status, which get_subscription_matched_status
      // resets: read it first. (Nothing here calls that; the wait reads
      // `matched` instead.)
      const int change = st.current_count_change;
      const WriterId id = writer_id(eprosima::fastrtps::rtps::iHandle2GUID(st.last_publication_handle));
      {
        std::lock_guard lk(impl->m);
        if (change > 0) rd->matched.insert(id);
        else if (change < 0) rd->matched.erase(id);
        // Its pool stays mapped for the images still held from it, no longer.
        if (change < 0 && rd->in_place) rd->in_place->forget(eprosima::fastrtps::rtps::iHandle2GUID(st.last_publication_handle));
        impl->matches_changed = true;
      }
      impl->announce_cv.notify_all();
    }
  };
  std::vector<std::unique_ptr<DataListener>> data_listeners;
  struct CtlListener : public DataReaderListener {
    Impl* impl;
    void on_data_available(DataReader* r) override { impl->read_states(*r); }
  } ctl_listener;
  struct TokenListener : public DataReaderListener {
    Impl* impl;
    void on_data_available(DataReader* r) override { impl->read_tokens(*r); }
  } token_listener;

  Impl(DdsBridge* s, const ResolvedGraph& g, BridgeOptions o) : self(s), graph(g), opts(std::move(o)) {
    ctl_listener.impl = this;
    token_listener.impl = this;
    // Named before the participant exists: discovery may report the other
    // processes' token endpoints as soon as it does.
    if (opts.lockstep) {
      token_topic = "tipflow/" + graph_wire_name(g.decl) + "/_step_token";
      for (const auto& c : g.decl.components) all_processes.insert(process_of(c));
    }
    user_data = "tipflow;graph=" + graph_wire_name(g.decl) + ";process=" + opts.process + ";host=" +
                (opts.host.empty() ? "localhost" : opts.host) + ";pid=" + std::to_string(getpid());
  }

  void create() {
    const auto& c = opts.config;
    const bool is_server = c.discovery == Discovery::Server && c.server_process == opts.process;
    auto qos = participant_qos(c, "tipflow/" + graph_wire_name(graph.decl) + "/" + opts.process, opts.host, is_server);
    qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(user_data.begin(), user_data.end()));
    participant = DomainParticipantFactory::get_instance()->create_participant(
        static_cast<DomainId_t>(c.domain), qos, this, StatusMask::none());
    const int chosen = qos.wire_protocol().participant_id;  // >= 0: a restarted process's own (kRestartEnv)
    if (!participant && chosen >= 0) {
      // Taken meanwhile: Fast DDS chooses.
      qos.wire_protocol().participant_id = -1;
      participant = DomainParticipantFactory::get_instance()->create_participant(
          static_cast<DomainId_t>(c.domain), qos, this, StatusMask::none());
    }
    if (const int restart = restart_number(); participant && restart > 0) {
      const int id = qos.wire_protocol().participant_id;
      std::cerr << "tipflow run [" + opts.process + "]: restarted (" + std::to_string(restart) + "): " +
                       (id >= 0 ? "DDS participant number " + std::to_string(id) +
                                      ", a shared-memory port of its own, not its predecessor's\n"
                                : std::string(chosen >= 0 ? "participant number " + std::to_string(chosen) +
                                                                " was taken meanwhile"
                                                          : "every nearby participant number has a shared-memory "
                                                            "port file") +
                                      ": Fast DDS chose one\n");
    }
    if (!participant) throw TransportError("cannot create the DDS participant of process '" + opts.process + "' (domain " +
                                           std::to_string(c.domain) + "); see the Fast DDS log above");
    pub = participant->create_publisher(PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    create_control();
    if (opts.lockstep) create_token_topic();
    for (const auto& e : graph.decl.connections) add_edge(e);
    settle_in_place();
    std::vector<Seen> early;
    {
      std::lock_guard lk(m);
      created = true;
      early.swap(pending);
    }
    for (const auto& x : early) check_remote(x.topic, x.type, x.ud, x.is_writer);
    announce(control::STATE_RUNNING);
    announcer = std::thread([this] { announce_matches(); });
  }

  Topic* topic(const EdgeWire& wire, const std::string& message_type, const TypeOps** ops_out, std::string* tn) {
    const std::string& name = wire.topic;
    const TypeOps* ops = find_type(message_type);
    if (!ops) throw TransportError("message type '" + message_type + "' has no DDS type support (topic " + name + ")");
    if (wire.form == WireForm::Compact) ops = ops->compact;
    const std::string& type_name = wire.type_name;
    *ops_out = ops;
    *tn = type_name;
    if (auto it = topics.find(name); it != topics.end()) return it->second;
    if (!participant->find_type(type_name).get()) {
      TypeSupport ts(ops->make());
      if (!ok(participant->register_type(ts, type_name)))
        throw TransportError("cannot register DDS type " + type_name);
    }
    Topic* t = participant->create_topic(name, type_name, TOPIC_QOS_DEFAULT);
    if (!t) throw TransportError("cannot create DDS topic " + name);
    return topics[name] = t;
  }

  void add_edge(const ConnectionDecl& e) {
    const ComponentDecl* from = component(graph.decl, e.from.component);
    const ComponentDecl* to = component(graph.decl, e.to.component);
    if (!from || !to) return;  // receivers injected for lock-step have no remote side
    const std::string pf = process_of(*from), pt = process_of(*to);
    if (pf == pt) return;
    // One output may feed a process on this host (data-shared Image) and one
    // on another (CompactImage): two topics, each written by its first edge.
    const EdgeWire wire = edge_wire(graph, opts.config, e);
    const std::string& name = wire.topic;
    if (pf == opts.process) {
      auto [it, fresh] = writers.try_emplace(name);
      Writer& w = it->second;
      w.peers.insert(pt);
      if (!fresh) {
        writer_of_edge[&e] = nullptr;
        return;
      }
      w.primary_to = e.to;
      writer_of_edge[&e] = &w;
      Topic* t = topic(wire, port_type(graph, e.from), &w.ops, &w.type_name);
      w.loanable = opts.config.data_sharing && plain(*w.ops);
      w.w = pub->create_datawriter(t, writer_qos(e, *w.ops), nullptr, StatusMask::none());
      if (!w.w) throw TransportError("cannot create the DDS writer of " + name + " (QoS of the edge at " + to_string(e.where) + ")");
    } else if (pt == opts.process) {
      auto [it, fresh] = readers.try_emplace(name);
      Reader& r = it->second;
      ++r.local_targets;
      reader_of_edge[&e] = &r;
      if (!fresh) return;
      r.peer = pf;
      r.depth = e.depth;
      Topic* t = topic(wire, port_type(graph, e.from), &r.ops, &r.type_name);
      if (edge_reads_in_place(*r.ops, e)) r.in_place = std::make_shared<InPlaceReads>();
      auto l = std::make_unique<DataListener>();
      l->impl = this;
      l->rd = &r;
      r.r = sub->create_datareader(t, reader_qos(e, *r.ops), l.get(),
                                   StatusMask::data_available() << StatusMask::subscription_matched());
      data_listeners.push_back(std::move(l));
      if (!r.r) throw TransportError("cannot create the DDS reader of " + name + " (QoS of the edge at " + to_string(e.where) + ")");
    }
  }

  bool plain(const TypeOps& ops) const {
    std::unique_ptr<TopicDataType> t(ops.make());
    return t->is_plain() && ops.plain;
  }

  // A data-shared image reaches its components in the writer's pool
  // (transport.read_in_place; not in lock-step, whose queued samples wait
  // for the token for as long as it takes).
  bool reads_in_place(const TypeOps& ops) const {
    return opts.config.data_sharing && opts.config.read_in_place && !opts.lockstep && ops.take_in_place && plain(ops);
  }
  // Images are read in place only where they reach their component at once,
  // on the reader's own thread (Executor's deliver_here), so that an image
  // does not age in a queue while the writer's pool comes round to it: its
  // queue drop_oldest (that of the reader's DDS history too), no deadline
  // (Fast DDS's event thread checks a deadline under the reader's lock,
  // which a component on the reader's thread holds), and (settle_in_place)
  // one local target. Every other reader copies its images out. The writer's
  // pool is sized by reads_in_place alone: its other readers may differ.
  bool edge_reads_in_place(const TypeOps& ops, const ConnectionDecl& e) const {
    return reads_in_place(ops) && e.policy == QueuePolicy::DropOldest && !(e.deadline_s > 0);
  }
  // Once every edge is added: a reader with more than one local target
  // copies out after all.
  void settle_in_place() {
    for (auto& [name, r] : readers) {
      if (!r.in_place) continue;
      if (r.local_targets != 1) {
        r.in_place.reset();
        continue;
      }
      r.in_place->on_first_reused = [process = opts.process, topic = name, depth = r.depth] {
        std::cerr << "tipflow run [" + process + "]: the DDS reader of " + topic +
                         ": the writer reused an image read in place while a component still held it (held for "
                         "more than depth + 4 = " + std::to_string(in_place_hold(depth)) +
                         " of the writer's images after it arrived); its images are copied out from now on\n";
      };
    }
  }


  template <class Q>
  void common_qos(Q& q, const ConnectionDecl& e, const TypeOps& ops) {
    q.reliability().kind = e.reliable || opts.lockstep ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
    // Lock-step is lossless from the first message on. The writer starts
    // once it has matched its readers, but a reader may match the writer a
    // moment later; a volatile data-shared reader then starts after what
    // was already written (the first images were lost). Transient-local
    // hands such a reader the writer's history, which keep-all keeps until
    // every reader has acknowledged it.
    q.durability().kind = opts.lockstep ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
    if (opts.lockstep) {
      // Lossless: keep all, bounded so that a fast writer waits for its reader.
      q.history().kind = KEEP_ALL_HISTORY_QOS;
      q.resource_limits().max_samples = std::max(e.depth, 8);
      q.resource_limits().max_instances = 1;
      q.resource_limits().max_samples_per_instance = std::max(e.depth, 8);
    } else {
      q.history().kind = KEEP_LAST_HISTORY_QOS;
      q.history().depth = std::max(1, e.depth);
    }
    if (e.deadline_s > 0) q.deadline().period = eprosima::fastrtps::Duration_t(e.deadline_s);
    if (opts.config.data_sharing && plain(ops)) q.data_sharing().automatic();
    else q.data_sharing().off();
    if (!plain(ops)) q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    q.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(user_data.begin(), user_data.end()));
  }

  DataWriterQos writer_qos(const ConnectionDecl& e, const TypeOps& ops) {
    DataWriterQos q = DATAWRITER_QOS_DEFAULT;
    common_qos(q, e, ops);
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0.2);
    // write() hands the sample to data-sharing or the transport in the
    // caller's thread, with no flow controller: no thread hop on the way
    // out. (Fast DDS 2.9's default; said here because latency relies on it.)
    q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
    // The writer's pool, for readers that read in place: Fast DDS reuses its
    // samples in turn (a free list, first in first out), so a sample taken
    // by a reader stays as written for `depth + extra` of the writer's
    // samples. With extra = in_place_hold(depth) = depth + 4, that is
    // 2 x depth + 4 (12 at the default depth 4: 0.4 s of a 30 Hz camera),
    // room for a component that keeps an image a while (edge motion keeps
    // the last frame). One kept longer is reported (reader_tallies).
    if (reads_in_place(ops)) q.resource_limits().extra_samples = in_place_hold(e.depth);
    return q;
  }

  DataReaderQos reader_qos(const ConnectionDecl& e, const TypeOps& ops) {
    DataReaderQos q = DATAREADER_QOS_DEFAULT;
    common_qos(q, e, ops);
    return q;
  }

  void create_control() {
    TypeSupport ts(new control::ProcessStatePubSubType());
    ts.register_type(participant);
    const std::string name = "tipflow/" + graph_wire_name(graph.decl) + "/_process_state";
    Topic* t = participant->create_topic(name, ts.get_type_name(), TOPIC_QOS_DEFAULT);
    DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
    wq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    wq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    wq.history().kind = KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 1;
    // A state lost on the way (a slow peer's full shared-memory port drops
    // what arrives, the relay's data and this alike) is sent again after the
    // next heartbeat: every 100 ms rather than Fast DDS's 3 s, so that a
    // FINISHED is repaired well before finish() stops waiting for it.
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
    ctl_writer = pub->create_datawriter(t, wq);
    DataReaderQos rq = DATAREADER_QOS_DEFAULT;
    rq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    rq.history().kind = KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 1;
    ctl_reader = sub->create_datareader(t, rq, &ctl_listener, StatusMask::data_available());
    if (!t || !ctl_writer || !ctl_reader) throw TransportError("cannot create the control topic " + name);
  }

  // Reliable and lossless, every token to every process, including one that
  // matches a moment late (transient-local keeps the history for it).
  void create_token_topic() {
    TypeSupport ts(new control::StepTokenPubSubType());
    ts.register_type(participant);
    Topic* t = participant->create_topic(token_topic, ts.get_type_name(), TOPIC_QOS_DEFAULT);
    if (!t) throw TransportError("cannot create the lock-step topic " + token_topic);
    auto lossless = [](auto& q) {
      q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
      q.reliability().kind = RELIABLE_RELIABILITY_QOS;
      q.history().kind = KEEP_ALL_HISTORY_QOS;
      q.resource_limits().max_samples = 256;
      q.resource_limits().max_instances = 1;
      q.resource_limits().max_samples_per_instance = 256;
      q.data_sharing().off();
    };
    DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
    lossless(wq);
    wq.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0.2);
    wq.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
    wq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    wq.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(user_data.begin(), user_data.end()));
    token_writer = pub->create_datawriter(t, wq);
    DataReaderQos rq = DATAREADER_QOS_DEFAULT;
    lossless(rq);
    rq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    rq.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(user_data.begin(), user_data.end()));
    token_reader = sub->create_datareader(t, rq, &token_listener, StatusMask::data_available());
    if (!token_writer || !token_reader) throw TransportError("cannot create the lock-step topic " + token_topic);
  }

  void read_tokens(DataReader& r) {
    control::StepToken c;
    SampleInfo info;
    while (ok(r.take_next_sample(&c, &info))) {
      if (!info.valid_data) continue;
      StepToken t;
      t.round = c.round();
      t.holder = c.holder();
      t.seq = c.seq();
      t.sim_now = c.sim_now();
      t.known = c.known();
      t.ready_head = c.ready_head();
      t.timer_due.assign(c.timer_due().begin(), c.timer_due().end());
      t.timer_node = c.timer_node();
      for (const auto& d : c.deliveries()) t.deliveries.push_back({d.edge(), d.seq(), d.publish()});
      t.stop = c.stop();
      t.exit_code = c.exit_code();
      t.reason = c.reason();
      t.from = c.from();
      std::lock_guard lk(m);
      tokens.emplace(t.round, std::move(t));
      cv.notify_all();
    }
  }

  // One sample from the reader, counted by its writer's sequence number;
  // `in_place` says whether it was handed out in place.
  static AnyMessage take_counted(Reader& rd, bool& in_place) {
    SampleInfo info;
    in_place = false;
    AnyMessage msg =
        rd.in_place ? rd.ops->take_in_place(*rd.r, info, rd.in_place, in_place) : rd.ops->take(*rd.r, info);
    if (msg) {
      std::lock_guard lk(rd.gaps_m);
      rd.gaps.saw(info.sample_identity.writer_guid(), info.sample_identity.sequence_number().to64long());
    }
    return msg;
  }

  void enqueue(Reader& rd) {
    bool in_place = false;  // never in lock-step (reads_in_place)
    while (AnyMessage msg = take_counted(rd, in_place)) {
      std::lock_guard lk(m);
      rd.queued.push_back(std::move(msg));
      cv.notify_all();
    }
  }

  void announce(std::uint32_t state, const std::string& reason = {}) {
    std::lock_guard once(announce_m);
    write_state(state, reason);
  }

  // announce(), then waits up to `wait_s` for every peer to acknowledge it;
  // says on `log` when one has not ("this process's end", "that it gave up").
  void announce_confirmed(std::uint32_t state, const std::string& reason, double wait_s, std::ostream& log,
                          const std::string& what, const std::string& consequence) {
    announce(state, reason);
    if (ctl_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(wait_s)) != ReturnCode_t::RETCODE_OK)
      log << "tipflow run [" + opts.process + "]: " + what + " was not acknowledged by every peer within " +
                 std::to_string(static_cast<int>(wait_s)) + " s" + consequence + "\n"
          << std::flush;
  }

  // Process `p` has said it will send nothing more (finished or gave up).
  // Caller holds m.
  bool has_ended(const std::string& p) const {
    const auto s = states.find(p);
    return s != states.end() && (s->second == control::STATE_FINISHED || s->second == control::STATE_GAVE_UP);
  }

  // Caller holds announce_m.
  void write_state(std::uint32_t state, const std::string& reason = {}) {
    control::ProcessState s;
    s.process(eprosima::fastrtps::fixed_string<64>(opts.process));
    s.state(state);
    s.reason(reason);
    s.incarnation(static_cast<std::uint64_t>(getpid()));
    {
      std::lock_guard lk(m);
      my_state = state;
      matches_changed = false;
      if (state == control::STATE_MATCHED)
        for (const auto& [name, r] : readers)
          for (const auto& [hi, lo] : r.matched) s.matched_writers().push_back(hi), s.matched_writers().push_back(lo);
    }
    if (state == control::STATE_FINISHED)
      for (const auto& [name, w] : writers) {
        const auto [hi, lo] = writer_id(w.w->guid());
        s.written().insert(s.written().end(), {hi, lo, w.written->load()});
      }
    ctl_writer->write(&s);
  }

  // Says MATCHED, with the writers matched now, if this process's state is
  // still `from`: RUNNING for the first time (wait_for_peers), MATCHED for
  // each later change (the announcer). FINISHED or REFUSED, once said, stand.
  void announce_matched_if(std::uint32_t from) {
    std::lock_guard once(announce_m);
    {
      std::lock_guard lk(m);
      if (my_state != from) return;
    }
    write_state(control::STATE_MATCHED);
  }

  // The announcer thread: once this process has said MATCHED, it says it
  // again, with the new list, whenever one of its readers matches or loses
  // a writer (a peer restarted by its supervisor).
  void announce_matches() {
    std::unique_lock lk(m);
    while (true) {
      announce_cv.wait(lk, [&] { return quitting || (matches_changed && my_state == control::STATE_MATCHED); });
      if (quitting) return;
      lk.unlock();
      announce_matched_if(control::STATE_MATCHED);
      lk.lock();
    }
  }

  void read_states(DataReader& r) {
    control::ProcessState s;
    SampleInfo info;
    while (ok(r.take_next_sample(&s, &info)))
      if (info.valid_data) {
        std::lock_guard lk(m);
        const std::string p = s.process().to_string();
        states[p] = s.state();
        reasons[p] = s.reason();
        for (std::size_t k = 0; k + 2 < s.written().size(); k += 3)
          written_by[{s.written()[k], s.written()[k + 1]}] = s.written()[k + 2];
        auto& ids = matched_by[p];
        ids.clear();
        for (std::size_t k = 0; k + 1 < s.matched_writers().size(); k += 2)
          ids.emplace(s.matched_writers()[k], s.matched_writers()[k + 1]);
        cv.notify_all();
      }
  }

  // Called by the reader's listener thread on new data and once by attach();
  // whoever finds a drain running leaves the work to it instead of waiting.
  void drain(Reader& rd) {
    {
      std::lock_guard lk(rd.dm);
      if (!rd.ready) return;  // left in the reader's cache until every target is attached
      if (rd.draining) {
        rd.again = true;
        return;
      }
      rd.draining = true;
    }
    while (true) {
      bool in_place = false;
      while (!rd.closed.load())
        if (AnyMessage msg = take_counted(rd, in_place)) {
          // Only an image that came by data-sharing and lies in place is
          // on the reader's own thread (a reader that fell back to a
          // transport shares its participant's receiving threads).
          t_own_thread = in_place;
          for (auto& d : rd.deliver) d(msg);
          t_own_thread = false;
        } else {
          break;
        }
      std::lock_guard lk(rd.dm);
      if (!rd.again || rd.closed.load()) {
        rd.draining = false;
        rd.drained.notify_all();
        return;
      }
      rd.again = false;
    }
  }

  // --- discovery: type, version and framework checks -------------------

  // Discovery may report endpoints while create() is still adding ours:
  // those are checked once it is done.
  struct Seen {
    std::string topic, type, ud;
    bool is_writer;
  };
  bool created = false;
  std::vector<Seen> pending;

  void check_remote(const std::string& topic_name, const std::string& remote_type, const std::string& remote_ud,
                    bool remote_is_writer) {
    {
      std::lock_guard lk(m);
      if (!created) {
        pending.push_back({topic_name, remote_type, remote_ud, remote_is_writer});
        return;
      }
    }
    std::string mine;
    bool i_write = false;
    if (auto w = writers.find(topic_name); w != writers.end()) mine = w->second.type_name, i_write = true;
    else if (auto r = readers.find(topic_name); r != readers.end()) mine = r->second.type_name;
    else return;
    if (remote_type == mine) return;
    const std::string msg = "refused peer on topic " + topic_name + ": this process '" + opts.process + "' " +
                            (i_write ? "writes " : "reads ") + mine + ", but " + side(remote_ud) + " " +
                            (remote_is_writer ? "writes " : "reads ") + remote_type +
                            " (message type, its version or the framework version differ; the two never match)";
    std::lock_guard lk(m);
    if (refusal.empty()) refusal = msg, refused_process = field(remote_ud, "process");
    cv.notify_all();
  }

  void on_participant_discovery(DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const std::string ud = to_string_ud(info.info.m_userData.data_vec());
    if (field(ud, "graph") != graph_wire_name(graph.decl)) return;
    const std::string process = field(ud, "process");
    const WriterId id = writer_id(info.info.m_guid);
    std::lock_guard lk(m);
    if (info.status == S::DISCOVERED_PARTICIPANT) {
      participants[process].insert(id);
      departed.erase(process);
      return;
    }
    if (info.status != S::REMOVED_PARTICIPANT && info.status != S::DROPPED_PARTICIPANT) return;
    if (auto it = participants.find(process); it != participants.end() && it->second.erase(id) > 0 &&
                                              it->second.empty())
      departed[process] = {Clock::now(), info.status == S::DROPPED_PARTICIPANT};
    if (lost_peer.empty()) lost_peer = process;
    cv.notify_all();
  }

  void on_publisher_discovery(DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    note_token_peer(info.info.topicName().to_string(), to_string_ud(info.info.m_qos.m_userData.data_vec()));
    check_remote(info.info.topicName().to_string(), info.info.typeName().to_string(),
                 to_string_ud(info.info.m_qos.m_userData.data_vec()), true);
  }
  void on_subscriber_discovery(DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using RD = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    if (const std::string ud = to_string_ud(info.info.m_qos.m_userData.data_vec());
        ud.rfind("tipflow;", 0) == 0 && field(ud, "graph") == graph_wire_name(graph.decl)) {
      std::lock_guard lk(m);
      auto& readers_of = tipflow_readers[info.info.topicName().to_string()];
      if (info.status == RD::DISCOVERED_READER) readers_of.insert(field(ud, "process"));
      else if (info.status == RD::REMOVED_READER) readers_of.erase(field(ud, "process"));
    }
    if (info.status != RD::DISCOVERED_READER) return;
    note_token_peer(info.info.topicName().to_string(), to_string_ud(info.info.m_qos.m_userData.data_vec()));
    check_remote(info.info.topicName().to_string(), info.info.typeName().to_string(),
                 to_string_ud(info.info.m_qos.m_userData.data_vec()), false);
  }

  void note_token_peer(const std::string& topic, const std::string& ud) {
    if (token_topic.empty() || topic != token_topic) return;
    std::lock_guard lk(m);
    token_peers.insert(field(ud, "process"));
  }

  // What this process still waits for, on the lock-step token and its
  // writers (readers: unmatched_readers); empty when they have all matched.
  std::vector<std::string> unmatched_token_and_writers() {
    std::vector<std::string> out;
    if (token_writer) {
      PublicationMatchedStatus ws;
      SubscriptionMatchedStatus rs;
      token_writer->get_publication_matched_status(ws);
      token_reader->get_subscription_matched_status(rs);
      std::string unseen;
      {
        std::lock_guard lk(m);
        for (const auto& p : all_processes)
          if (p != opts.process && !token_peers.count(p)) unseen += (unseen.empty() ? "'" : ", '") + p + "'";
      }
      // The counts include this process's own writer and reader.
      const int others = static_cast<int>(all_processes.size()) - 1;
      if (!unseen.empty() || ws.current_count < others || rs.current_count < others)
        out.push_back("process " + (unseen.empty() ? std::string("(all seen)") : unseen) + " (the lock-step token, " +
                      token_topic + ")");
    }
    for (auto& [name, w] : writers) {
      PublicationMatchedStatus st;
      w.w->get_publication_matched_status(st);
      if (st.current_count < static_cast<int>(w.peers.size())) {
        std::string ps;
        for (const auto& p : w.peers) ps += (ps.empty() ? "" : ", ") + ("'" + p + "'");
        out.push_back("process " + ps + " (reader of " + name + ", " + std::to_string(st.current_count) + " of " +
                      std::to_string(w.peers.size()) + " matched)");
      }
    }
    return out;
  }

  // The writers this process's readers still wait for; empty when every
  // reader has matched its writer, which is what the processes writing to
  // this one wait for (readers_not_matched). It is announced before this
  // process's own writers have matched, so that a chain of processes does
  // not wait hop by hop. From the listener's record of the matches, the one
  // MATCHED announces (asking the reader for its status would reset the
  // change the listener reads).
  std::vector<std::string> unmatched_readers() {
    std::vector<std::string> out;
    std::lock_guard lk(m);
    for (const auto& [name, r] : readers)
      if (r.matched.empty()) out.push_back("process '" + r.peer + "' (writer of " + name + ")");
    return out;
  }

  // The graph's processes reading this one's topics (tipflow ones, seen in
  // discovery) that have not yet said that their reader matched this very
  // writer; caller holds m. Our writer matching their reader does not mean
  // their reader has matched our writer: until it has, what we write never
  // reaches it (volatile edges), and the first messages of a live run were
  // lost. The writer's GUID is compared, not the process's name: after the
  // supervisor restarts this process, a reader's MATCHED from before names
  // the old incarnation's writer, and the new one waits for its own.
  std::vector<std::string> readers_not_matched() const {
    std::vector<std::string> out;
    for (const auto& [name, w] : writers) {
      const auto t = tipflow_readers.find(name);
      if (t == tipflow_readers.end()) continue;
      const WriterId mine = writer_id(w.w->guid());
      for (const auto& p : t->second) {
        if (!w.peers.count(p)) continue;  // not a reader the graph gives this topic (another run of the graph)
        if (has_ended(p)) continue;
        const auto s = states.find(p);
        const auto ids = matched_by.find(p);
        if (s == states.end() || s->second != control::STATE_MATCHED || ids == matched_by.end() || !ids->second.count(mine))
          out.push_back("process '" + p + "' (its reader of " + name + " to match this writer)");
      }
    }
    return out;
  }

  ~Impl() override {
    if (announcer.joinable()) {
      {
        std::lock_guard lk(m);
        quitting = true;
      }
      announce_cv.notify_all();
      announcer.join();
    }
    if (!participant) return;
    participant->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

DdsBridge::DdsBridge(const ResolvedGraph& graph, BridgeOptions opts) : impl_(std::make_unique<Impl>(this, graph, std::move(opts))) {
  impl_->create();
}

DdsBridge::~DdsBridge() = default;

void DdsBridge::send(const ConnectionDecl& edge, const AnyMessage& m) {
  Impl::Writer* wp = nullptr;
  if (auto f = impl_->writer_of_edge.find(&edge); f != impl_->writer_of_edge.end()) {
    wp = f->second;
    if (!wp) return;  // another edge of the same output writes the topic
  } else {
    // An edge object that is not the graph's own: find it by name.
    auto it = impl_->writers.find(edge_wire(impl_->graph, impl_->opts.config, edge).topic);
    if (it == impl_->writers.end()) return;
    wp = &it->second;
    // One topic serves every remote reader of this output: write it once.
    if (wp->primary_to.component != edge.to.component || wp->primary_to.port != edge.to.port) return;
  }
  auto& w = *wp;
  if (m.type != w.ops->name)
    throw TransportError("message of type " + std::string(m.type) + " sent on " + topic_name(impl_->graph.decl, edge.from));
  // A lock-step writer waits (in steps of max_blocking_time) while its reader catches up.
  while (!w.ops->write(*w.w, m))
    if (!impl_->opts.lockstep || stop_.load()) return;
  w.written->fetch_add(1, std::memory_order_relaxed);
}

LoanAny DdsBridge::loan(const std::vector<const ConnectionDecl*>& edges, std::string_view type) {
  Impl::Writer* w = nullptr;
  for (const ConnectionDecl* e : edges) {
    const auto f = impl_->writer_of_edge.find(e);
    if (f == impl_->writer_of_edge.end()) return {};  // not one of the graph's own edges
    if (!f->second) continue;                         // its topic is written by another of these edges
    if (w) return {};                                 // a second topic: each needs its own copy
    w = f->second;
  }
  if (!w || !w->loanable || w->ops->name != type) return {};
  using Init = DataWriter::LoanInitializationKind;
  void* sample = nullptr;
  const auto init = w->ops->clear_loan ? Init::NO_LOAN_INITIALIZATION : Init::CONSTRUCTED_LOAN_INITIALIZATION;
  if (!ok(w->w->loan_sample(sample, init))) return {};  // the pool is lent out: a heap message instead
  if (w->ops->clear_loan) w->ops->clear_loan(sample);
  LoanAny a;
  a.sample = sample;
  // After a write that failed (a full reliable history) the sample is still
  // ours and goes back, as an unpublished one does; the message is lost as
  // a failed send() loses it.
  a.finish = [dw = w->w, written = w->written, sample](bool publish) mutable {
    if (!publish || !dw->write(sample)) dw->discard_loan(sample);
    else written->fetch_add(1, std::memory_order_relaxed);
  };
  return a;
}

void DdsBridge::attach(const ConnectionDecl& edge, std::function<void(AnyMessage)> deliver) {
  auto it = impl_->readers.find(edge_wire(impl_->graph, impl_->opts.config, edge).topic);
  if (it == impl_->readers.end()) throw TransportError("no DDS reader for the edge at " + to_string(edge.where));
  auto& r = it->second;
  bool ready;
  {
    std::lock_guard lk(r.dm);
    r.closed.store(false);  // a bridge detached from one executor may serve the next
    r.deliver.push_back(std::move(deliver));
    ready = r.ready = static_cast<int>(r.deliver.size()) >= r.local_targets;
  }
  if (ready) impl_->drain(r);  // what arrived before the last target attached
}

int in_place_hold(int depth) { return std::max(1, depth) + 4; }

bool DdsBridge::on_own_thread_now() const { return t_own_thread; }

bool DdsBridge::delivers_on_own_thread(const ConnectionDecl& edge) const {
  const auto it = impl_->readers.find(edge_wire(impl_->graph, impl_->opts.config, edge).topic);
  // Fast DDS gives each data-sharing reader a listener thread of its own
  // (settle_in_place left `in_place` only on readers with one local
  // target); a delivery that came by a transport instead is on a thread
  // shared with every other reader, and says so (on_own_thread_now).
  return it != impl_->readers.end() && it->second.in_place;
}

void DdsBridge::detach() {
  for (auto& [name, r] : impl_->readers) {
    std::unique_lock lk(r.dm);
    r.closed.store(true);
    r.ready = false;  // a later drain() returns at once; the samples stay in the reader's cache
    r.drained.wait(lk, [&] { return !r.draining; });
    r.deliver.clear();
  }
}

bool DdsBridge::wait_for_peers(std::ostream& log) {
  const auto t0 = Clock::now();
  auto next_report = t0 + std::chrono::milliseconds(500);
  std::unique_lock lk(impl_->m);
  while (true) {
    if (!impl_->refusal.empty()) {
      log << "tipflow: " + impl_->refusal + "\n" << std::flush;
      return false;
    }
    if (stop_.load()) return false;
    lk.unlock();
    auto miss = impl_->unmatched_token_and_writers();
    const auto unread = impl_->unmatched_readers();
    if (unread.empty()) impl_->announce_matched_if(control::STATE_RUNNING);
    miss.insert(miss.end(), unread.begin(), unread.end());
    lk.lock();
    if (miss.empty()) miss = impl_->readers_not_matched();
    if (miss.empty()) return true;
    const auto now = Clock::now();
    const double waited = std::chrono::duration<double>(now - t0).count();
    if (impl_->opts.config.peer_timeout_s > 0 && waited > impl_->opts.config.peer_timeout_s) {
      std::ostringstream out;  // one write: the processes share one stderr
      out << "tipflow: process '" << impl_->opts.process << "': gave up after " << waited << " s waiting for";
      for (const auto& s : miss) out << "\n  " << s;
      log << out.str() + "\n" << std::flush;
      return false;
    }
    if (now >= next_report) {
      std::ostringstream out;
      out << "tipflow: process '" << impl_->opts.process << "' is waiting for its peers:";
      for (const auto& s : miss) out << "\n  " << s;
      log << out.str() + "\n" << std::flush;
      next_report = now + std::chrono::seconds(5);
    }
    impl_->cv.wait_for(lk, std::chrono::milliseconds(20));
  }
}

// The end is waited for 2 s. In a loaded CI run the recorder, thawed
// after a freeze, lost the relay's FINISHED in its full shared-memory
// port, and the relay left before Fast DDS's 3 s heartbeat could repair
// it (the recorder then waited for ever): the control writer's heartbeat
// is 100 ms now (create_control). Longer would hold every process that
// ends while a peer is frozen or stopped.
// The same wait serves a process that gives up.
constexpr double kEndAckS = 2.0;

void DdsBridge::finish(std::ostream& log) {
  constexpr double kDataAckS = 10.0;
  const std::string who = "tipflow run [" + impl_->opts.process + "]: ";
  for (auto& [name, w] : impl_->writers)
    if (w.w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(kDataAckS)) != ReturnCode_t::RETCODE_OK)
      log << who + "the DDS writer of " + name + " was not acknowledged by every reader within " +
                 std::to_string(static_cast<int>(kDataAckS)) +
                 " s: a reader still running may not have what it wrote last\n"
          << std::flush;
  impl_->announce_confirmed(control::STATE_FINISHED, {}, kEndAckS, log, "this process's end",
                            ": a peer that missed it sees this process go without finishing, and waits for it up to "
                            "transport.peer_timeout");
}

void DdsBridge::stop(bool peer_died) {
  if (peer_died) peer_died_.store(true);
  stop_.store(true);
  { std::lock_guard lk(impl_->m); }
  impl_->cv.notify_all();
}

void DdsBridge::linger_after_refusal(double max_s) {
  impl_->announce(control::STATE_REFUSED);
  std::unique_lock lk(impl_->m);
  impl_->cv.wait_for(lk, std::chrono::duration<double>(max_s), [&] {
    auto it = impl_->states.find(impl_->refused_process);
    return stop_.load() || (it != impl_->states.end() && it->second == control::STATE_REFUSED);
  });
  lk.unlock();
  // Ours must reach the peer before this participant goes away.
  impl_->ctl_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1.0));
}

std::string DdsBridge::refusal() const {
  std::lock_guard lk(impl_->m);
  return impl_->refusal;
}

bool DdsBridge::upstreams_finished() const {
  std::lock_guard lk(impl_->m);
  for (const auto& [name, r] : impl_->readers) {
    auto it = impl_->states.find(r.peer);
    if (it == impl_->states.end() || it->second != control::STATE_FINISHED) return false;
  }
  return true;
}

void DdsBridge::give_up(const std::string& reason, std::ostream& log) {
  impl_->announce_confirmed(control::STATE_GAVE_UP, reason, kEndAckS, log, "that it gave up", "");
}

std::optional<GaveUp> DdsBridge::upstream_gave_up() const {
  std::lock_guard lk(impl_->m);
  for (const auto& [name, r] : impl_->readers)
    if (auto st = impl_->states.find(r.peer); st != impl_->states.end() && st->second == control::STATE_GAVE_UP) {
      const auto why = impl_->reasons.find(r.peer);
      return GaveUp{r.peer, why == impl_->reasons.end() ? std::string() : why->second};
    }
  return std::nullopt;
}

std::vector<GoneUpstream> DdsBridge::upstreams_gone() const {
  std::lock_guard lk(impl_->m);
  std::vector<GoneUpstream> out;
  std::set<std::string> seen;
  const auto now = Clock::now();
  for (const auto& [name, r] : impl_->readers) {
    if (!seen.insert(r.peer).second) continue;
    if (impl_->has_ended(r.peer)) continue;
    const auto d = impl_->departed.find(r.peer);
    if (d == impl_->departed.end()) continue;
    out.push_back({r.peer, d->second.lease_expired, std::chrono::duration<double>(now - d->second.when).count()});
  }
  return out;
}

bool DdsBridge::has_remote_inputs() const { return !impl_->readers.empty(); }

bool DdsBridge::lockstep() const { return impl_->opts.lockstep; }

void DdsBridge::pass_token(const StepToken& t) {
  control::StepToken c;
  c.round(t.round);
  c.holder(t.holder);
  c.seq(t.seq);
  c.sim_now(t.sim_now);
  c.known(t.known);
  c.ready_head(t.ready_head);
  c.timer_due(std::vector<std::int64_t>(t.timer_due.begin(), t.timer_due.end()));
  c.timer_node(t.timer_node);
  for (const auto& d : t.deliveries) {
    control::Delivery x;
    x.edge(d.edge);
    x.seq(d.seq);
    x.publish(d.publish);
    c.deliveries().push_back(x);
  }
  c.stop(t.stop);
  c.exit_code(t.exit_code);
  c.reason(t.reason);
  c.from(t.from);
  // Lossless: waits (in steps of max_blocking_time) while a reader catches up.
  while (!impl_->token_writer->write(&c))
    if (stop_.load()) return;
  // The last token must reach every process before this one goes away.
  if (t.stop && !peer_died_.load()) impl_->token_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5.0));
}

bool DdsBridge::next_token(std::uint64_t round, StepToken& out, std::string& why) {
  std::unique_lock lk(impl_->m);
  while (true) {
    while (!impl_->tokens.empty() && impl_->tokens.begin()->first < round) impl_->tokens.erase(impl_->tokens.begin());
    if (auto it = impl_->tokens.find(round); it != impl_->tokens.end()) {
      out = std::move(it->second);
      impl_->tokens.erase(it);
      return true;
    }
    if (stop_.load()) return false;
    if (!impl_->lost_peer.empty()) {
      why = "process '" + impl_->lost_peer + "' left during the lock-step run (round " + std::to_string(round) + ")";
      return false;
    }
    if (!impl_->refusal.empty()) {
      why = impl_->refusal;
      return false;
    }
    impl_->cv.wait_for(lk, std::chrono::milliseconds(100));
  }
}

AnyMessage DdsBridge::take(const ConnectionDecl& edge, std::uint64_t publish_key, std::string& why) {
  const auto it = impl_->reader_of_edge.find(&edge);
  if (it == impl_->reader_of_edge.end()) {
    why = "no DDS reader for the edge at " + to_string(edge.where);
    return {};
  }
  auto& r = *it->second;
  std::unique_lock lk(impl_->m);
  // The edges of one publish that share this topic share its one sample.
  if (r.last_key == publish_key) return r.last;
  while (r.queued.empty()) {
    if (stop_.load()) return {};
    if (!impl_->lost_peer.empty()) {
      why = "process '" + impl_->lost_peer + "' left";
      return {};
    }
    impl_->cv.wait_for(lk, std::chrono::milliseconds(100));
  }
  r.last = std::move(r.queued.front());
  r.queued.pop_front();
  r.last_key = publish_key;
  return r.last;
}

std::vector<ReaderTally> DdsBridge::reader_tallies() const {
  std::vector<ReaderTally> out;
  std::map<WriterId, std::uint64_t> written;
  {
    std::lock_guard lk(impl_->m);
    written = impl_->written_by;
  }
  for (auto& [name, r] : impl_->readers) {
    std::lock_guard lk(r.gaps_m);
    const auto after = r.gaps.after_last([&](const eprosima::fastrtps::rtps::GUID_t& g) {
      const auto it = written.find(writer_id(g));
      return it == written.end() ? std::uint64_t{0} : it->second;
    });
    out.push_back({name, r.peer, r.depth, r.gaps.taken(), r.gaps.missing(), r.gaps.before_first(), r.gaps.writers(),
                   after, r.in_place ? r.in_place->in_place() : 0, r.in_place ? r.in_place->overwritten() : 0});
  }
  return out;
}

std::vector<RemoteEdgeInfo> DdsBridge::edges() const {
  std::vector<RemoteEdgeInfo> out;
  for (const auto& [name, w] : impl_->writers)
    for (const auto& p : w.peers) out.push_back({name, w.type_name, p, true});
  for (const auto& [name, r] : impl_->readers) out.push_back({name, r.type_name, r.peer, false});
  return out;
}

}  // namespace tipflow::transport
