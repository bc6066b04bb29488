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
class EdgeBridge {
 public:
  virtual ~EdgeBridge() = default;
  // A local output feeds a remote input: called for each message published.
  virtual void send(const ConnectionDecl& edge, const AnyMessage& m) = 0;
  // A remote output feeds a local input: the bridge calls `deliver`.
  virtual void attach(const ConnectionDecl& edge, std::function<void(AnyMessage)> deliver) = 0;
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

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tipflow
