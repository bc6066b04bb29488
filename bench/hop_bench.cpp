// In-process hop latency: one hop, and a chain of 10 components, in the
// threaded executor. Also proves that no payload is copied: every sink
// checks that it holds the very object its source allocated.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <vector>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"

namespace {

using tipflow::msg::TipDetection;
using Clock = std::chrono::steady_clock;

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

std::mutex g_m;
std::vector<double> g_latency_us;
std::uint64_t g_same = 0, g_copied = 0;

class BenchSource : public tipflow::Component {
 public:
  static void declare(tipflow::Spec& s) {
    s.doc("Publishes messages stamped with the wall clock and their own address.");
    s.output<TipDetection>("out", "messages");
    s.param("rate_hz", 1000.0, "rate");
    s.param("count", 1000, "messages");
    s.timer("rate_hz");
  }
  void configure(const tipflow::Params& p, tipflow::Context&) override { count_ = p.get<int>("count"); }
  void process(tipflow::Context& ctx) override {
    auto m = std::make_shared<TipDetection>();
    m->seq(reinterpret_cast<std::uintptr_t>(m.get()));
    m->stamp(tipflow::make_time(wall_ns()));
    ctx.publish<TipDetection>("out", std::move(m));
    if (++i_ >= count_) ctx.end_of_stream();
  }

 private:
  int count_ = 0, i_ = 0;
};

class BenchRelay : public tipflow::Component {
 public:
  static void declare(tipflow::Spec& s) {
    s.doc("Forwards the same message.");
    s.input<TipDetection>("in", "messages");
    s.output<TipDetection>("out", "messages");
  }
  void process(tipflow::Context& ctx) override { ctx.publish("out", ctx.input<TipDetection>("in")); }
};

class BenchSink : public tipflow::Component {
 public:
  static void declare(tipflow::Spec& s) {
    s.doc("Records latency and identity.");
    s.input<TipDetection>("in", "messages");
  }
  void process(tipflow::Context& ctx) override {
    const std::int64_t now = wall_ns();
    auto m = ctx.input<TipDetection>("in");
    std::lock_guard lk(g_m);
    g_latency_us.push_back((now - m->stamp().nanosec()) * 1e-3);
    (m->seq() == reinterpret_cast<std::uintptr_t>(m.get()) ? g_same : g_copied)++;
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(p * (v.size() - 1))];
}

std::string chain(int components, int count) {
  std::string y = "components:\n  c0: {type: bench_source, params: {rate_hz: 2000, count: " + std::to_string(count) + "}}\n";
  for (int i = 1; i < components - 1; ++i) y += "  c" + std::to_string(i) + ": {type: bench_relay}\n";
  y += "  c" + std::to_string(components - 1) + ": {type: bench_sink}\nconnections:\n";
  for (int i = 0; i + 1 < components; ++i)
    y += "  - c" + std::to_string(i) + ".out -> c" + std::to_string(i + 1) + ".in\n";
  return y;
}

void run(const char* label, int components, bool deterministic) {
  {
    std::lock_guard lk(g_m);
    g_latency_us.clear();
    g_same = g_copied = 0;
  }
  const int count = 2000;
  auto g = tipflow::resolve_graph(tipflow::parse_graph(chain(components, count), label), tipflow::Registry::global());
  tipflow::RunOptions o;
  o.deterministic = deterministic;
  o.threads = 2;
  const auto t0 = Clock::now();
  tipflow::Executor ex(g, tipflow::Registry::global(), o);
  auto r = ex.run();
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const int hops = components - 1;
  if (deterministic) {
    // Back to back on one thread: the pure cost of a hop.
    std::printf("%-34s %2d hops  %.3f us/hop (all %d messages back to back)\n", label, hops,
                wall_s * 1e6 / (count * hops), count);
  } else {
    std::printf("%-34s %2d hops  median %.2f us/hop  (end-to-end median %.2f us, p99 %.2f us)\n", label, hops,
                median(g_latency_us) / hops, median(g_latency_us), percentile(g_latency_us, 0.99));
  }
  std::printf("%-34s received %zu, same object %llu, copied %llu, exit %d\n", "", g_latency_us.size(),
              static_cast<unsigned long long>(g_same), static_cast<unsigned long long>(g_copied), r.exit_code);
}

}  // namespace

TIPFLOW_COMPONENT(BenchSource, "bench_source")
TIPFLOW_COMPONENT(BenchRelay, "bench_relay")
TIPFLOW_COMPONENT(BenchSink, "bench_sink")

int main() {
  std::printf("tipflow in-process hop benchmark (target: <= 5 us per hop, no payload copy)\n");
  run("threaded, 1 hop", 2, false);
  run("threaded, 10-component chain", 10, false);
  run("deterministic, 10-component chain", 10, true);
  return 0;
}
