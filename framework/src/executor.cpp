#include "tipflow/framework/executor.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

namespace tipflow {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::int64_t kNever = INT64_MAX;

struct Node;

struct Target {
  Node* node;
  int port;
};

struct InputPort {
  const PortSpec* spec = nullptr;
  int depth = 4;
  QueuePolicy policy = QueuePolicy::DropOldest;
  int group = -1;               // index into Node::groups, or -1
  std::deque<std::pair<std::uint64_t, AnyMessage>> queue;  // (arrival number, message)
  AnyMessage latest;            // last consumed (trigger) or received (latched)
  bool connected = false;
};

// Where one output's messages go, in the graph's connection order (the
// order one process delivers them in, which lock-step keeps across processes).
struct Route {
  Node* node = nullptr;                   // a local input, or
  int port = -1;
  const ConnectionDecl* remote = nullptr;  // an edge into another process
  std::uint32_t edge = 0;                 // index in the graph's connections
  int process = -1;                       // the remote target's process index
  bool wakes = true;                      // the remote input can make its component ready (not latched)
};

struct OutputPort {
  const PortSpec* spec = nullptr;
  std::vector<Route> routes;
  // Gathered from the routes when wiring, for loan() on every message:
  bool local_reader = false;                       // a route into this process
  std::vector<const ConnectionDecl*> remote_edges;  // the remote routes' edges, in order
};

struct SyncGroup {
  std::string name;
  std::vector<int> ports;
  std::int64_t tolerance_ns = 0;
};

// What one activation consumes.
struct Event {
  enum Kind { None, Port, Group, Timer } kind = None;
  int index = -1;
};

}  // namespace


namespace {

class NodeContext final : public Context {
 public:
  NodeContext(Executor::Impl* ex, Node* node) : ex_(ex), node_(node) {}
  bool fired(std::string_view port) const override;
  bool timer_fired() const override;
  bool connected(std::string_view port) const override;
  std::int64_t now_ns() const override;
  bool deterministic() const override;
  void end_of_stream() override;
  void request_stop(std::string reason, int exit_code) override;
  const std::string& name() const override;
  void info(std::string_view text) override;
  void warn(std::string_view text) override;

 protected:
  const AnyMessage& input_any(std::string_view port) const override;
  void publish_any(std::string_view port, AnyMessage m) override;
  LoanAny loan_any(std::string_view port, std::string_view type) override;
  void publish_loan(std::string_view port, LoanAny a) override;

 private:
  Executor::Impl* ex_;
  Node* node_;
};

struct Node {
  const ResolvedComponent* rc = nullptr;
  std::string name;
  ComponentPtr component;
  std::unique_ptr<NodeContext> ctx;
  std::vector<InputPort> inputs;
  std::vector<OutputPort> outputs;
  std::vector<SyncGroup> groups;
  std::vector<AnyMessage> view;  // what input() sees during an activation
  std::vector<bool> fired;       // per input port, this activation
  bool timer_fired = false;
  ErrorPolicy on_error = ErrorPolicy::Stop;
  int max_restarts = 3;

  // Timer (sources): period in ns, next due time on the graph clock.
  std::int64_t period_ns = 0;
  std::int64_t next_due = kNever;
  bool timer_active = false;
  bool timer_pending = false;
  std::uint64_t timer_arrival = 0;

  std::mutex m;
  bool scheduled = false;
  bool dead = false;             // failed for good
  ComponentStats stats;
  std::uint64_t last_activations = 0;

  int input_index(std::string_view port) const {
    for (std::size_t i = 0; i < inputs.size(); ++i)
      if (inputs[i].spec->name == port) return static_cast<int>(i);
    return -1;
  }
  int output_index(std::string_view port) const {
    for (std::size_t i = 0; i < outputs.size(); ++i)
      if (outputs[i].spec->name == port) return static_cast<int>(i);
    return -1;
  }
};

}  // namespace

struct Executor::Impl {
  const ResolvedGraph& graph;
  const Registry& registry;
  RunOptions opts;
  EdgeBridge* bridge;
  std::vector<std::unique_ptr<Node>> nodes;
  bool has_remote_inputs = false;

  std::mutex ready_m;
  std::condition_variable ready_cv;
  // (arrival number when queued, node): queued in that order, so the front
  // is always the oldest; lock-step compares fronts across processes.
  std::deque<std::pair<std::uint64_t, Node*>> ready;
  std::atomic<int> in_flight{0};
  std::atomic<std::uint64_t> arrivals{0};
  // deliver_here: open while the threaded run lasts, and how many reader
  // threads are running a node meanwhile.
  std::mutex here_m;
  std::condition_variable here_cv;
  bool here_open = false;
  int here_running = 0;

