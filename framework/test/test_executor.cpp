// The executor: ordering, determinism, pairing, cycles, failures, no copies.
#include <catch2/catch.hpp>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <sstream>
#include <thread>

#include "test_support.hpp"
#include "tipflow/framework/executor.hpp"

using namespace tipflow;
using tipflow::test::read_file;
using tipflow::test::resolve_text;
using tipflow::test::temp_path;

namespace {

RunResult run_graph(const std::string& yaml, RunOptions opts = {}, LoadOptions lo = {}) {
  auto g = resolve_text(yaml, lo);
  Executor ex(g, tipflow::test::test_registry(), opts);
  return ex.run();
}

RunOptions deterministic() {
  RunOptions o;
  o.deterministic = true;
  return o;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

std::string chain_graph(const std::string& out, int count, double rate_hz = 50) {
  return "components:\n  src: {type: counter_source, params: {count: " + std::to_string(count) +
         ", rate_hz: " + std::to_string(rate_hz) + "}}\n  a: {type: relay}\n  b: {type: relay}\n  rec: {type: recorder, params: {path: " + out +
         "}}\nconnections: [src.out -> a.in, a.out -> b.in, b.out -> rec.in]\n";
}

}  // namespace

TEST_CASE("a deterministic chain delivers every message, in order, uncopied") {
  const auto out = temp_path("chain.txt");
  RunResult r = run_graph(chain_graph(out.string(), 20), deterministic());
  CHECK(r.exit_code == 0);
  CHECK(r.reason.find("every source has ended") != std::string::npos);
  auto l = lines(read_file(out));
  REQUIRE(l.size() == 20);
  for (int i = 0; i < 20; ++i) {
    std::stringstream ss(l[i]);
    long long stamp;
    int seq, same;
    double score;
    ss >> stamp >> seq >> score >> same;
    CHECK(seq == i);
    CHECK(stamp == i * 20'000'000LL);  // 50 Hz on the simulated clock
    CHECK(same == 1);                  // the very object the source made
  }
}

TEST_CASE("a deterministic run twice gives identical outputs") {
  const std::string graph = R"(components:
  src: {type: counter_source, params: {count: 40, rate_hz: 30}}
  poses: {type: pose_source, params: {count: 40, rate_hz: 30, skip: 4}}
  acc: {type: accumulator}
  loop: {type: relay}
  rec: {type: recorder, params: {path: OUT}}
  pairs: {type: pair_recorder, params: {path: PAIRS}}
connections:
  - src.out -> acc.in
  - acc.out -> loop.in
  - loop.out -> acc.feedback
  - acc.out -> rec.in
  - src.out -> pairs.a
  - poses.out -> pairs.b
)";
  auto run_to = [&](const std::string& tag) {
    std::string g = graph;
    const auto out = temp_path("det_" + tag + ".txt"), pairs = temp_path("pairs_" + tag + ".txt");
    g.replace(g.find("OUT"), 3, out.string());
    g.replace(g.find("PAIRS"), 5, pairs.string());
    RunResult r = run_graph(g, deterministic());
    REQUIRE(r.exit_code == 0);
    return read_file(out) + "--\n" + read_file(pairs);
  };
  const std::string first = run_to("1"), second = run_to("2");
  CHECK(first == second);
  CHECK(lines(first).size() > 40);
}

TEST_CASE("a cycle through a latched input runs and feeds back") {
  const auto out = temp_path("cycle.txt");
  const std::string g = "components:\n  src: {type: counter_source, params: {count: 5, rate_hz: 10}}\n"
                        "  acc: {type: accumulator}\n  loop: {type: relay}\n  rec: {type: recorder, params: {path: " +
                        out.string() +
                        "}}\nconnections: [src.out -> acc.in, acc.out -> loop.in, loop.out -> acc.feedback, acc.out -> rec.in]\n";
  REQUIRE(run_graph(g, deterministic()).exit_code == 0);
  auto l = lines(read_file(out));
  REQUIRE(l.size() == 5);
  // score_k = k + score_{k-1}: 0, 1, 3, 6, 10
  std::vector<double> want = {0, 1, 3, 6, 10};
  for (int i = 0; i < 5; ++i) {
    std::stringstream ss(l[i]);
    long long st;
    int seq;
    double score;
    ss >> st >> seq >> score;
    CHECK(score == want[i]);
  }
}

