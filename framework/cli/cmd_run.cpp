// tipflow run: one process of a graph, under signal control.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <iomanip>
#include <thread>

#include "options.hpp"
#include "tipflow/framework/executor.hpp"

namespace tipflow::cli {
namespace {

// Signals arrive on a dedicated thread (they are blocked elsewhere), so
// stopping the executor happens in ordinary thread context.
class SignalWatcher {
 public:
  explicit SignalWatcher(Executor& ex) {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    thread_ = std::thread([this, &ex] {
      timespec tick{0, 100'000'000};
      while (!done_.load()) {
        if (sigtimedwait(&set_, nullptr, &tick) > 0) {
          ex.request_stop();
          return;
        }
      }
    });
  }
  ~SignalWatcher() {
    done_.store(true);
    thread_.join();
    pthread_sigmask(SIG_UNBLOCK, &set_, nullptr);
  }

 private:
  sigset_t set_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

static int cmd_run(const Args& args) {
  po::options_description desc("tipflow run options");
  add_graph_options(desc);
  desc.add_options()("deterministic", "one thread, simulated clock, fixed order: reproducible bit for bit")(
      "duration", po::value<double>(), "stop after this many seconds of graph time (default: the graph's setting)")(
      "threads", po::value<int>()->default_value(2), "worker threads (threaded mode)")(
      "no-status", "do not print the live status line")("process", po::value<std::string>(),
                                                        "run only this process of a multi-process graph");
  po::positional_options_description pos;
  pos.add("graph", 1);
  po::variables_map vm;
  if (!parse(args, desc, pos, vm, "tipflow run GRAPH.yaml [--set C.K=V]... [--arg N=V]... [--deterministic]")) return 0;
  auto g = load_checked(vm);
  if (!g) return 1;
  RunOptions opts;
  opts.deterministic = vm.count("deterministic") || g->decl.deterministic;
  opts.duration_s = vm.count("duration") ? vm["duration"].as<double>() : g->decl.duration_s;
  opts.threads = vm["threads"].as<int>();
  opts.status_line = !vm.count("no-status") && !opts.deterministic && isatty(STDERR_FILENO);
  if (vm.count("process")) opts.process = vm["process"].as<std::string>();
  Executor ex(*g, Registry::global(), opts);
  RunResult r;
  {
    SignalWatcher signals(ex);
    r = ex.run();
  }
  std::cerr << "tipflow run: " << r.reason << " (graph time " << std::fixed << std::setprecision(2) << r.sim_time_s
            << " s)\n";
  for (const auto& s : r.stats) {
    std::cerr << "  " << std::left << std::setw(16) << s.name << std::setw(20) << s.type << s.activations << " runs, "
              << s.published << " published";
    if (s.dropped) std::cerr << ", " << s.dropped << " dropped";
    if (s.failures) std::cerr << ", " << s.failures << " failures";
    if (s.restarts) std::cerr << ", " << s.restarts << " restarts";
    std::cerr << "\n";
  }
  return r.exit_code;
}

TIPFLOW_CLI_COMMAND("run", "run a graph file (Ctrl-C stops it cleanly)", cmd_run, 10)

}  // namespace tipflow::cli