  std::mutex timer_m;
  std::condition_variable timer_cv;
  std::mutex main_m;               // the supervising thread waits here
  std::condition_variable main_cv;

  std::atomic<bool> stopping{false};
  // request_stop_when_idle: the supervisor, at its next 50 ms check, ends
  // the run once nothing is in flight; the reason under result_m.
  std::atomic<bool> stop_when_idle{false};
  std::string idle_reason;
  std::mutex result_m;
  RunResult result;

  std::int64_t sim_now = 0;
  Clock::time_point t0;

  // Lock-step across processes (bridge->lockstep()).
  std::vector<std::string> processes;     // graph order of first appearance
  int me = -1;                            // this process's index
  bool holding = false;                   // this process holds the token
  StepToken token;                        // valid while holding
  std::uint32_t publishes = 0;            // this turn's publish counter
  std::map<std::uint32_t, Target> remote_in;  // edge index -> local input
  std::mutex log_m;

  Impl(const ResolvedGraph& g, const Registry& r, RunOptions o, EdgeBridge* b)
      : graph(g), registry(r), opts(std::move(o)), bridge(b) {}

  static std::string effective_process(const ComponentDecl& d) { return d.process.empty() ? "main" : d.process; }
  bool is_local(const ComponentDecl& d) const { return opts.process.empty() || effective_process(d) == opts.process; }

  Node* node_named(const std::string& name) {
    for (auto& n : nodes)
      if (n->name == name) return n.get();
    return nullptr;
  }

  void build() {
    for (const auto& rc : graph.components) {
      if (!is_local(*rc.decl)) continue;
      auto n = std::make_unique<Node>();
      n->rc = &rc;
      n->name = rc.decl->name;
      n->stats.name = n->name;
      n->stats.type = rc.decl->type;
      n->on_error = rc.decl->on_error.value_or(graph.decl.on_error);
      n->max_restarts = graph.decl.max_restarts;
      for (const auto& p : rc.type->spec.ports()) {
        if (p.is_input) {
          InputPort in;
          in.spec = &p;
          if (!p.sync_group.empty()) {
            auto g = std::find_if(n->groups.begin(), n->groups.end(), [&](const SyncGroup& s) { return s.name == p.sync_group; });
            if (g == n->groups.end()) g = n->groups.insert(n->groups.end(), SyncGroup{p.sync_group, {}, 0});
            in.group = static_cast<int>(g - n->groups.begin());
          }
          n->inputs.push_back(std::move(in));
        } else {
          OutputPort out;
          out.spec = &p;
          n->outputs.push_back(std::move(out));
        }
      }
      n->view.resize(n->inputs.size());
      n->fired.resize(n->inputs.size());
      n->ctx = std::make_unique<NodeContext>(this, n.get());
      nodes.push_back(std::move(n));
    }
    for (const auto& c : graph.decl.components)
      if (std::find(processes.begin(), processes.end(), effective_process(c)) == processes.end())
        processes.push_back(effective_process(c));
    me = static_cast<int>(std::find(processes.begin(), processes.end(), opts.process.empty() ? "main" : opts.process) -
                          processes.begin());
    for (const auto& e : graph.decl.connections) wire(e);
    for (auto& n : nodes)
      for (std::size_t i = 0; i < n->inputs.size(); ++i) {
        auto& in = n->inputs[i];
        // A sync group pairs only the ports that are connected.
        if (in.group >= 0 && in.connected) {
          auto& g = n->groups[in.group];
          g.ports.push_back(static_cast<int>(i));
          g.tolerance_ns = std::max(g.tolerance_ns, in.spec->sync_tolerance_ns);
        }
      }
  }

  void wire(const ConnectionDecl& e) {
    Node* from = node_named(e.from.component);
    Node* to = node_named(e.to.component);
    if (to) {
      const int ip = to->input_index(e.to.port);
      auto& in = to->inputs[ip];
      in.connected = true;
      in.depth = e.depth;
      in.policy = e.policy;
      if (!from && bridge) {
        has_remote_inputs = true;
        if (bridge->lockstep()) remote_in[edge_index(e)] = {to, ip};
        else if (!opts.deterministic && e.policy == QueuePolicy::DropOldest && bridge->delivers_on_own_thread(e))
          bridge->attach(e, [this, to, ip](AnyMessage m) { deliver_here(to, ip, std::move(m)); });
        else
          bridge->attach(e, [this, to, ip](AnyMessage m) { deliver(to, ip, std::move(m)); });
      }
    }
    if (from) {
      auto& out = from->outputs[from->output_index(e.from.port)];
      if (to) {
        out.routes.push_back({to, to->input_index(e.to.port), nullptr, edge_index(e), me});
        out.local_reader = true;
      } else if (bridge) {
        out.routes.push_back({nullptr, -1, &e, edge_index(e), process_index(e.to.component), input_wakes(e.to)});
        out.remote_edges.push_back(&e);
      }
    }
  }