TEST_CASE("inputs of a sync group are paired by stamp, and unpaired ones are dropped") {
  const auto out = temp_path("pairs.txt");
  const std::string g = "components:\n  src: {type: counter_source, params: {count: 12, rate_hz: 10}}\n"
                        "  poses: {type: pose_source, params: {count: 12, rate_hz: 10, skip: 3}}\n"
                        "  pairs: {type: pair_recorder, params: {path: " + out.string() +
                        "}}\nconnections: [src.out -> pairs.a, poses.out -> pairs.b]\n";
  RunResult r = run_graph(g, deterministic());
  REQUIRE(r.exit_code == 0);
  auto l = lines(read_file(out));
  CHECK(l.size() == 8);  // every third pose is missing
  for (const auto& s : l) {
    std::stringstream ss(s);
    long long a, b;
    ss >> a >> b;
    CHECK(a == b);
  }
}

TEST_CASE("a throwing component stops the graph and is named") {
  const auto out = temp_path("throw.txt");
  const std::string g = "components:\n  src: {type: counter_source, params: {count: 10}}\n"
                        "  bad: {type: thrower, params: {fail_at: 4}}\n  rec: {type: recorder, params: {path: " +
                        out.string() + "}}\nconnections: [src.out -> bad.in, bad.out -> rec.in]\n";
  RunResult r = run_graph(g, deterministic());
  CHECK(r.exit_code == 1);
  CHECK(r.reason.find("component 'bad' (thrower) failed in process(): deliberate failure at message 4") !=
        std::string::npos);
  CHECK(lines(read_file(out)).size() == 4);
}

TEST_CASE("with on_error: restart the component is restarted and the graph goes on") {
  const auto out = temp_path("restart.txt");
  const std::string g = "settings: {on_error: restart, max_restarts: 2}\ncomponents:\n"
                        "  src: {type: counter_source, params: {count: 10}}\n"
                        "  bad: {type: thrower, params: {fail_at: 4}}\n  rec: {type: recorder, params: {path: " +
                        out.string() + "}}\nconnections: [src.out -> bad.in, bad.out -> rec.in]\n";
  RunResult r = run_graph(g, deterministic());
  CHECK(r.exit_code == 0);
  CHECK(lines(read_file(out)).size() == 9);  // only message 4 is lost
  auto bad = std::find_if(r.stats.begin(), r.stats.end(), [](auto& s) { return s.name == "bad"; });
  REQUIRE(bad != r.stats.end());
  CHECK(bad->restarts == 1);
  CHECK(bad->failures == 1);
}

TEST_CASE("a component can end the run with a reason") {
  const auto out = temp_path("stop.txt");
  const std::string g = "components:\n  src: {type: counter_source, params: {count: 1000}}\n"
                        "  rec: {type: recorder, params: {path: " + out.string() +
                        ", stop_after: 7}}\nconnections: [src.out -> rec.in]\n";
  RunResult r = run_graph(g, deterministic());
  CHECK(r.exit_code == 0);
  CHECK(r.reason.find("component 'rec' asked to stop: recorded enough") != std::string::npos);
  CHECK(lines(read_file(out)).size() == 7);
}

TEST_CASE("a configure() failure names the component") {
  const std::string g = "components:\n  src: {type: counter_source}\n"
                        "  rec: {type: recorder, params: {path: /nonexistent/dir/x.txt}}\nconnections: [src.out -> rec.in]\n";
  RunResult r = run_graph(g, deterministic());
  CHECK(r.exit_code == 1);
  CHECK(r.reason.find("component 'rec' (recorder) failed in configure(): cannot write") != std::string::npos);
}

TEST_CASE("the duration bounds a deterministic run") {
  const auto out = temp_path("duration.txt");
  RunOptions o = deterministic();
  o.duration_s = 0.5;
  RunResult r = run_graph(chain_graph(out.string(), 1000), o);
  CHECK(r.reason.find("duration") != std::string::npos);
  CHECK(lines(read_file(out)).size() == 26);  // ticks at 0, 20 ms, ..., 500 ms
}

TEST_CASE("queues drop by policy when full") {
  auto run_policy = [&](const std::string& policy) {
    const auto out = temp_path("drops_" + policy + ".txt");
    const std::string g = "components:\n  src: {type: counter_source, params: {count: 1}}\n"
                          "  burst: {type: burst, params: {n: 5}}\n"
                          "  rec: {type: recorder, params: {path: " + out.string() +
                          "}}\nconnections:\n  - src.out -> burst.in\n  - burst.out -> rec.in: {depth: 2, policy: " +
                          policy + "}\n";
    RunResult r = run_graph(g, deterministic());
    REQUIRE(r.exit_code == 0);
    auto rec = std::find_if(r.stats.begin(), r.stats.end(), [](auto& s) { return s.name == "rec"; });
    CHECK(rec->dropped == 3);
    std::vector<double> scores;
    for (const auto& l : lines(read_file(out))) {
      std::stringstream ss(l);
      long long st;
      int seq;
      double score;
      ss >> st >> seq >> score;
      scores.push_back(score);
    }
    return scores;
  };
  CHECK(run_policy("drop_newest") == std::vector<double>{0, 1});
  CHECK(run_policy("drop_oldest") == std::vector<double>{3, 4});
}

