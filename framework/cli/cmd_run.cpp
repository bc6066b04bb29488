// tipflow run: a graph in one process, or its processes on this host
// (launched and supervised), or one process of it (--process, what a remote
// machine runs), its cross-process edges carried by DDS.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "crash_report.hpp"
#include "options.hpp"
#include "tipflow/framework/executor.hpp"
#include "tipflow/transport/dds_bridge.hpp"
#include "tipflow/transport/supervisor.hpp"

namespace tipflow::cli {
namespace {

namespace tr = tipflow::transport;

// Signals arrive on a dedicated thread (they are blocked elsewhere), so
// stopping happens in ordinary thread context.
class SignalWatcher {
 public:
  // `on_signal(peer_died)`: peer_died as peer_died() below.
  explicit SignalWatcher(std::function<void(bool)> on_signal) {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    thread_ = std::thread([this, f = std::move(on_signal)] {
      timespec tick{0, 100'000'000};
      while (!done_.load()) {
        siginfo_t info{};
        if (sigtimedwait(&set_, &info, &tick) > 0) {
          const bool died = info.si_code == SI_QUEUE && info.si_value.sival_int == tr::kStopAfterPeerDied;
          peer_died_.store(died);
          fired_.store(true);
          f(died);
          return;
        }
      }
    });
  }
  // The signals stay blocked: a late SIGTERM must not kill a process that is
  // finishing cleanly (acknowledgments, summary).
  ~SignalWatcher() {
    done_.store(true);
    thread_.join();
  }
  bool fired() const { return fired_.load(); }
  // The signal was the supervisor's stop after a process of this host died.
  bool peer_died() const { return peer_died_.load(); }

