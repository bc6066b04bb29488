#pragma once

// Runs a resolved graph: components run when their inputs arrive, sources on
// their timers. Threaded mode uses a small worker pool on the steady clock;
// deterministic mode runs everything on one thread against a simulated clock
// in a fixed order, so a run is reproducible bit for bit.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tipflow/framework/graph.hpp"

namespace tipflow {

struct RunOptions {
  bool deterministic = false;
  double duration_s = 0.0;     // 0: until the graph finishes or stops
  int threads = 2;             // threaded mode workers
  bool status_line = false;    // a live line on stderr, for terminals
  double status_period_s = 1.0;
  // Only the components placed in this process run ("" = all). Edges that
  // cross into other processes are handed to `bridge` (the DDS transport).
  std::string process;
};

struct ComponentStats {
  std::string name;
  std::string type;
  std::uint64_t activations = 0;
  std::uint64_t published = 0;
  std::uint64_t dropped = 0;   // queue overflow and unpaired sync messages
  std::uint64_t ticks_missed = 0;  // timer ticks that found the last one still waiting (running behind): no message lost
  std::uint64_t failures = 0;
  std::uint64_t restarts = 0;
};

struct RunResult {
  int exit_code = 0;
  std::string reason;          // why the run ended
  double sim_time_s = 0.0;     // graph clock at the end
  std::vector<ComponentStats> stats;
};

// Hooks through which another transport feeds and drains the edges that
// cross process boundaries (the DDS bridge implements it).
//
// A deterministic run split over processes is run in lock-step: the
// processes pass one token (StepToken) among them and only its holder runs.
// The token carries the graph-wide arrival counter, the simulated clock and
// each process's next ready node and earliest timer, so the holder takes the
// step that one process would take next, or hands the token to the process
// that owns it. The processes together then run the one-process schedule,
// step for step (docs/distributed.md, "Deterministic runs across processes").
struct StepToken {
  struct Delivery {
    std::uint32_t edge = 0;     // index in the graph's connections
    std::uint64_t seq = 0;      // arrival number
    std::uint32_t publish = 0;  // edges of one publish on one topic share one sample
  };
  std::uint64_t round = 0;
  std::uint32_t holder = 0;     // process index: order of first appearance in the graph
  std::uint64_t seq = 0;
  std::int64_t sim_now = 0;
  std::vector<bool> known;                 // per process
  std::vector<std::uint64_t> ready_head;   // per process; UINT64_MAX: nothing ready
  std::vector<std::int64_t> timer_due;     // per process; INT64_MAX: no timer
  std::vector<std::uint32_t> timer_node;   // per process: component index in the graph
  std::vector<Delivery> deliveries;        // sent during the turn just ended
  bool stop = false;
  int exit_code = 0;
  std::string reason;
  std::string from;
};

class EdgeBridge {
 public:
  virtual ~EdgeBridge() = default;
  // A local output feeds a remote input: called for each message published.
  virtual void send(const ConnectionDecl& edge, const AnyMessage& m) = 0;
  // A remote output feeds a local input: the bridge calls `deliver`.
  // Not called in lock-step runs, whose inputs are taken with take().
  virtual void attach(const ConnectionDecl& edge, std::function<void(AnyMessage)> deliver) = 0;
  // True when `deliver` for this edge may be called on a thread of its own
  // (a data-sharing reader's), which may then run the input's component
  // itself instead of waking a worker: no other reader's samples wait while
  // it does. Asked once, when attaching.
  virtual bool delivers_on_own_thread(const ConnectionDecl& edge) const {
    (void)edge;
    return false;
  }
  // Asked inside such a `deliver`: whether this delivery is on that thread
  // (a reader that fell back to a shared transport thread says false).
  virtual bool on_own_thread_now() const { return false; }
  // Stops calling the functions given to attach() and returns once none is
  // running: the executor calls it as it goes away, since the bridge may
  // outlive it while messages still arrive.
  virtual void detach() {}
  // A buffer of the transport for a message of type `type` published on
  // every edge of `edges` (all of one output, all remote), which finish(true)
  // then sends without copying; an empty LoanAny when the transport cannot
  // lend one for them (the executor then uses a heap message and send()).
  virtual LoanAny loan(const std::vector<const ConnectionDecl*>& edges, std::string_view type) {
    (void)edges, (void)type;
    return {};
  }

  // --- lock-step (deterministic runs across processes) ---
  virtual bool lockstep() const { return false; }
  // Sends the token to every process of the graph.
  virtual void pass_token(const StepToken&) {}
  // Waits for the token of `round` (earlier rounds are skipped). False when
  // the bridge was stopped or a peer is gone, with the reason in `why`.
  virtual bool next_token(std::uint64_t round, StepToken& out, std::string& why) {
    (void)round, (void)out;
    why = "this transport has no lock-step";
    return false;
  }
  // The next message on the topic of `edge` (a remote input; one of the
  // graph's own connections, found by its address), waiting for it; empty on
  // stop or when the writer is gone (reason in `why`). Edges
  // of one publish (same `publish_key`) on one topic share one message.
  virtual AnyMessage take(const ConnectionDecl& edge, std::uint64_t publish_key, std::string& why) {
    (void)edge, (void)publish_key;
    why = "this transport has no lock-step";
    return {};
  }
};

class Executor {
 public:
  Executor(const ResolvedGraph& graph, const Registry& registry, RunOptions opts,
           EdgeBridge* bridge = nullptr);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  // Configures and starts every component, runs, stops them; never throws
  // for a component's failure (it is reported in the result).
  RunResult run();
  // Thread-safe, signal-safe (sets a flag): ends the run soon.
  void request_stop();
  // Thread-safe: ends the run soon, exit code 0, `reason` its summary's.
  void request_stop(const std::string& reason);
  // The same with the run's exit code (a peer lost: 4).
  void request_stop(const std::string& reason, int exit_code);
  // Thread-safe: ends the run, exit code 0, `reason` its summary's, as soon
  // as no component is running or has a message waiting: what was already
  // delivered is processed first (a live process whose feeders have all
  // finished). A lock-step run ends as it would have.
  void request_stop_when_idle(const std::string& reason);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tipflow