TEST_CASE("threaded mode delivers every message of a chain") {
  const auto out = temp_path("threaded.txt");
  RunOptions o;
  o.threads = 2;
  RunResult r = run_graph(chain_graph(out.string(), 30, 1000), o);
  CHECK(r.exit_code == 0);
  auto l = lines(read_file(out));
  REQUIRE(l.size() == 30);
  for (int i = 0; i < 30; ++i) CHECK(l[i].find(" " + std::to_string(i) + " ") != std::string::npos);
}

namespace {

// Three images from image_source (with `params` added) to image_check: its
// lines 'same-object red-pixel'.
std::vector<std::string> image_chain(const std::string& file, const std::string& params) {
  const auto out = temp_path(file);
  const std::string g = "components:\n  cam: {type: image_source, params: {count: 3" + params + "}}\n"
                        "  check: {type: image_check, params: {path: " + out.string() +
                        "}}\nconnections: [cam.image -> check.image]\n";
  REQUIRE(run_graph(g, deterministic()).exit_code == 0);
  return lines(read_file(out));
}

}  // namespace

TEST_CASE("images travel between components without a copy") {
  const auto l = image_chain("images.txt", "");
  REQUIRE(l.size() == 3);
  CHECK(l[0] == "1 0");
  CHECK(l[2] == "1 6");
}

TEST_CASE("a loan published twice stops the graph, naming the component and the port") {
  const std::string g = "components:\n  cam: {type: image_source, params: {count: 3, loan: true, twice: true}}\n"
                        "  check: {type: image_check, params: {path: /dev/null}}\nconnections: [cam.image -> check.image]\n";
  const RunResult r = run_graph(g, deterministic());
  CHECK(r.exit_code != 0);
  CHECK(r.reason.find("cam") != std::string::npos);
  CHECK(r.reason.find("'image' a loan that was already published") != std::string::npos);
}

TEST_CASE("a loan published on an output the component did not declare stops the graph, naming the port") {
  const std::string g = "components:\n  cam: {type: image_source, params: {count: 3, loan: true, publish_on: imag}}\n"
                        "  check: {type: image_check, params: {path: /dev/null}}\nconnections: [cam.image -> check.image]\n";
  const RunResult r = run_graph(g, deterministic());
  CHECK(r.exit_code != 0);
  CHECK(r.reason.find("component 'cam' published on undeclared output 'imag'") != std::string::npos);
}

TEST_CASE("a loaned image read only in this process is an ordinary message, shared uncopied") {
  const auto l = image_chain("loaned_images.txt", ", loan: true");
  REQUIRE(l.size() == 3);
  CHECK(l[0] == "1 0");
  CHECK(l[2] == "1 6");
}

namespace {

// A transport that lends one buffer at a time and records what becomes of
// each loan; send() counts the messages it would have copied.
class LendingBridge final : public EdgeBridge {
 public:
  int sends = 0, written = 0, given_back = 0, lent = 0;
  std::vector<int> red;  // pixel (10, 10), red channel, of each written image
  int edges_asked = 0;
  std::string type_asked;
  void send(const ConnectionDecl&, const AnyMessage&) override { ++sends; }
  void attach(const ConnectionDecl&, std::function<void(AnyMessage)>) override {}
  LoanAny loan(const std::vector<const ConnectionDecl*>& edges, std::string_view type) override {
    // Called on the executor's worker thread: noted here, checked by the test.
    edges_asked = static_cast<int>(edges.size());
    type_asked = std::string(type);
    if (out_) return {};  // still lent: the executor falls back to the heap
    out_ = true;
    ++lent;
    LoanAny a;
    a.sample = buffer_.get();
    a.finish = [this](bool publish) {
      out_ = false;
      if (!publish) return void(++given_back);
      ++written;
      red.push_back(buffer_->data()[(10 * 640 + 10) * 3 + 2]);
    };
    return a;
  }

