// The tipflow side of the latency benchmark: a graph of two bench components
// in processes a and b, run by the executor with the DDS bridge between them.
#include <iostream>
#include <sstream>

#include "bench_common.hpp"
#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/image.hpp"
#include "tipflow/framework/registry.hpp"
#include "tipflow/transport/dds_bridge.hpp"

namespace tipflow::transport::bench {
namespace {

// Bench components read the machine's monotonic clock: the send time must
// mean the same in both processes (no deterministic run here).
std::vector<Sample> g_samples;
std::int64_t g_last_seq = 0;

const cv::Mat& pixels() {
  static const cv::Mat m(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  return m;
}

template <Message T>
class Source : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes `count` messages stamped with the monotonic clock (latency benchmark).");
    s.output<T>("out", "stamped messages");
    s.param("rate_hz", 100.0, "tick rate").range(0.001, 1e6);
    s.param("count", 100, "how many").at_least(0);
    s.param("heap", false, "publish heap messages instead of filling loans");
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    count_ = p.get<int>("count");
    heap_ = p.get<bool>("heap");
  }
  void process(Context& ctx) override {
    // Filled in place: in the writer's loaned buffer when the sink is
    // another process of this host and T is plain (the image), as a camera
    // would fill it; otherwise (or with `heap`) on the heap.
    if (heap_) {
      auto m = std::make_shared<T>();
      fill(*m);
      ctx.publish<T>("out", std::shared_ptr<const T>(std::move(m)));
    } else {
      Loaned<T> m = ctx.loan<T>("out");
      fill(*m);
      ctx.publish<T>("out", std::move(m));
    }
    if (++i_ >= count_) ctx.end_of_stream();
  }

 private:
  // Stamped last: the latency counts from the moment the message is ready.
  void fill(T& m) const {
    if constexpr (std::is_same_v<T, msg::Image>) {
      fill_image(m, pixels());
    } else {
      m.candidates().resize(1);
      m.candidates()[0].score(1.0);
    }
    m.seq(static_cast<std::uint64_t>(i_));
    m.stamp(make_time(mono_ns()));
  }
  int count_ = 0, i_ = 0;
  bool heap_ = false;
};

template <Message T>
class Sink : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Records each message's one-way latency (latency benchmark).");
    s.input<T>("in", "stamped messages");
  }
  void process(Context& ctx) override {
    const auto m = ctx.input<T>("in");
    const auto seq = static_cast<std::int64_t>(m->seq());
    g_samples.push_back({seq, mono_ns() - static_cast<std::int64_t>(m->stamp().nanosec())});
    if (seq >= g_last_seq) ctx.request_stop("the last sample arrived");
  }
};

template <class C>
void add(Registry& r, const char* name) {
  static const detail::ComponentRegistration reg{TIPFLOW_ABI_VERSION, TIPFLOW_FRAMEWORK_VERSION, name, __FILE__,
                                                 [](Spec& s) { C::declare(s); }, []() -> Component* { return new C(); },
                                                 [](Component* c) { delete c; }};
  r.add(reg, "(bench)");
}

Registry& registry() {
  static Registry r = [] {
    Registry x;
    add<Source<msg::Image>>(x, "bench_image_source");
    add<Source<msg::TipDetection>>(x, "bench_small_source");
    add<Sink<msg::Image>>(x, "bench_image_sink");
    add<Sink<msg::TipDetection>>(x, "bench_small_sink");
    return x;
  }();
  return r;
}

std::string graph_yaml(const Case& c) {
  const std::string kind = c.image ? "image" : "small";
  std::ostringstream y;
  y << "name: bench_latency\ncomponents:\n"
    << "  source: {type: bench_" << kind << "_source, process: a, params: {count: " << c.samples
    << ", rate_hz: " << c.rate_hz << ", heap: " << (c.heap_source ? "true" : "false") << "}}\n"
    << "  sink: {type: bench_" << kind << "_sink, process: b}\n"
    << "connections:\n  - source.out -> sink.in: {depth: 16}\n";
  if (c.netns)
    y << "processes: {a: {host: alpha}, b: {host: beta}}\n"
      << "transport: {discovery: initial_peers, hosts: {alpha: 198.18.0.1, beta: 198.18.0.2}, "
         "initial_peers: [198.18.0.1, 198.18.0.2], peer_timeout: 30}\n";
  else
    y << "transport: {peer_timeout: 30" << (c.copy_out ? ", read_in_place: false" : "") << "}\n";
  return y.str();
}

int run_side(const Case& c, bool sink) {
  const ResolvedGraph g = resolve_graph(parse_graph(graph_yaml(c), "bench_latency.yaml"), registry());
  const std::string process = sink ? "b" : "a";
  BridgeOptions bo{process, c.netns ? (sink ? "beta" : "alpha") : "", parse_transport(g.decl), false};
  DdsBridge bridge(g, bo);
  std::ostringstream log;
  if (!bridge.wait_for_peers(log)) {
    std::fprintf(stderr, "%s", log.str().c_str());
    return 3;
  }
  RunOptions o;
  o.process = process;
  o.duration_s = sink ? c.sink_timeout_s() : 0.0;  // bounds a sink whose last sample was lost
  Executor ex(g, registry(), o, &bridge);
  const RunResult r = ex.run();
  if (!sink) bridge.finish(std::cerr);
  return r.exit_code;
}

}  // namespace

int tipflow_source(const Case& c) { return run_side(c, false); }

std::vector<Sample> tipflow_sink(const Case& c) {
  g_last_seq = c.samples - 1;
  g_samples.reserve(static_cast<std::size_t>(c.samples));
  run_side(c, true);
  return g_samples;
}

}  // namespace tipflow::transport::bench