 private:
  sigset_t set_;
  std::atomic<bool> done_{false}, fired_{false}, peer_died_{false};
  std::thread thread_;
};

// Built whole and written at once: the processes of a split run share one
// stderr, and a summary written piecemeal interleaves with theirs.
void print_summary(const RunResult& r, const std::string& process) {
  std::ostringstream out;
  out << "tipflow run" << (process.empty() ? "" : " [" + process + "]") << ": " << r.reason << " (graph time "
      << std::fixed << std::setprecision(2) << r.sim_time_s << " s)\n";
  for (const auto& s : r.stats) {
    out << "  " << std::left << std::setw(16) << s.name << std::setw(20) << s.type << s.activations << " runs, "
        << s.published << " published";
    if (s.dropped) out << ", " << s.dropped << " dropped";
    if (s.ticks_missed) out << ", " << s.ticks_missed << " ticks missed (running behind)";
    if (s.failures) out << ", " << s.failures << " failures";
    if (s.restarts) out << ", " << s.restarts << " restarts";
    out << "\n";
  }
  std::cerr << out.str() << std::flush;
}

bool print_graph_error(const GraphError& e) {
  for (const auto& d : e.diagnostics()) {
    std::cerr << to_string(d.where) << ": error: " << d.message << "\n";
    if (!d.hint.empty()) std::cerr << "  hint: " << d.hint << "\n";
  }
  return false;
}

std::string this_host(const po::variables_map& vm) {
  if (vm.count("host")) return vm["host"].as<std::string>();
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

bool placed_here(const ProcessDecl& p, const std::string& host) { return p.host.empty() || p.host == host; }

int run_in_process(const ResolvedGraph& g, const RunOptions& opts) {
  Executor ex(g, Registry::global(), opts);
  RunResult r;
  {
    SignalWatcher signals([&](bool) { ex.request_stop(); });
    r = ex.run();
  }
  print_summary(r, "");
  return r.exit_code;
}

// Every process of the graph placed on this host, each run as `tipflow run ... --process NAME`.
int run_supervised(const Args& args, const ResolvedGraph& g, const std::string& host, bool host_given, bool lockstep) {
  std::vector<tr::ChildSpec> children;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  for (const auto& p : tr::graph_processes(g.decl)) {
    if (!placed_here(p, host)) continue;
    tr::ChildSpec c{p, {self}};
    c.argv.insert(c.argv.end(), args.begin(), args.end());
    c.argv.push_back("--process");
    c.argv.push_back(p.name);
    if (!host_given && !p.host.empty()) c.argv.insert(c.argv.end(), {"--host", host});
    children.push_back(std::move(c));
  }
  if (children.empty()) {
    std::cerr << "tipflow run: no process of this graph is placed on host '" << host
              << "' (use --host NAME to say which host this is)\n";
    return 2;
  }
  std::atomic<bool> stop{false};
  std::vector<tr::ChildOutcome> out;
  {
    SignalWatcher signals([&](bool) { stop.store(true); });
    out = tr::supervise(children, stop, std::cerr, 5.0, lockstep);
  }
  int code = 0;
  std::cerr << "tipflow run: supervised processes ended\n";
  for (const auto& o : out) {
    std::cerr << "  process " << std::left << std::setw(16) << o.process << "exit code " << o.exit_code;
    if (o.restarts) std::cerr << ", " << o.restarts << " restarts";
    std::cerr << "\n";
    if (o.exit_code != 0 && !stop.load()) code = std::max(code, o.exit_code);
  }
  // A lock-step run stopped for one process's failure ends with that code:
  // the others' codes (4: a peer left; a crash is named above) follow from it.
  for (const auto& o : out)
    if (o.ended_run && !stop.load()) code = o.exit_code;
  // A process that died, and every one that then left without closing DDS,
  // left its Fast DDS shared-memory segment.
  if (std::any_of(out.begin(), out.end(), [](const auto& o) { return o.died; })) {
    const auto c = tr::remove_dead_segments();
    if (c.segments > 0)
      std::cerr << "tipflow run: removed " << c.segments << " Fast DDS shared-memory segment"
                << (c.segments == 1 ? "" : "s") << " (" << (c.bytes + (1u << 19)) / (1u << 20)
                << " MiB) in /dev/shm that processes which died had left\n";
  }
  return code;
}

// What this process's DDS readers never took, by their writers' sequence
// numbers (seq_gaps.hpp): DDS itself says nothing of a KEEP_LAST queue that
// replaced messages, or of a writer that did. One line per reader that
// missed any, one write each (the processes share stderr).
void print_reader_losses(const tr::DdsBridge& bridge, const std::string& process) {
  for (const auto& t : bridge.reader_tallies()) {
    if (t.missing == 0 && t.before_first == 0 && t.after_last == 0) continue;
    std::ostringstream out;
    out << "tipflow run [" << process << "]: the DDS reader of " << t.topic << " (from process '" << t.peer_process
        << "', depth " << t.depth << ") took " << t.taken << " messages";
    if (t.missing)
      out << "; " << t.missing << " others in between never reached it (replaced in a full KEEP_LAST queue, here or "
          << "at the writer, or lost on a best-effort edge)";
    if (t.before_first)
      out << "; " << t.before_first << " had been written before the first it took from "
          << (t.writers > 1 ? "each of its " + std::to_string(t.writers) + " writers (in all)" : std::string("its writer"))
          << " (it joined a running writer, or its queue was replaced while this process waited for its peers)";
    if (t.after_last)
      out << "; " << t.after_last << " written after the last it took never reached it (by the count its writer "
          << "announced when it finished)";
    std::cerr << out.str() + "\n";
  }
}

// Images read in place from a writer's shared pool (transport.read_in_place),
// one line per reader that did, with those the writer reused while a
// component still held them.
void print_in_place_reads(const tr::DdsBridge& bridge, const std::string& process) {
  for (const auto& t : bridge.reader_tallies()) {
    if (t.in_place == 0) continue;
    std::ostringstream out;
    out << "tipflow run [" << process << "]: the DDS reader of " << t.topic << " handed " << t.in_place << " of "
        << t.taken << " images to its components in place (in the writer's shared pool, not copied)";
    if (t.overwritten)
      out << "; the writer reused " << t.overwritten << " of them while a component still held them, so what it "
          << "read of those may be a later image's (the reader copied its images out after the first): a component "
          << "that keeps an image for more than depth + 4 = " << tr::in_place_hold(t.depth) << " of the writer's "
          << "images after it arrives needs a deeper edge, or transport.read_in_place: false";
    std::cerr << out.str() + "\n";
  }
}

// Seconds as a person writes them: 60, 2.5.
std::string format_seconds(double s) {
  std::ostringstream out;
  out << s;
  return out.str();
}

// A live process's watch on the processes feeding it, polled every 50 ms.
// It ends when they have all finished. One that goes without saying it
// finished (it died, or its end never reached this process) is waited for:
// a restarted one is back once its new participant is discovered. With a
// transport.peer_timeout, past it this process ends with code 4, as a
// lock-step run does when a peer leaves, and gives up in turn (its own
// feeders' reason passed on); without one it waits on, saying so every 30 s.
// One that gave up stops this one at once.
class FeederWatch {
 public:
  struct Stop {
    std::string reason;   // the run's, for its summary
    int code = 0;
    std::string gave_up;  // what this process tells those it feeds (DdsBridge::give_up); empty: it finishes
  };

  FeederWatch(const tr::DdsBridge& bridge, const std::string& process, double limit_s)
      : bridge_(bridge), me_("tipflow run [" + process + "]: "), limit_s_(limit_s) {}

  std::optional<Stop> poll() {
    // Who is back first: a feeder that returns and soon finishes is still
    // said to be back.
    const auto gone = bridge_.upstreams_gone();
    for (auto it = told_.begin(); it != told_.end();) {
      const bool still = std::any_of(gone.begin(), gone.end(), [&](const auto& up) { return up.process == it->first; });
      if (!still) std::cerr << me_ + "process '" + it->first + "' is back\n";
      it = still ? std::next(it) : told_.erase(it);
    }
    if (bridge_.upstreams_finished()) return Stop{"every process feeding this one has finished", 0, {}};
    if (const auto up = bridge_.upstream_gave_up())
      return give_up(up->process, " gave up: " + up->reason, ", which feeds this one, gave up: " + up->reason);
    for (const auto& up : gone) {
      const std::string how = up.lease_expired ? "its DDS lease ran out: killed, hung or cut off"
                                               : "its DDS participant was deleted: it was stopped or failed, or its "
                                                 "end was lost on the way";
      if (limit_s_ > 0 && up.seconds_gone > limit_s_) {
        const std::string rest = " went without finishing (" + how +
                                 ") and was not back within transport.peer_timeout (" + format_seconds(limit_s_) +
                                 " s)";
        return give_up(up.process, rest, ", which feeds this one," + rest);
      }
      const auto told = told_.find(up.process);
      if (told != told_.end() && up.seconds_gone < told->second + 30) continue;
      std::cerr << me_ + "process '" + up.process + "', which feeds this one, went without saying it had finished (" +
                       how + "); waiting for it to come back" +
                       (limit_s_ > 0 ? " (at most transport.peer_timeout, " + format_seconds(limit_s_) + " s)"
                                     : std::string(" (transport.peer_timeout: 0, no limit)")) +
                       "\n";
      told_[up.process] = up.seconds_gone;
    }
    return std::nullopt;
  }

 private:
  // Code 4, the cause told on as "process 'X'<told>" and summarised here
  // as "process 'X'<here>".
  static Stop give_up(const std::string& process, const std::string& told, const std::string& here) {
    return Stop{"process '" + process + "'" + here + ": this process ends with code 4", 4,
                "process '" + process + "'" + told};
  }

  const tr::DdsBridge& bridge_;
  const std::string me_;
  const double limit_s_;
  std::map<std::string, double> told_;  // gone process -> seconds gone when last said
};

// One process of the graph, its remote edges on DDS.
int run_one_process(const ResolvedGraph& g, RunOptions opts, const std::string& host, const tr::TransportConfig& cfg) {
  install_crash_report("tipflow run [" + opts.process + "]");
  tr::BridgeOptions bo{opts.process, host, cfg, opts.deterministic};
  std::unique_ptr<tr::DdsBridge> bridge;
  try {
    bridge = std::make_unique<tr::DdsBridge>(g, bo);
  } catch (const tr::TransportError& e) {
    std::cerr << "tipflow run [" + opts.process + "]: " + e.what() + "\n";
    return 2;
  }
  // Deterministic: the processes run in lock-step, passing the bridge's token.
  auto ex = std::make_unique<Executor>(g, Registry::global(), opts, bridge.get());
  // Stopped by the supervisor after a process of this host died of a
  // signal: the components are stopped and destroyed (their files closed),
  // then the process ends without deleting its DDS participant, which Fast
  // DDS 2.9 can crash on when the dead peer was writing into one of its
  // shared-memory ports (tr::kStopAfterPeerDied). Its peers see it leave by
  // its lease; the OS frees the rest, and Fast DDS reclaims the port files.
  const auto leave_without_dds = [&](int code) -> int {
    ex.reset();
    std::cerr << "tipflow run [" + opts.process + "]: a process of this host died: leaving without closing DDS\n";
    std::cout.flush();
    std::cerr.flush();
    end_process_if_crashing();
    std::_Exit(code);
  };
  RunResult r;
  bool signalled = false, peer_died = false;
  std::string gave_up;  // why this process stopped for a lost feeder (said to the processes it feeds)
  {
    SignalWatcher signals([&](bool peer_died) {
      bridge->stop(peer_died);
      ex->request_stop();
    });
    if (!bridge->wait_for_peers(std::cerr)) {
      const std::string why = bridge->refusal();
      if (signals.fired()) return signals.peer_died() ? leave_without_dds(0) : 0;
      if (why.empty()) return 4;
      std::cerr << "tipflow run [" + opts.process + "]: refused to run: " + why + "\n";
      bridge->linger_after_refusal(5.0);
      return 3;
    }
    // One write per line here and below: the processes share one stderr.
    std::cerr << "tipflow run [" + opts.process + "]: every peer has matched; running\n";
    // A live process fed from others ends when they have all finished; a
    // peer that turns up with a mismatched type stops it.
    std::mutex wm;
    std::condition_variable wcv;
    bool done = false;
    FeederWatch feeders(*bridge, opts.process, cfg.peer_timeout_s);
    std::thread watch([&] {
      std::unique_lock lk(wm);
      while (!wcv.wait_for(lk, std::chrono::milliseconds(50), [&] { return done; })) {
        if (!bridge->refusal().empty()) {
          ex->request_stop("a peer was refused");
          return;
        }
        if (opts.deterministic || !bridge->has_remote_inputs()) continue;
        if (auto stop = feeders.poll()) {
          gave_up = stop->gave_up;
          // Feeders that finished leave what they sent to be processed (on a
          // loaded machine the last image can still wait in a component's
          // queue); one that gave up or was lost stops this process at once.
          if (stop->code == 0 && stop->gave_up.empty()) ex->request_stop_when_idle(stop->reason);
          else ex->request_stop(stop->reason, stop->code);
          return;
        }
      }
    });
    r = ex->run();
    {
      std::lock_guard lk(wm);
      done = true;
    }
    wcv.notify_all();
    watch.join();
    signalled = signals.fired();
    peer_died = signals.peer_died();
  }
  if (const std::string why = bridge->refusal(); !why.empty()) {
    std::cerr << "tipflow run [" + opts.process + "]: " + why + "\n";
    bridge->linger_after_refusal(5.0);
    r.exit_code = 3;
  }
  if (r.exit_code == 0 && !signalled) bridge->finish(std::cerr);
  if (!gave_up.empty() && !signalled) bridge->give_up(gave_up, std::cerr);
  print_summary(r, opts.process);
  // The components go first: the images they hold in place are let go,
  // and so judged, before the readers' tallies are printed.
  ex.reset();
  print_reader_losses(*bridge, opts.process);
  print_in_place_reads(*bridge, opts.process);
  if (peer_died) return leave_without_dds(r.exit_code);
  return r.exit_code;
}

}  // namespace

// SIGINT/SIGTERM are blocked before any thread starts (DDS starts its own),
// so that every thread inherits the mask and only the SignalWatcher takes them.
static void block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

static int cmd_run(const Args& args) {
  block_stop_signals();
  po::options_description desc("tipflow run options");
  add_graph_options(desc);
  desc.add_options()("deterministic",
                     "one thread, simulated clock, fixed order: reproducible bit for bit; across processes, lock-step "
                     "lossless edges (docs/distributed.md)")(
      "duration", po::value<double>(), "stop after this many seconds of graph time (default: the graph's setting)")(
      "threads", po::value<int>()->default_value(2), "worker threads (threaded mode)")(
      "no-status", "do not print the live status line")(
      "process", po::value<std::string>(),
      "run only this process of a multi-process graph (what a remote machine runs); without it, every process placed "
      "on this host is started and supervised")(
      "host", po::value<std::string>(), "the name of this host in the graph's `processes:` (default: the hostname)");
  po::positional_options_description pos;
  pos.add("graph", 1);
  po::variables_map vm;
  if (!parse(args, desc, pos, vm,
             "tipflow run GRAPH.yaml [--set C.K=V]... [--arg N=V]... [--deterministic] [--process NAME] [--host NAME]"))
    return 0;
  auto g = load_checked(vm);
  if (!g) return 1;
  tr::TransportConfig cfg;
  try {
    cfg = tr::parse_transport(g->decl);
  } catch (const GraphError& e) {
    print_graph_error(e);
    return 1;
  }
  RunOptions opts;
  opts.deterministic = vm.count("deterministic") || g->decl.deterministic;
  opts.duration_s = vm.count("duration") ? vm["duration"].as<double>() : g->decl.duration_s;
  opts.threads = vm["threads"].as<int>();
  opts.status_line = !vm.count("no-status") && !opts.deterministic && isatty(STDERR_FILENO);
  const std::string host = this_host(vm);
  const auto procs = tr::graph_processes(g->decl);
  if (!vm.count("process")) {
    if (procs.size() <= 1 && (procs.empty() || procs[0].host.empty())) return run_in_process(*g, opts);
    return run_supervised(args, *g, host, vm.count("host") > 0, opts.deterministic);
  }
  opts.process = vm["process"].as<std::string>();
  auto it = std::find_if(procs.begin(), procs.end(), [&](const ProcessDecl& p) { return p.name == opts.process; });
  if (it == procs.end()) {
    std::string names;
    for (const auto& p : procs) names += (names.empty() ? "" : ", ") + p.name;
    std::cerr << "tipflow run: the graph has no process '" << opts.process << "' (its processes: " << names << ")\n";
    return 2;
  }
  return run_one_process(*g, opts, it->host.empty() ? "" : host, cfg);
}

TIPFLOW_CLI_COMMAND("run", "run a graph file, in one process or several (Ctrl-C stops it cleanly)", cmd_run, 10)

}  // namespace tipflow::cli