  bool input_wakes(const Endpoint& to) const {
    if (const ResolvedComponent* rc = graph.find(to.component))
      for (const auto& p : rc->type->spec.ports())
        if (p.is_input && p.name == to.port) return p.trigger || !p.sync_group.empty();
    return true;
  }

  std::uint32_t edge_index(const ConnectionDecl& e) const {
    return static_cast<std::uint32_t>(&e - graph.decl.connections.data());
  }
  int process_index(const std::string& component) const {
    for (const auto& c : graph.decl.components)
      if (c.name == component)
        return static_cast<int>(std::find(processes.begin(), processes.end(), effective_process(c)) - processes.begin());
    return -1;
  }

  std::int64_t now_ns() const {
    if (opts.deterministic) return sim_now;
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
  }

  // One write per line, so that the lines of processes sharing a terminal do not interleave.
  void log(const Node* n, std::string_view level, std::string_view text) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "[%.3fs] ", to_seconds(now_ns()));
    std::string line = (opts.status_line ? "\r\033[K" : "") + std::string(stamp) + (n ? n->name : "tipflow") + ": ";
    line.append(level).append(text).push_back('\n');
    std::lock_guard lk(log_m);
    std::cerr << line << std::flush;
  }

  // --- delivery and scheduling ----------------------------------------

  static bool group_complete(const Node& n, const SyncGroup& g) {
    if (g.ports.empty()) return false;
    for (int p : g.ports)
      if (n.inputs[p].queue.empty()) return false;
    return true;
  }

  // Drops unpaired messages so that the heads of a group's queues share a
  // stamp (within tolerance); returns true when they do.
  static bool align_group(Node& n, SyncGroup& g) {
    while (group_complete(n, g)) {
      std::int64_t newest = INT64_MIN;
      for (int p : g.ports) newest = std::max(newest, n.inputs[p].queue.front().second.stamp_ns);
      bool aligned = true;
      for (int p : g.ports) {
        auto& q = n.inputs[p].queue;
        if (q.front().second.stamp_ns < newest - g.tolerance_ns) {
          q.pop_front();
          ++n.stats.dropped;
          aligned = false;
        }
      }
      if (aligned) return true;
    }
    return false;
  }

  // The next event, oldest arrival first; caller holds n.m.
  static Event select_event(Node& n) {
    Event best;
    std::uint64_t best_arrival = UINT64_MAX;
    if (n.timer_pending) {
      best = {Event::Timer, -1};
      best_arrival = n.timer_arrival;
    }
    for (std::size_t i = 0; i < n.inputs.size(); ++i) {
      const auto& in = n.inputs[i];
      if (in.group >= 0 || !in.spec->trigger || in.queue.empty()) continue;
      if (in.queue.front().first < best_arrival) {
        best = {Event::Port, static_cast<int>(i)};
        best_arrival = in.queue.front().first;
      }
    }
    for (std::size_t g = 0; g < n.groups.size(); ++g) {
      if (!align_group(n, n.groups[g])) continue;
      std::uint64_t arrival = 0;
      for (int p : n.groups[g].ports) arrival = std::max(arrival, n.inputs[p].queue.front().first);
      if (arrival < best_arrival) {
        best = {Event::Group, static_cast<int>(g)};
        best_arrival = arrival;
      }
    }
    return best;
  }

  static bool has_event(Node& n) { return select_event(n).kind != Event::None; }

  // Marks an idle node that has an event as running or about to: whoever
  // claims it runs it (a worker, via the ready queue, or deliver_here).
  // Caller holds n.m.
  bool claim_locked(Node& n) {
    if (n.scheduled || n.dead || !has_event(n)) return false;
    n.scheduled = true;
    in_flight.fetch_add(1);
    return true;
  }

  void schedule_locked(Node& n, std::uint64_t key) {
    if (!claim_locked(n)) return;
    {
      std::lock_guard lk(ready_m);
      ready.emplace_back(key, &n);
    }
    if (!opts.deterministic) ready_cv.notify_one();
  }

  void deliver(Node* n, int port, AnyMessage m) { deliver_as(n, port, std::move(m), arrivals.fetch_add(1)); }

  // Delivers with a given arrival number (lock-step: the sender's).
  void deliver_as(Node* n, int port, AnyMessage m, std::uint64_t arrival) {
    std::lock_guard lk(n->m);
    if (enqueue_locked(*n, port, std::move(m), arrival)) schedule_locked(*n, arrival);
  }

  // Puts a message on an input; true when it may wake the node (a trigger
  // or a sync group's port). Caller holds n.m.
  static bool enqueue_locked(Node& n, int port, AnyMessage m, std::uint64_t arrival) {
    auto& in = n.inputs[port];
    if (!in.spec->trigger && in.group < 0) {
      in.latest = std::move(m);
      return false;
    }
    if (static_cast<int>(in.queue.size()) >= in.depth) {
      ++n.stats.dropped;
      if (in.policy == QueuePolicy::DropNewest) return false;
      in.queue.pop_front();
    }
    in.queue.emplace_back(arrival, std::move(m));
    return true;
  }

  // A remote input whose reader has a thread of its own (threaded runs,
  // EdgeBridge::delivers_on_own_thread): when the node is idle, that thread
  // runs it at once. Waking a worker instead costs 60-100 us on a machine
  // of two cores (docs/performance.md) -- more than the transport itself.
  // While it runs, the next images wait in the writer's shared history
  // (data-sharing), which like the input's queue (DropOldest) keeps the
  // newest `depth`; those it replaces are counted by the reader as missing,
  // not by the node as dropped. A node already scheduled or running takes
  // the message from its queue as usual.
  void deliver_here(Node* n, int port, AnyMessage m) {
    bool open = false;
    if (bridge->on_own_thread_now()) {
      std::lock_guard lk(here_m);
      if ((open = here_open)) ++here_running;
    }
    if (!open) return deliver(n, port, std::move(m));
    // Counted out however run_one ends (close_here waits for the count).
    struct Running {
      Impl& ex;
      ~Running() {
        std::lock_guard lk(ex.here_m);
        if (--ex.here_running == 0) ex.here_cv.notify_all();
      }
    } running{*this};
    const std::uint64_t arrival = arrivals.fetch_add(1);
    bool mine = false;
    {
      std::lock_guard lk(n->m);
      mine = enqueue_locked(*n, port, std::move(m), arrival) && claim_locked(*n);
    }
    if (mine) run_one(*n);
  }

  // Ends deliver_here's runs before the workers end: the nodes are stopped
  // after run_threaded() returns, and no reader thread may run one then.
  void close_here() {
    std::unique_lock lk(here_m);
    here_open = false;
    here_cv.wait(lk, [&] { return here_running == 0; });
  }

  OutputPort& declared_output(Node* n, std::string_view port, const char* verb) {
    const int op = n->output_index(port);
    if (op < 0)
      throw std::logic_error("component '" + n->name + "' " + verb + " on undeclared output '" + std::string(port) + "'");
    return n->outputs[op];
  }

  OutputPort& checked_output(Node* n, std::string_view port, std::string_view type, const char* verb) {
    auto& out = declared_output(n, port, verb);
    if (type != out.spec->type)
      throw std::logic_error("component '" + n->name + "' " + verb + " " + std::string(type) + " on output '" +
                             std::string(port) + "', declared as " + out.spec->type);
    return out;
  }

  // The transport's buffer when every reader of the output is in another
  // process (a local reader needs a heap message it can keep) and the run is
  // not lock-step (whose publishes the token numbers, one path for all).
  LoanAny loan(Node* n, std::string_view port, std::string_view type) {
    auto& out = checked_output(n, port, type, "asked for a loan");
    if (!bridge || bridge->lockstep() || out.local_reader || out.remote_edges.empty()) return {};
    LoanAny a = bridge->loan(out.remote_edges, type);
    a.origin = &out;
    return a;
  }

  void publish_loan(Node* n, std::string_view port, LoanAny a) {
    OutputPort* out = nullptr;
    try {
      out = &declared_output(n, port, "published");
    } catch (...) {
      a.finish(false);
      throw;
    }
    if (a.origin != out) {
      a.finish(false);
      throw std::logic_error("component '" + n->name + "' published on output '" + std::string(port) +
                             "' a message loaned for another output");
    }
    ++n->stats.published;
    a.finish(true);
  }

  void publish(Node* n, std::string_view port, AnyMessage m) {
    auto& out = checked_output(n, port, m.type, "published");
    ++n->stats.published;
    // Lock-step numbers the holder's publishes: the edges of one publish on
    // one topic share one sample. (Threaded runs never hold the token.)
    const std::uint32_t publish = holding ? publishes++ : 0;
    for (const auto& r : out.routes) {
      if (r.node) {
        deliver(r.node, r.port, m);
        continue;
      }
      // Lock-step: the receiving process delivers it with this arrival
      // number when it reads the token; its next ready node is now at most that.
      if (holding) {
        const std::uint64_t seq = arrivals.fetch_add(1);
        token.deliveries.push_back({r.edge, seq, publish});
        if (r.wakes) token.ready_head[r.process] = std::min(token.ready_head[r.process], seq);
      }
      bridge->send(*r.remote, m);
    }
  }

  // --- running a node ---------------------------------------------------

  void run_one(Node& n) {
    Event ev;
    {
      std::lock_guard lk(n.m);
      ev = select_event(n);
      std::fill(n.fired.begin(), n.fired.end(), false);
      n.timer_fired = false;
      switch (ev.kind) {
        case Event::Timer:
          n.timer_pending = false;
          n.timer_fired = true;
          break;
        case Event::Port: consume(n, ev.index); break;
        case Event::Group:
          for (int p : n.groups[ev.index].ports) consume(n, p);
          break;
        case Event::None: break;
      }
      for (std::size_t i = 0; i < n.inputs.size(); ++i) n.view[i] = n.inputs[i].latest;
    }
    if (ev.kind != Event::None && !stopping.load()) {
      ++n.stats.activations;
      guarded(n, "process()", [&] { n.component->process(*n.ctx); });
    }
    std::lock_guard lk(n.m);
    n.scheduled = false;
    // Only lock-step compares queue positions across processes; elsewhere the
    // ready queue's order is its key and no arrival number is spent. The
    // node is scheduled again before this run is counted out, so that
    // in_flight never reads 0 while it still has an event (the supervisor's
    // idle checks).
    schedule_locked(n, holding ? arrivals.fetch_add(1) : 0);
    in_flight.fetch_sub(1);
  }

  static void consume(Node& n, int port) {
    auto& in = n.inputs[port];
    in.latest = std::move(in.queue.front().second);
    in.queue.pop_front();
    n.fired[port] = true;
  }

  template <class F>
  bool guarded(Node& n, const char* phase, F&& f) {
    try {
      f();
      return true;
    } catch (const std::exception& e) {
      fail(n, phase, e.what());
    } catch (...) {
      fail(n, phase, "an exception that is not a std::exception");
    }
    return false;
  }

  void fail(Node& n, const char* phase, const std::string& what) {
    ++n.stats.failures;
    const std::string msg = "component '" + n.name + "' (" + n.rc->decl->type + ") failed in " + phase + ": " + what;
    const bool in_process = std::string_view(phase) == "process()";
    if (in_process && n.on_error == ErrorPolicy::Restart && n.stats.restarts < static_cast<std::uint64_t>(n.max_restarts)) {
      log(&n, "error: ", msg + "; restarting it (" + std::to_string(n.stats.restarts + 1) + " of " +
                             std::to_string(n.max_restarts) + ")");
      restart(n);
      return;
    }
    log(&n, "error: ", msg);
    n.dead = true;
    stop_run(msg, 1);
  }

  void restart(Node& n) {
    ++n.stats.restarts;
    try {
      n.component->stop(*n.ctx);
    } catch (...) {
    }
    n.component = registry.create(*n.rc->type);
    {
      std::lock_guard lk(n.m);
      for (auto& in : n.inputs) {
        in.queue.clear();
        in.latest = {};
      }
    }
    if (guarded(n, "configure()", [&] { n.component->configure(n.rc->params, *n.ctx); }))
      guarded(n, "start()", [&] { n.component->start(*n.ctx); });
  }

  void stop_run(const std::string& reason, int code) {
    {
      std::lock_guard lk(result_m);
      if (!stopping.load()) {
        result.reason = reason;
        result.exit_code = code;
      }
    }
    stopping.store(true);
    // Taking each mutex once orders the store before any waiter's next
    // predicate check, so no wake-up is lost.
    { std::lock_guard lk(ready_m); }
    ready_cv.notify_all();
    { std::lock_guard lk(timer_m); }
    timer_cv.notify_all();
    { std::lock_guard lk(main_m); }
    main_cv.notify_all();
  }

  // --- timers -----------------------------------------------------------

  void setup_timers() {
    for (auto& n : nodes) {
      const std::string& rate_param = n->rc->type->spec.timer_param();
      if (rate_param.empty()) continue;
      const double hz = n->rc->params.get<double>(rate_param);
      if (hz <= 0) continue;
      n->period_ns = std::max<std::int64_t>(1, static_cast<std::int64_t>(1e9 / hz + 0.5));
      n->next_due = 0;
      n->timer_active = true;
    }
  }

  void fire_timer(Node& n) {
    std::lock_guard lk(n.m);
    if (!n.timer_active) return;
    if (n.timer_pending) ++n.stats.ticks_missed;  // overrun: the previous tick is still waiting
    n.timer_pending = true;
    n.timer_arrival = arrivals.fetch_add(1);
    n.next_due += n.period_ns;
    schedule_locked(n, n.timer_arrival);
  }

  Node* earliest_timer() {
    Node* best = nullptr;
    for (auto& n : nodes) {
      std::lock_guard lk(n->m);
      if (n->timer_active && !n->dead && (!best || n->next_due < best->next_due)) best = n.get();
    }
    return best;
  }

  bool sources_done() {
    for (auto& n : nodes) {
      std::lock_guard lk(n->m);
      if (n->timer_active && !n->dead) return false;
    }
    return true;
  }

  // --- the two run loops -------------------------------------------------

  void run_deterministic() {
    const std::int64_t end = opts.duration_s > 0 ? from_seconds(opts.duration_s) : kNever;
    while (!stopping.load()) {
      Node* next = nullptr;
      {
        std::lock_guard lk(ready_m);
        if (!ready.empty()) {
          next = ready.front().second;
          ready.pop_front();
        }
      }
      if (next) {
        run_one(*next);
        continue;
      }
      Node* t = earliest_timer();
      if (!t) return stop_run("every source has ended and all messages are processed", 0);
      if (t->next_due > end) {
        sim_now = end;
        return stop_run("the run's duration has elapsed", 0);
      }
      sim_now = std::max(sim_now, t->next_due);
      fire_timer(*t);
    }
  }

  // Lock-step across processes (see StepToken): the one-process loop above,
  // with the next step chosen from every process's entries in the token.
  // Only the holder runs; the others apply the messages the holder sent
  // them (in arrival order, with the sender's arrival numbers) and wait.
  void run_lockstep() {
    std::uint64_t passes = 0, steps = 0;
    lockstep_loop(passes, steps);
    log(nullptr, "", "lock-step, process '" + processes[me] + "': " + std::to_string(steps) +
                         " steps run here, the token passed on " + std::to_string(passes) + " times");
  }

  void lockstep_loop(std::uint64_t& passes, std::uint64_t& steps) {
    const std::int64_t end = opts.duration_s > 0 ? from_seconds(opts.duration_s) : kNever;
    const std::size_t n_proc = processes.size();
    std::uint64_t round = 0;  // the next round to read or to pass
    holding = me == 0;        // the first process starts the census
    if (holding) {
      token = StepToken{};
      token.known.assign(n_proc, false);
      token.ready_head.assign(n_proc, UINT64_MAX);
      token.timer_due.assign(n_proc, kNever);
      token.timer_node.assign(n_proc, 0);
    }
    auto pass = [&](std::uint32_t to) {
      ++passes;
      token.round = round++;
      token.holder = to;
      token.seq = arrivals.load();
      token.sim_now = sim_now;
      token.from = processes[me];
      bridge->pass_token(token);
      holding = false;
    };
    // The last token: every process ends, with this reason.
    auto pass_stop = [&](const std::string& reason, int code) {
      token.stop = true;
      token.reason = reason;
      token.exit_code = code;
      pass(static_cast<std::uint32_t>(me));
    };
    auto end_all = [&](const std::string& reason, int code) {
      pass_stop(reason, code);
      stop_run(reason, code);
    };
    while (true) {
      if (!holding) {
        StepToken t;
        std::string why;
        if (!bridge->next_token(round, t, why)) {
          if (!stopping.load()) stop_run(why.empty() ? "the transport stopped" : why, why.empty() ? 0 : 4);
          return;
        }
        ++round;
        sim_now = std::max(sim_now, t.sim_now);
        if (!apply_deliveries(t)) return;
        if (t.stop) {
          stop_run("process '" + t.from + "' ended the run: " + t.reason, t.exit_code);
          return;
        }
        if (static_cast<int>(t.holder) != me) continue;
        token = std::move(t);
        token.deliveries.clear();
        arrivals.store(token.seq);
        sim_now = token.sim_now;
        publishes = 0;
        holding = true;
      }
      if (stopping.load()) {
        // A component asked to stop or failed here, or a signal: every process ends.
        std::unique_lock lk(result_m);
        const std::string reason = result.reason;
        const int code = result.exit_code;
        lk.unlock();  // not held across the token's write
        return pass_stop(reason, code);
      }
      // This process's entries, exact while it holds the token.
      {
        std::lock_guard lk(ready_m);
        token.ready_head[me] = ready.empty() ? UINT64_MAX : ready.front().first;
      }
      Node* t = earliest_timer();
      token.timer_due[me] = t ? t->next_due : kNever;
      token.timer_node[me] = t ? static_cast<std::uint32_t>(t->rc - graph.components.data()) : 0;
      token.known[me] = true;
      if (auto unknown = std::find(token.known.begin(), token.known.end(), false); unknown != token.known.end()) {
        pass(static_cast<std::uint32_t>(unknown - token.known.begin()));
        continue;
      }
      // The oldest ready node anywhere runs next...
      const auto head = std::min_element(token.ready_head.begin(), token.ready_head.end());
      if (*head != UINT64_MAX) {
        const auto p = static_cast<std::uint32_t>(head - token.ready_head.begin());
        if (static_cast<int>(p) != me) {
          pass(p);
          continue;
        }
        Node* next;
        {
          std::lock_guard lk(ready_m);
          next = ready.front().second;
          ready.pop_front();
        }
        run_one(*next);
        ++steps;
        continue;
      }
      // ... and when none is, the earliest timer (ties: the first component).
      std::size_t best = n_proc;
      for (std::size_t p = 0; p < n_proc; ++p) {
        if (token.timer_due[p] == kNever) continue;
        if (best == n_proc || token.timer_due[p] < token.timer_due[best] ||
            (token.timer_due[p] == token.timer_due[best] && token.timer_node[p] < token.timer_node[best]))
          best = p;
      }
      if (best == n_proc) return end_all("every source has ended and all messages are processed", 0);
      if (token.timer_due[best] > end) {
        sim_now = end;
        return end_all("the run's duration has elapsed", 0);
      }
      if (static_cast<int>(best) != me) {
        pass(static_cast<std::uint32_t>(best));
        continue;
      }
      sim_now = std::max(sim_now, t->next_due);
      fire_timer(*t);
      ++steps;
    }
  }

  // Delivers what the token's turn sent to this process; false (the run
  // stopped) when a message cannot be had.
  bool apply_deliveries(const StepToken& t) {
    for (const auto& d : t.deliveries) {
      auto it = remote_in.find(d.edge);
      if (it == remote_in.end()) continue;
      std::string why;
      AnyMessage m = bridge->take(graph.decl.connections[d.edge], (t.round << 32) | d.publish, why);
      if (!m) {
        if (!stopping.load())
          stop_run("lock-step: the message on the edge at " + to_string(graph.decl.connections[d.edge].where) +
                       " did not arrive: " + why, 4);
        return false;
      }
      deliver_as(it->second.node, it->second.port, std::move(m), d.seq);
    }
    return true;
  }

  void worker() {
    while (true) {
      Node* n = nullptr;
      {
        std::unique_lock lk(ready_m);
        ready_cv.wait(lk, [&] { return stopping.load() || !ready.empty(); });
        if (stopping.load()) return;
        n = ready.front().second;
        ready.pop_front();
      }
      run_one(*n);
    }
  }

  void timer_loop() {
    while (!stopping.load()) {
      Node* t = earliest_timer();
      std::unique_lock lk(timer_m);
      if (!t) {
        timer_cv.wait_for(lk, std::chrono::milliseconds(100));
        continue;
      }
      const auto due = t0 + std::chrono::nanoseconds(t->next_due);
      if (timer_cv.wait_until(lk, due, [&] { return stopping.load(); })) return;
      if (Clock::now() < due) continue;
      lk.unlock();
      // A source that fell more than a period behind skips ticks rather
      // than firing a burst.
      {
        std::lock_guard nl(t->m);
        const std::int64_t now = now_ns();
        if (t->next_due + t->period_ns < now) t->next_due = now - now % t->period_ns;
      }
      fire_timer(*t);
    }
  }

  void run_threaded() {
    {
      std::lock_guard lk(here_m);
      here_open = true;
    }
    std::vector<std::thread> workers;
    for (int i = 0; i < std::max(1, opts.threads); ++i) workers.emplace_back([this] { worker(); });
    std::thread timers([this] { timer_loop(); });
    std::thread status;
    if (opts.status_line) status = std::thread([this] { status_loop(); });
    const auto end = opts.duration_s > 0 ? t0 + std::chrono::nanoseconds(from_seconds(opts.duration_s)) : Clock::time_point::max();
    // Supervise: end on a stop, at the duration, or when the graph is idle
    // with every source ended (checked at a short period).
    {
      std::unique_lock lk(main_m);
      while (!stopping.load()) {
        if (main_cv.wait_until(lk, std::min(end, Clock::now() + std::chrono::milliseconds(50)),
                               [&] { return stopping.load(); }))
          break;
        if (Clock::now() >= end) {
          lk.unlock();
          stop_run("the run's duration has elapsed", 0);
          break;
        }
        if (!has_remote_inputs && in_flight.load() == 0 && sources_done() && in_flight.load() == 0) {
          lk.unlock();
          stop_run("every source has ended and all messages are processed", 0);
          break;
        }
        if (stop_when_idle.load() && in_flight.load() == 0) {
          std::string why;
          {
            std::lock_guard rl(result_m);
            why = idle_reason;
          }
          lk.unlock();
          stop_run(why, 0);
          break;
        }
      }
    }
    close_here();
    for (auto& w : workers) w.join();
    timers.join();
    if (status.joinable()) status.join();
  }

  void status_loop() {
    auto last = Clock::now();
    while (!stopping.load()) {
      std::unique_lock lk(timer_m);
      timer_cv.wait_for(lk, std::chrono::duration<double>(opts.status_period_s), [&] { return stopping.load(); });
      lk.unlock();
      const auto now = Clock::now();
      const double dt = std::chrono::duration<double>(now - last).count();
      last = now;
      std::string line;
      char buf[160];
      for (auto& n : nodes) {
        const std::uint64_t a = n->stats.activations;
        std::snprintf(buf, sizeof buf, "%s%s %.1f/s", line.empty() ? "" : " | ", n->name.c_str(),
                      dt > 0 ? (a - n->last_activations) / dt : 0.0);
        n->last_activations = a;
        line += buf;
        if (n->stats.dropped) line += " (" + std::to_string(n->stats.dropped) + " dropped)";
      }
      std::lock_guard ll(log_m);
      std::snprintf(buf, sizeof buf, "\r\033[K[%.1fs] ", to_seconds(now_ns()));
      std::cerr << buf << line << std::flush;
    }
    std::lock_guard ll(log_m);
    std::cerr << "\r\033[K" << std::flush;
  }

  RunResult run() {
    build();
    t0 = Clock::now();
    for (auto& n : nodes) {
      n->component = registry.create(*n->rc->type);
      if (!guarded(*n, "configure()", [&] { n->component->configure(n->rc->params, *n->ctx); })) break;
    }
    if (!stopping.load())
      for (auto& n : nodes)
        if (!guarded(*n, "start()", [&] { n->component->start(*n->ctx); })) break;
    if (!stopping.load()) {
      setup_timers();
      if (opts.deterministic && bridge && bridge->lockstep()) run_lockstep();
      else if (opts.deterministic) run_deterministic();
      else run_threaded();
    }
    for (auto& n : nodes)
      if (n->component && !n->dead) guarded(*n, "stop()", [&] { n->component->stop(*n->ctx); });
    std::lock_guard lk(result_m);
    result.sim_time_s = to_seconds(now_ns());
    for (auto& n : nodes) result.stats.push_back(n->stats);
    return result;
  }
};