 private:
  std::unique_ptr<msg::Image> buffer_ = std::make_unique<msg::Image>();
  bool out_ = false;
};

// Process a of cam (an image_source with `cam_params`, loaning) -> check
// in process b, its remote edge through `bridge`.
RunResult run_lending_camera(const std::string& cam_params, LendingBridge& bridge) {
  const std::string g = "components:\n  cam: {type: image_source, process: a, params: {loan: true, " + cam_params +
                        "}}\n  check: {type: image_check, process: b, params: {path: /dev/null}}\n"
                        "connections: [cam.image -> check.image]\n";
  const auto graph = resolve_text(g);  // the executor keeps a reference to it
  RunOptions o;
  o.process = "a";
  Executor ex(graph, tipflow::test::test_registry(), o, &bridge);
  return ex.run();
}

}  // namespace

TEST_CASE("a loaned image whose reader is another process goes to the transport's buffer, uncopied, and one not published goes back") {
  LendingBridge bridge;
  const RunResult r = run_lending_camera("count: 6, keep_every: 2", bridge);
  INFO(r.reason);
  REQUIRE(r.exit_code == 0);
  CHECK(bridge.edges_asked == 1);
  CHECK(bridge.type_asked == MessageTraits<msg::Image>::name);
  CHECK(bridge.lent == 6);
  CHECK(bridge.sends == 0);        // no copy through send()
  CHECK(bridge.written == 3);      // images 0, 2, 4, filled in the transport's buffer
  CHECK(bridge.red == std::vector<int>{0, 6, 12});
  CHECK(bridge.given_back == 3);   // 1, 3, 5: dropped unpublished
}

namespace {

// A transport that keeps what attach() is given and counts detach() calls.
class AttachingBridge final : public EdgeBridge {
 public:
  std::vector<std::function<void(AnyMessage)>> targets;
  int detached = 0;
  void send(const ConnectionDecl&, const AnyMessage&) override {}
  void attach(const ConnectionDecl&, std::function<void(AnyMessage)> deliver) override {
    targets.push_back(std::move(deliver));
  }
  void detach() override {
    ++detached;
    targets.clear();
  }
};

}  // namespace

TEST_CASE("an executor going away detaches from its transport, which may outlive it with messages still arriving") {
  // Process b: a remote input from a's source, and a local chain that ends the run.
  const std::string g = "components:\n  remote: {type: counter_source, process: a, params: {count: 5}}\n"
                        "  local: {type: counter_source, process: b, params: {count: 1}}\n"
                        "  from_a: {type: recorder, process: b, params: {path: /dev/null}}\n"
                        "  from_b: {type: recorder, process: b, params: {path: /dev/null, stop_after: 1}}\n"
                        "connections: [remote.out -> from_a.in, local.out -> from_b.in]\n";
  const auto graph = resolve_text(g);
  AttachingBridge bridge;
  RunOptions o;
  o.process = "b";
  {
    Executor ex(graph, tipflow::test::test_registry(), o, &bridge);
    const RunResult r = ex.run();
    INFO(r.reason);
    REQUIRE(r.exit_code == 0);
    CHECK(bridge.targets.size() == 1);  // from_a's input
    CHECK(bridge.detached == 0);        // still running its inputs until it goes
  }
  CHECK(bridge.detached == 1);
}

TEST_CASE("a transport's loan published on an undeclared output goes back, and the error names the port") {
  LendingBridge bridge;
  const RunResult r = run_lending_camera("count: 3, publish_on: imag", bridge);
  CHECK(r.exit_code != 0);
  CHECK(r.reason.find("component 'cam' published on undeclared output 'imag'") != std::string::npos);
  CHECK(bridge.lent == 1);
  CHECK(bridge.written == 0);
  CHECK(bridge.given_back == 1);
}

namespace {

// A transport whose one remote input is delivered by the test's own thread,
// standing for a data-sharing reader's listener thread (or, with `own`
// false, for a receiving thread that other readers share).
class OwnThreadBridge final : public EdgeBridge {
 public:
  explicit OwnThreadBridge(bool own) : own_(own) {}
  void send(const ConnectionDecl&, const AnyMessage&) override {}
  // Called as the run wires the graph, on the executor's thread.
  void attach(const ConnectionDecl&, std::function<void(AnyMessage)> deliver) override {
    std::lock_guard lk(m_);
    target_ = std::move(deliver);
    cv_.notify_all();
  }
  bool delivers_on_own_thread(const ConnectionDecl&) const override { return own_; }
  bool on_own_thread_now() const override { return own_; }
  // The executor's delivery function, once it has attached.
  std::function<void(AnyMessage)> target() {
    std::unique_lock lk(m_);
    cv_.wait_for(lk, std::chrono::seconds(10), [&] { return static_cast<bool>(target_); });
    return target_;
  }

 private:
  bool own_;
  std::mutex m_;
  std::condition_variable cv_;
  std::function<void(AnyMessage)> target_;
};

AnyMessage detection(std::uint64_t seq) {
  auto d = std::make_shared<msg::TipDetection>();
  d->seq(seq);
  d->candidates().push_back(msg::TipCandidate());
  return make_any<msg::TipDetection>(std::shared_ptr<const msg::TipDetection>(std::move(d)));
}

// The recorder's lines so far, each split into its words.
std::vector<std::vector<std::string>> recorded(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(read_file(p));
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (w.size() == 5) out.push_back(w);
  }
  return out;
}

// Process b of a graph whose recorder `rec` (writing `path`, with
// `rec_params` besides) is fed over `connection` from a counter in process
// a, delivered by an OwnThreadBridge: run on a thread of its own, and
// stopped and joined however the test ends (a failed REQUIRE too).
struct RemoteRecorderRun {
  RemoteRecorderRun(const std::filesystem::path& path, const std::string& rec_params, const std::string& connection,
                    bool own)
      : bridge(own),
        graph(resolve_text("components:\n  remote: {type: counter_source, process: a}\n"
                           "  rec: {type: recorder, process: b, params: {path: " + path.string() + ", thread: true" +
                           rec_params + "}}\nconnections:\n  - " + connection + "\n")),
        ex(graph, tipflow::test::test_registry(), options(), &bridge),
        run([this] { result = ex.run(); }) {}
  ~RemoteRecorderRun() {
    if (!run.joinable()) return;
    ex.request_stop("the test ended");
    run.join();
  }
  static RunOptions options() {
    RunOptions o;
    o.process = "b";
    o.threads = 2;
    return o;
  }
  OwnThreadBridge bridge;
  ResolvedGraph graph;
  Executor ex;
  RunResult result;
  std::thread run;
};

}  // namespace

TEST_CASE("a remote input whose reader has a thread of its own runs its idle component on that thread, and a shared one wakes a worker") {
  const std::string me = std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
  for (const bool own : {true, false}) {
    INFO("the reader's thread is " << (own ? "its own" : "shared"));
    const auto path = temp_path(own ? "own_thread.txt" : "shared_thread.txt");
    std::filesystem::remove(path);  // a previous run's lines
    RemoteRecorderRun rr(path, ", stop_after: 5", "remote.out -> rec.in", own);
    const auto deliver = rr.bridge.target();
    REQUIRE(deliver);
    // Message 0 may arrive before the run has begun: it then waits in the
    // queue for a worker. Each later one is sent once the one before it is
    // recorded.
    std::vector<bool> at_once;
    for (std::uint64_t k = 0; k < 5; ++k) {
      deliver(detection(k));
      at_once.push_back(recorded(path).size() == k + 1);
      const auto t0 = std::chrono::steady_clock::now();
      while (recorded(path).size() < k + 1 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
        std::this_thread::sleep_for(std::chrono::milliseconds(2));  // waiting for the record, not for time
      REQUIRE(recorded(path).size() == k + 1);
    }
    rr.run.join();
    CHECK(rr.result.exit_code == 0);
    const auto lines = recorded(path);
    REQUIRE(lines.size() == 5);
    // From message 2 on: message 0 may have gone to a worker, which writes
    // its record a moment before it lets go of the node, so message 1 may
    // still find the node busy.
    for (std::size_t k = 2; k < 5; ++k) {
      // Its own thread: the component ran there, before deliver returned.
      // (A worker may be as quick, so `at_once` says nothing when shared.)
      if (own) CHECK(at_once[k]);
      CHECK((lines[k][4] == me) == own);
    }
  }
}

TEST_CASE("request_stop_when_idle ends a live run only once what was delivered has been processed") {
  // A live process whose feeders have all finished: the last messages may
  // still wait in a component's queue (on a loaded machine, the last image
  // of a DDS test did). Asked to stop when idle, the run processes them
  // first, and ends with the reason given.
  const auto path = temp_path("stop_when_idle.txt");
  std::filesystem::remove(path);
  RemoteRecorderRun rr(path, "", "remote.out -> rec.in: {depth: 8}", false);
  const auto deliver = rr.bridge.target();
  REQUIRE(deliver);
  for (std::uint64_t k = 0; k < 6; ++k) deliver(detection(k));
  rr.ex.request_stop_when_idle("every process feeding this one has finished");
  rr.run.join();
  CHECK(rr.result.exit_code == 0);
  CHECK(rr.result.reason == "every process feeding this one has finished");
  const auto lines = recorded(path);
  REQUIRE(lines.size() == 6);
  for (std::size_t k = 0; k < 6; ++k) CHECK(lines[k][1] == std::to_string(k));  // each once, in order
}