namespace {

bool NodeContext::fired(std::string_view port) const {
  const int i = node_->input_index(port);
  return i >= 0 && node_->fired[i];
}
bool NodeContext::timer_fired() const { return node_->timer_fired; }
bool NodeContext::connected(std::string_view port) const {
  if (int i = node_->input_index(port); i >= 0) return node_->inputs[i].connected;
  if (int o = node_->output_index(port); o >= 0) return !node_->outputs[o].routes.empty();
  return false;
}
std::int64_t NodeContext::now_ns() const { return ex_->now_ns(); }
bool NodeContext::deterministic() const { return ex_->opts.deterministic; }
void NodeContext::end_of_stream() {
  std::lock_guard lk(node_->m);
  node_->timer_active = false;
  node_->timer_pending = false;
}
void NodeContext::request_stop(std::string reason, int exit_code) {
  ex_->stop_run("component '" + node_->name + "' asked to stop: " + reason, exit_code);
}
const std::string& NodeContext::name() const { return node_->name; }
void NodeContext::info(std::string_view text) { ex_->log(node_, "", text); }
void NodeContext::warn(std::string_view text) { ex_->log(node_, "warning: ", text); }
const AnyMessage& NodeContext::input_any(std::string_view port) const {
  const int i = node_->input_index(port);
  if (i < 0) throw std::logic_error("component '" + node_->name + "' read undeclared input '" + std::string(port) + "'");
  return node_->view[i];
}
void NodeContext::publish_any(std::string_view port, AnyMessage m) { ex_->publish(node_, port, std::move(m)); }
LoanAny NodeContext::loan_any(std::string_view port, std::string_view type) { return ex_->loan(node_, port, type); }
void NodeContext::publish_loan(std::string_view port, LoanAny a) { ex_->publish_loan(node_, port, std::move(a)); }

}  // namespace

Executor::Executor(const ResolvedGraph& graph, const Registry& registry, RunOptions opts, EdgeBridge* bridge)
    : impl_(std::make_unique<Impl>(graph, registry, std::move(opts), bridge)) {}
Executor::~Executor() {
  if (impl_->bridge) impl_->bridge->detach();
}
RunResult Executor::run() { return impl_->run(); }
void Executor::request_stop() { impl_->stop_run("stop requested (signal)", 0); }
void Executor::request_stop(const std::string& reason) { impl_->stop_run(reason, 0); }
void Executor::request_stop(const std::string& reason, int exit_code) { impl_->stop_run(reason, exit_code); }
void Executor::request_stop_when_idle(const std::string& reason) {
  {
    std::lock_guard lk(impl_->result_m);
    impl_->idle_reason = reason;
  }
  impl_->stop_when_idle.store(true);  // the supervisor's next check (every 50 ms) sees it
}

}  // namespace tipflow
