// One graph over several processes and "machines" (network namespaces), run
// through the `tipflow` command as a user would.
#include <dirent.h>

// For the listener below, which removes this run's files when it passes.
#define CATCH_CONFIG_EXTERNAL_INTERFACES
#include <catch2/catch.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>

#include "netns.hpp"
#include "tipflow/transport/dds_bridge.hpp"

namespace tt = tipflow::transport::test;
namespace fs = std::filesystem;

namespace {

const std::string kBin = std::string(TIPFLOW_BINARY_DIR) + "/bin/tipflow";
const std::string kPlugins = " --plugin-path " + std::string(TIPFLOW_BINARY_DIR) + "/tests/plugins/good";
const std::string kGraphs = std::string(TIPFLOW_SOURCE_DIR) + "/graphs/";
// The transport's own test components (pattern_image_source, pattern_image_check).
const std::string kDdsPlugins = " --plugin-path " + std::string(TIPFLOW_BINARY_DIR) + "/tests/plugins/dds";

// This test process's files (graphs, logs, recordings): one directory per
// process, because ctest runs each test case in a process of its own.
fs::path tmp_dir() { return fs::temp_directory_path() / ("tipflow_dds_test_" + std::to_string(getpid())); }

std::string tmp(const std::string& name) {
  const fs::path dir = tmp_dir();
  fs::create_directories(dir);
  return (dir / name).string();
}

// When the run passes, its files go; when it fails they stay for reading, and
// the run says where they are.
struct TmpDirCleanup : Catch::TestEventListenerBase {
  using TestEventListenerBase::TestEventListenerBase;
  void testRunEnded(const Catch::TestRunStats& stats) override {
    std::error_code ec;
    if (!fs::exists(tmp_dir(), ec)) return;
    if (stats.totals.assertions.failed == 0 && stats.totals.testCases.failed == 0)
      fs::remove_all(tmp_dir(), ec);
    else
      Catch::cout() << "this run's files are kept in " << tmp_dir().string() << "\n";
  }
};

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = tmp(name);
  std::ofstream(path) << text;
  return path;
}

// stamp, seq and score of each recorded message: what crosses the edges
// (the recorder's fourth column, "same object", is true only in-process).
std::vector<std::string> recorded(const std::string& path) {
  std::vector<std::string> out;
  for (const auto& l : tt::lines(path)) out.push_back(l.substr(0, l.rfind(' ')));
  return out;
}

// The same graph with every component in process src: the one-process run.
std::vector<std::string> reference_run(const tt::Netns& ns, const std::string& graph, const std::string& out,
                                       const std::string& extra = "") {
  const std::string cmd = ns.exec(kBin + " run " + kGraphs + graph + kPlugins + " --deterministic --arg out=" + out +
                                  " --set relay.process=src --set recorder.process=src" + extra + " >" + out +
                                  ".log 2>&1");
  INFO(cmd);
  REQUIRE(tt::sh(cmd) == 0);
  return recorded(out);
}

pid_t child_running(pid_t parent, const std::string& process) {
  DIR* d = opendir("/proc");
  pid_t found = -1;
  while (dirent* e = readdir(d)) {
    const pid_t pid = std::atoi(e->d_name);
    if (pid <= 0) continue;
    std::ifstream st("/proc/" + std::string(e->d_name) + "/stat");
    std::string comm, state;
    pid_t pid_read = 0, ppid = 0;
    st >> pid_read >> comm >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream cl("/proc/" + std::string(e->d_name) + "/cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(cl)), {});
    if (cmdline.find(std::string("--process") + '\0' + process + '\0') != std::string::npos) found = pid;
  }
  closedir(d);
  return found;
}

// The pid of `process`, a child of the supervisor `run`, once it is running.
pid_t running_child(const tt::Background& run, const std::string& process) {
  pid_t pid = -1;
  REQUIRE(tt::eventually([&] { return (pid = child_running(run.pid(), process)) > 0; }, 5));
  return pid;
}

}  // namespace

CATCH_REGISTER_LISTENER(TmpDirCleanup)

TEST_CASE("split into three processes, a lock-step run records what the one-process run records") {
  tt::Netns ns("chain");
  const auto ref = reference_run(ns, "dds_chain.yaml", tmp("chain_ref.txt"));
  REQUIRE(ref.size() == 50);
  const std::string out = tmp("chain_split.txt");
  tt::Background run(ns.exec(kBin + " run " + kGraphs + "dds_chain.yaml" + kPlugins + " --deterministic --arg out=" + out),
                     tmp("chain_split.log"));
  const int code = run.wait(120);
  INFO(run.log());
  REQUIRE(code == 0);
  CHECK(recorded(out) == ref);
  CHECK(run.log().find("every peer has matched") != std::string::npos);
}

namespace {

// "  name  type  N runs, M published" lines of a run's summary, sorted: what
// each component did, whichever process printed it.
std::vector<std::string> component_summary(const std::string& log) {
  std::vector<std::string> out;
  std::istringstream in(log);
  for (std::string l; std::getline(in, l);)
    if (l.rfind("  ", 0) == 0 && l.find(" runs, ") != std::string::npos) out.push_back(l);
  std::sort(out.begin(), out.end());
  return out;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

const std::string kDemoArgs = " --deterministic --no-status";

// graphs/sim_demo.yaml in one process in `ns`, for `tool`, its report in `dir`; its log.
std::string demo_in_one_process(const tt::Netns& ns, const std::string& tool, const std::string& dir) {
  fs::remove_all(dir);
  tt::Background run(ns.exec(kBin + " run " + kGraphs + "sim_demo.yaml" + kDemoArgs + " --arg tool=" + tool +
                             " --arg report=" + dir),
                     dir + ".log");
  const int code = run.wait(300);
  INFO(run.log());
  REQUIRE(code == 0);
  return run.log();
}

// A split run of the demo did what the one-process run did: the report (the
// estimate, its errors against the truth, the servo errors) and the plots
// are the same files, and every component ran as often and published as much.
void check_same_demo(const std::string& tool, const std::string& one, const std::string& one_log,
                     const std::string& split, const std::string& split_log) {
  for (const std::string& f : {"report_" + tool + ".yaml", "fig11_" + tool + ".png", "servo_error_" + tool + ".png"}) {
    INFO(f);
    REQUIRE(fs::exists(fs::path(one) / f));
    REQUIRE(fs::exists(fs::path(split) / f));
    CHECK(file_bytes(fs::path(one) / f) == file_bytes(fs::path(split) / f));
  }
  CHECK(file_bytes(fs::path(one) / ("report_" + tool + ".yaml")).find("estimate_error_mm") != std::string::npos);
  const auto s1 = component_summary(one_log);
  CHECK(s1.size() == 8);
  CHECK(component_summary(split_log) == s1);
}

}  // namespace

TEST_CASE("the simulated robot's demo split into three processes gives the one-process run's outputs, byte for byte") {
  tt::Netns ns("simdemo");
  const std::string one = tmp("demo_one"), three = tmp("demo_three");
  const std::string one_log = demo_in_one_process(ns, "brush", one);
  fs::remove_all(three);
  tt::Background b(ns.exec(kBin + " run " + kGraphs + "sim_demo_distributed.yaml" + kDemoArgs +
                           " --arg tool=brush --arg report=" + three),
                   tmp("demo_three.log"));
  const int cb = b.wait(300);
  INFO(b.log());
  REQUIRE(cb == 0);
  // Three processes, each its share of the components, met in lock-step.
  CHECK(b.log().find("tipflow run [perception]: every peer has matched") != std::string::npos);
  CHECK(b.log().find("process 'control' ended the run: component 'behaviour' asked to stop") != std::string::npos);
  check_same_demo("brush", one, one_log, three, b.log());
}

TEST_CASE("the demo on two machines (network namespaces), camera and detection on one, the rest on the other, gives the one-process run's outputs") {
  tt::Netns alpha("demoa"), beta("demob");
  tt::link_pair(alpha, beta);
  const std::string one = tmp("hosts_one"), two = tmp("hosts_two");
  const std::string one_log = demo_in_one_process(beta, "screwdriver", one);
  fs::remove_all(two);
  const std::string graph = kBin + " run " + kGraphs + "sim_demo_two_hosts.yaml" + kDemoArgs +
                            " --arg tool=screwdriver --arg report=" + two;
  tt::Background b(beta.exec(graph + " --host beta"), tmp("hosts_two_b.log"));
  tt::Background a(alpha.exec(graph + " --host alpha"), tmp("hosts_two_a.log"));
  const int ca = a.wait(300), cb = b.wait(300);
  INFO(a.log() << "\n---\n" << b.log());
  REQUIRE(ca == 0);
  REQUIRE(cb == 0);
  CHECK(a.log().find("tipflow run [perception]: every peer has matched") != std::string::npos);
  CHECK(b.log().find("tipflow run [hal]: every peer has matched") != std::string::npos);
  check_same_demo("screwdriver", one, one_log, two, a.log() + b.log());
}

namespace {

// graphs/dds_chain.yaml (src -> mid -> sink) in lock-step in `ns`, with no
// end in sight, once 20 of its messages have been recorded; `tag` names its
// files.
std::unique_ptr<tt::Background> endless_lockstep_chain(const tt::Netns& ns, const std::string& tag) {
  const std::string out = tmp(tag + ".txt");
  fs::remove(out);
  auto run = std::make_unique<tt::Background>(ns.exec(kBin + " run " + kGraphs + "dds_chain.yaml" + kPlugins +
                                                      " --deterministic --arg count=100000000 --arg out=" + out),
                                              tmp(tag + ".log"));
  REQUIRE(tt::eventually([&] { return tt::lines(out).size() >= 20; }));
  return run;
}

}  // namespace

TEST_CASE("a deterministic run whose process is killed stops the others, naming it, instead of hanging") {
  tt::Netns ns("lockkill");
  const auto run = endless_lockstep_chain(ns, "lockkill");
  kill(running_child(*run, "mid"), SIGKILL);
  const int code = run->wait(60);
  INFO(run->log());
  CHECK(code == 128 + SIGKILL);
  // Its restart policy (on_failure) does not apply: a fresh process cannot rejoin the steps.
  CHECK(run->log().find("process 'mid' ended with code 137; a deterministic (lock-step) run cannot take a restarted "
                        "process back") != std::string::npos);
  CHECK(run->log().find("restarting it") == std::string::npos);
  // Stopped after a process of this host died, the others leave without
  // closing DDS (Fast DDS 2.9 once crashed closing a port the dead one wrote to).
  CHECK(run->log().find("tipflow run [src]: a process of this host died: leaving without closing DDS") !=
        std::string::npos);
  CHECK(run->log().find("died of signal") == std::string::npos);
  CHECK(run->log().find("fatal signal") == std::string::npos);
}

TEST_CASE("a process that crashes reports its stack, the run ends with its code, and a peer that crashes while the others stop is named") {
  tt::Netns ns("crash");
  const auto run = endless_lockstep_chain(ns, "crash");
  const pid_t mid = running_child(*run, "mid"), sink = running_child(*run, "sink");
  // sink is frozen first, so that it is still there to crash once mid's
  // crash has made the supervisor stop the others; thawed, its pending
  // SIGSEGV comes before the SIGTERM it was sent (lower signals first, and
  // SIGTERM is blocked, taken only by its signal thread).
  kill(sink, SIGSTOP);
  kill(mid, SIGSEGV);
  const bool mid_ended = tt::eventually([&] { return run->log().find("process 'mid' ended with code") != std::string::npos; }, 30);
  kill(sink, SIGSEGV);
  kill(sink, SIGCONT);
  const int code = run->wait(60);
  const std::string log = run->log();
  INFO(log);
  REQUIRE(mid_ended);
  CHECK(code == 128 + SIGSEGV);
  CHECK(log.find("process 'mid' ended with code 139; a deterministic (lock-step) run cannot take a restarted") !=
        std::string::npos);
  CHECK(log.find("tipflow run [mid]: fatal signal SIGSEGV; the stack of the thread it hit:") != std::string::npos);
  CHECK(log.find("tipflow run [sink]: fatal signal SIGSEGV; the stack of the thread it hit:") != std::string::npos);
  CHECK(log.find("(end of the crash report)") != std::string::npos);
  CHECK(log.find("process 'sink' died of signal 11 (Segmentation fault) while the others stopped") != std::string::npos);
  CHECK(log.find("process 'src' died of signal") == std::string::npos);
}

TEST_CASE("two machines (network namespaces) discover each other by initial peers and run the chain") {
  tt::Netns alpha("alpha"), beta("beta");
  tt::link_pair(alpha, beta);
  const auto ref = reference_run(alpha, "dds_two_hosts.yaml", tmp("hosts_ref.txt"), " --host alpha");
  REQUIRE(ref.size() == 50);
  const std::string out = tmp("hosts_split.txt");
  const std::string args = kPlugins + " --deterministic --arg out=" + out;
  // beta first: startup order must not matter.
  tt::Background b(beta.exec(kBin + " run " + kGraphs + "dds_two_hosts.yaml --host beta" + args), tmp("hosts_b.log"));
  tt::Background a(alpha.exec(kBin + " run " + kGraphs + "dds_two_hosts.yaml --host alpha" + args), tmp("hosts_a.log"));
  const int ca = a.wait(120), cb = b.wait(120);
  INFO(a.log() << "\n---\n" << b.log());
  REQUIRE(ca == 0);
  REQUIRE(cb == 0);
  CHECK(recorded(out) == ref);
}

TEST_CASE("images cross machines as CompactImage with only their used bytes, intact, and data-shared on the writer's host") {
  tt::Netns alpha("img_alpha"), beta("img_beta");
  const auto veth = tt::link_pair(alpha, beta);
  const std::string near = tmp("img_near.txt"), far = tmp("img_far.txt");
  fs::remove(near);
  fs::remove(far);
  // One output, read on its own host (near) and on the other (far): the
  // bridge writes the data-shared Image topic and the CompactImage topic.
  const std::string graph = write_file("dds_images.yaml", R"(name: dds_images
components:
  source: {type: pattern_image_source, process: cam, params: {count: 8, rate_hz: 50}}
  near: {type: pattern_image_check, process: near, params: {path: )" + near + R"(}}
  far: {type: pattern_image_check, process: far, params: {path: )" + far + R"(}}
connections:
  - source.image -> near.image: {depth: 4}
  - source.image -> far.image: {depth: 4}
processes:
  cam: {host: alpha}
  near: {host: alpha}
  far: {host: beta}
transport:
  discovery: initial_peers
  hosts: {alpha: 198.18.0.1, beta: 198.18.0.2}
  initial_peers: [198.18.0.1, 198.18.0.2]
  peer_timeout: 60
)");
  const std::uint64_t tx0 = tt::if_counter(alpha, veth.a, "tx_bytes");
  const std::string args = kDdsPlugins + " --deterministic";
  tt::Background b(beta.exec(kBin + " run " + graph + " --host beta" + args), tmp("img_b.log"));
  tt::Background a(alpha.exec(kBin + " run " + graph + " --host alpha" + args), tmp("img_a.log"));
  const int ca = a.wait(120), cb = b.wait(120);
  const std::uint64_t sent = tt::if_counter(alpha, veth.a, "tx_bytes") - tx0;
  INFO(a.log() << "\n---\n" << b.log());
  REQUIRE(ca == 0);
  REQUIRE(cb == 0);
  // Every field and byte checked by the receiving component, in order, none lost
  // (the source cycles through 640x480 BGR, 320x240 grey and, as image 5, 1280x960 BGR).
  std::vector<std::string> want;
  for (int k = 0; k < 8; ++k)
    want.push_back(std::to_string(k) + (k == 5 ? " 1280 960" : k % 2 ? " 320 240" : " 640 480") + " ok");
  CHECK(tt::lines(far) == want);
  CHECK(tt::lines(near) == want);
  // The used bytes crossed the veth, not the plain type's 3.6 MB per image.
  const std::uint64_t used = 4 * 921600 + 3 * 76800 + 3686400, plain = 8 * 3686400ull;
  INFO("bytes sent by alpha: " << sent);
  CHECK(sent >= used);
  CHECK(sent < plain / 2);
}

TEST_CASE("an image filled in a loan goes to its reader on this host from the writer's own buffer, intact, and with a reader in its own process too, from the heap") {
  tt::Netns ns("loan");
  for (const bool local_reader : {false, true}) {
    const std::string tag = local_reader ? "loan_mixed" : "loan_only";
    const std::string near = tmp(tag + "_near.txt"), self = tmp(tag + "_self.txt");
    fs::remove(near);
    fs::remove(self);
    std::string graph = "name: dds_" + tag + "\ncomponents:\n"
                        "  source: {type: pattern_image_source, process: cam, params: {count: 20, rate_hz: 20, loan: true}}\n"
                        "  near: {type: pattern_image_check, process: near, params: {path: " + near + "}}\n";
    if (local_reader) graph += "  self: {type: pattern_image_check, process: cam, params: {path: " + self + "}}\n";
    // Depth 2: the writer's pool is small, so its samples are reused, images of other sizes in them.
    graph += "connections:\n  - source.image -> near.image: {depth: 2}\n";
    if (local_reader) graph += "  - source.image -> self.image: {depth: 2}\n";
    graph += "transport: {peer_timeout: 60}\n";
    // Not lock-step (a deterministic run publishes every message one way): threaded, as a live camera runs.
    tt::Background run(ns.exec(kBin + " run " + write_file(tag + ".yaml", graph) + kDdsPlugins), tmp(tag + ".log"));
    const int code = run.wait(120);
    INFO(run.log());
    REQUIRE(code == 0);
    std::vector<std::string> want;
    for (int k = 0; k < 20; ++k)
      want.push_back(std::to_string(k) + (k == 5 ? " 1280 960" : k % 2 ? " 320 240" : " 640 480") + " ok");
    CHECK(tt::lines(near) == want);
    if (local_reader) {
      CHECK(tt::lines(self) == want);
      CHECK(run.log().find("0 of 20 images published from the transport's loans") != std::string::npos);
    } else {
      CHECK(run.log().find("20 of 20 images published from the transport's loans") != std::string::npos);
    }
    // The other process reads them in place, from the writer's pool (from
    // the loan or from the bridge's copy into one), and none changed.
    CHECK(run.log().find("handed 20 of 20 images to its components in place") != std::string::npos);
    CHECK(run.log().find("the writer reused") == std::string::npos);
  }
}

TEST_CASE("images read in place stay readable after their writer's process has gone, and those the writer reused while a component held them are reported") {
  REQUIRE(tipflow::transport::in_place_hold(1) == 5);
  tt::Netns ns("inplace");
  struct Run {
    int keep;
    bool in_place;
  };
  for (const Run c : {Run{3, true}, Run{12, true}, Run{12, false}}) {
    const bool in_place = c.in_place;
    const std::string tag = std::string(in_place ? "inplace_on" : "inplace_off") + std::to_string(c.keep);
    const std::string near = tmp(tag + "_near.txt"), pid = tmp(tag + "_cam.pid");
    fs::remove(near);
    fs::remove(pid);
    // Depth 1: the writer's pool holds 1 + in_place_hold(1) = 1 + (1 + 4)
    // images (checked: the cases below assume that pool). The checker keeps
    // the last 3 (within it) or 12 (beyond),
    // checking each again as it leaves that window and, for the last ones,
    // after the run, once the writer's process has ended.
    const std::string graph =
        "name: dds_" + tag + "\ncomponents:\n"
        "  source: {type: pattern_image_source, process: cam, params: {count: 20, rate_hz: 20, loan: true, pid_file: " +
        pid + "}}\n"
        "  near: {type: pattern_image_check, process: near, params: {path: " + near +
        ", keep: " + std::to_string(c.keep) + ", writer_pid_file: " + pid + "}}\n"
        "connections:\n  - source.image -> near.image: {depth: 1}\n"
        "transport: {peer_timeout: 60" + (in_place ? "" : ", read_in_place: false") + "}\n";
    tt::Background run(ns.exec(kBin + " run " + write_file(tag + ".yaml", graph) + kDdsPlugins), tmp(tag + ".log"));
    const int code = run.wait(120);
    INFO(run.log());
    REQUIRE(code == 0);  // no crash reading a kept image after its writer went
    std::vector<std::string> arrived, late_ok, late_changed;
    bool writer_gone = false;
    for (const auto& l : tt::lines(near)) {
      if (l == "writer gone") writer_gone = true;
      else if (l.rfind("writer ", 0) == 0) continue;
      else if (l.rfind("late ", 0) != 0) arrived.push_back(l);
      else if (l.size() > 3 && l.compare(l.size() - 3, 3, " ok") == 0) late_ok.push_back(l);
      else late_changed.push_back(l);
    }
    CHECK(writer_gone);
    // Depth 1 is KEEP_LAST 1: on a loaded machine the writer can replace an
    // image the reader has not yet taken (the run says how many; measured:
    // 1 of 20 while two detection jobs shared the two cores). Or the reader
    // takes it but the checker's depth-1 queue replaces it before the
    // checker runs (the summary's "dropped"; measured: 1 of 20 with the test
    // suite beside two detection jobs). None may go unreported, and every
    // one taken is checked.
    const std::string& log = run.log();
    std::size_t lost = 0, dropped = 0;
    std::smatch m;
    if (std::regex_search(log, m, std::regex(R"(took (\d+) messages; (\d+) others in between never reached it)")))
      lost = std::stoul(m[2]);
    if (std::regex_search(log, m, std::regex(R"(near +pattern_image_check +\d+ runs, \d+ published, (\d+) dropped)")))
      dropped = std::stoul(m[1]);
    const std::size_t taken = arrived.size();
    // What the reader took and handed on: the checker's, and those its queue dropped.
    const std::string all = std::to_string(taken + dropped);
    INFO("taken " << taken << ", reported never taken " << lost << ", dropped from the checker's queue " << dropped);
    REQUIRE(taken + lost + dropped == 20);
    // Each image was intact when it arrived: what the reader took it is.
    for (const auto& l : arrived) CHECK(l.compare(l.size() - 3, 3, " ok") == 0);
    CHECK(late_ok.size() + late_changed.size() == taken);
    // The newest is as written, after its writer's process has gone.
    CHECK(std::find(late_ok.begin(), late_ok.end(), "late 19 ok") != late_ok.end());
    INFO("keep " << c.keep << ", read_in_place " << in_place);
    const std::string key = "; the writer reused ";  // the end-of-run line, not the warning at the switch
    const auto at = log.find(key);
    if (in_place && c.keep == 3 && at == std::string::npos) {
      // Within the pool: every image in place and intact, the last three
      // still so through the reader's own mapping after the writer's process,
      // and with it Fast DDS's mapping of its pool here, has gone.
      CHECK(log.find("handed " + all + " of " + all + " images to its components in place") != std::string::npos);
      CHECK(late_changed.empty());
    } else if (in_place && c.keep == 3) {
      // The hold is counted in the writer's images: where the reader's
      // process was kept off the cores while the writer went on (measured:
      // the suite beside two detection jobs on two cores), three kept images
      // outlived the pool, and the writer reused some. Then the switch to
      // copying is said, and none of the images the checker found changed
      // goes unreported: the reader counts each image the writer may have
      // reused while it was held, the checker those it did rewrite before
      // their last check (measured: 3 counted, 2 found changed).
      CHECK(log.find("its images are copied out from now on") != std::string::npos);
      const std::size_t reported = std::stoul(log.substr(at + key.size()));
      CHECK(reported >= 1);
      CHECK(late_changed.size() <= reported);
      WARN("the reader fell behind the writer's pool: " << reported << " kept images reported reused, "
                                                          << late_changed.size() << " found changed");
    } else if (in_place) {
      // Kept for 12 of the writer's images in a pool of 6: the first one
      // found reused (image 0, as image 12 arrived) turned the reader to
      // copying, said at once; the reader's count of those reused equals
      // the checker's, and the images after the switch are intact.
      CHECK(log.find("its images are copied out from now on") != std::string::npos);
      CHECK(!late_changed.empty());
      CHECK(late_changed.size() < taken);
      REQUIRE(at != std::string::npos);
      CHECK(std::stoul(log.substr(at + key.size())) == late_changed.size());
      const std::string handed = "handed " + std::to_string(late_changed.size()) + " of " + all + " images";
      CHECK(log.find(handed) != std::string::npos);
    } else {
      // Copied out, a kept image is the component's own.
      CHECK(late_changed.empty());
      CHECK(at == std::string::npos);
      CHECK(log.find("in place") == std::string::npos);
    }
  }
}

TEST_CASE("by default DDS stays on loopback: not one packet leaves by another interface") {
  // Namespace `quiet` runs the processes; its veth end (to namespace `peer`)
  // has an IPv4 address and is up, so a participant that did not keep to
  // loopback would announce itself or send data on it.
  tt::Netns quiet("quiet"), peer("quiet_peer");
  const auto veth = tt::link_pair(quiet, peer);
  const std::string dets = tmp("quiet_dets.txt"), images = tmp("quiet_images.txt");
  fs::remove(dets);
  fs::remove(images);
  // Two processes, the default transport (no `transport:` keys but the wait).
  const std::string graph = write_file("dds_quiet.yaml", R"(name: dds_quiet
components:
  source: {type: counter_source, process: a, params: {count: 100000, rate_hz: 200}}
  cam: {type: pattern_image_source, process: a, params: {count: 100000, rate_hz: 20}}
  recorder: {type: recorder, process: b, params: {path: )" + dets + R"(}}
  check: {type: pattern_image_check, process: b, params: {path: )" + images + R"(}}
connections:
  - source.out -> recorder.in: {depth: 16}
  - cam.image -> check.image: {depth: 2}
transport: {peer_timeout: 60}
)");
  const std::uint64_t tx0 = tt::if_counter(quiet, veth.a, "tx_packets");
  const std::uint64_t rx0 = tt::if_counter(peer, veth.b, "rx_packets");
  tt::Background run(quiet.exec(kBin + " run " + graph + kPlugins + kDdsPlugins + " --no-status"), tmp("quiet.log"));
  // Until data flows on both edges: discovery, matching and data all happened.
  const bool flowed = tt::eventually([&] { return tt::lines(dets).size() >= 200 && tt::lines(images).size() >= 10; });
  run.signal(SIGTERM);
  const int code = run.wait(30);
  const std::uint64_t tx = tt::if_counter(quiet, veth.a, "tx_packets") - tx0;
  const std::uint64_t rx = tt::if_counter(peer, veth.b, "rx_packets") - rx0;
  INFO(run.log());
  REQUIRE(flowed);
  CHECK(code == 0);
  for (const auto& l : tt::lines(images)) CHECK(l.find(" ok") != std::string::npos);
  CHECK(tx == 0);
  CHECK(rx == 0);
  // The counter does count: one datagram to the peer (an ARP request first).
  tt::sh(quiet.exec("bash -c 'echo probe > /dev/udp/198.18.0.2/9' 2>/dev/null"));
  CHECK(tt::eventually([&] { return tt::if_counter(quiet, veth.a, "tx_packets") > tx0; }, 5));
}

// The seqs the relay says it forwarded first, one per start, in order.
std::vector<std::string> first_forwarded(const std::string& log) {
  std::vector<std::string> out;
  const std::string key = "relay: first message seq ";
  for (auto p = log.find(key); p != std::string::npos; p = log.find(key, p + 1))
    out.push_back(log.substr(p + key.size(), log.find('\n', p) - p - key.size()));
  return out;
}

bool recorded_seq(const std::string& path, const std::string& seq) {
  for (const auto& l : tt::lines(path)) {
    std::istringstream in(l);
    std::string stamp, s;
    in >> stamp >> s;
    if (s == seq) return true;
  }
  return false;
}

// graphs/dds_chain.yaml written as `name` with the depths of its two edges
// (source -> relay, relay -> recorder) set to these.
std::string chain_with_depths(const std::string& name, const std::string& to_relay, const std::string& to_recorder) {
  std::string chain = file_bytes(kGraphs + "dds_chain.yaml");
  for (const auto& [edge, depth] : {std::pair<std::string, std::string>{"source.out -> relay.in: {depth: 16}", to_relay},
                                    {"relay.out -> recorder.in: {depth: 16}", to_recorder}}) {
    REQUIRE(chain.find(edge) != std::string::npos);
    chain.replace(chain.find(edge) + edge.size() - 3, 2, depth);
  }
  return write_file(name, chain);
}

// A reader's report line of `process` on `topic` in a run's log, its three
// counts (cmd_run.cpp, print_reader_losses); found false when there is none.
struct ReaderReport {
  bool found = false;
  long long taken = 0, missing = 0, before_first = 0, after_last = 0;
  std::string line;
};
ReaderReport reader_report(const std::string& log, const std::string& process, const std::string& topic) {
  ReaderReport r;
  const std::string head = "tipflow run [" + process + "]: the DDS reader of " + topic + " ";
  const auto at = log.find(head);
  if (at == std::string::npos) return r;
  r.found = true;
  r.line = log.substr(at, log.find('\n', at) - at);
  std::smatch m;
  if (std::regex_search(r.line, m, std::regex(R"(took (\d+) messages)"))) r.taken = std::stoll(m[1]);
  if (std::regex_search(r.line, m, std::regex(R"(; (\d+) others in between never reached it)"))) r.missing = std::stoll(m[1]);
  if (std::regex_search(r.line, m, std::regex(R"(; (\d+) had been written before the first)"))) r.before_first = std::stoll(m[1]);
  if (std::regex_search(r.line, m, std::regex(R"(; (\d+) written after the last it took)"))) r.after_last = std::stoll(m[1]);
  return r;
}

// The Fast DDS shared-memory segments (fastrtps_ and 16 hex digits) in a
// namespace's own /dev/shm.
std::vector<std::string> shm_segments(const tt::Netns& ns) {
  std::vector<std::string> out;
  const std::regex segment("fastrtps_[0-9a-f]{16}");
  for (const auto& e : fs::directory_iterator(ns.shm_dir()))
    if (std::regex_match(e.path().filename().string(), segment)) out.push_back(e.path().filename().string());
  return out;
}

// The chain of chain_with_depths run live (supervised) in `ns` with `args`,
// once 20 of its messages have been recorded; `tag` names its graph, its
// recording (`out`) and its log.
struct LiveChain {
  std::string out;
  std::unique_ptr<tt::Background> run;
};
LiveChain live_chain(const tt::Netns& ns, const std::string& tag, const std::string& to_relay,
                     const std::string& to_recorder, const std::string& args) {
  LiveChain c{tmp(tag + ".txt"), nullptr};
  fs::remove(c.out);
  const std::string graph = chain_with_depths(tag + "_chain.yaml", to_relay, to_recorder);
  c.run = std::make_unique<tt::Background>(
      ns.exec(kBin + " run " + graph + kPlugins + " --no-status " + args + " --arg out=" + c.out), tmp(tag + ".log"));
  REQUIRE(tt::eventually([&] { return tt::lines(c.out).size() >= 20; }));
  return c;
}

TEST_CASE("a process killed with SIGKILL is restarted by the supervisor and the pipeline resumes") {
  tt::Netns ns("restart");
  // The chain with room for the burst a restarted relay takes and forwards:
  // what queued at its reader (up to 64) while it waited for its peers, and
  // what arrives meanwhile, four times over at the recorder. A message
  // dropped there would be the bounded queues' doing, not a match's.
  const auto chain = live_chain(ns, "restart", "64", "256", "--arg count=100000 --arg rate=100 --set relay.say_first=true");
  const std::string& out = chain.out;
  tt::Background& run = *chain.run;
  kill(running_child(run, "mid"), SIGKILL);
  REQUIRE(tt::eventually([&] { return run.log().find("restarting it (1 of 3)") != std::string::npos; }, 10));
  const std::size_t after_kill = tt::lines(out).size();
  // The restarted relay matches again and messages flow on.
  CHECK(tt::eventually([&] { return tt::lines(out).size() >= after_kill + 30; }));
  run.signal(SIGTERM);
  const int code = run.wait(30);
  INFO(run.log());
  CHECK(code == 0);
  CHECK(run.log().find("process mid             exit code 0, 1 restarts") != std::string::npos);
  // The restarted relay keeps off the shared-memory port its killed
  // predecessor left (kRestartEnv).
  CHECK(run.log().find("tipflow run [mid]: restarted (1): DDS participant number ") != std::string::npos);
  CHECK(run.log().find("a shared-memory port of its own, not its predecessor's") != std::string::npos);
  // A process of this host was killed: each leaves without closing DDS, and none crashes.
  CHECK(run.log().find("tipflow run [src]: a process of this host died: leaving without closing DDS") !=
        std::string::npos);
  CHECK(run.log().find("fatal signal") == std::string::npos);
  // No message replaced in a queue: the executors' (a summary's "dropped";
  // a source's ticks missed under load are not messages) and the DDS
  // readers' (a reader joining the running source is counted apart).
  CHECK(run.log().find(" dropped") == std::string::npos);
  CHECK(run.log().find("never reached it") == std::string::npos);
  // Not one message is lost to a reader that has not yet matched the
  // relay's writer: the restarted relay waits for the recorder to match its
  // own writer, not the killed one's, so even its first message arrives.
  // The restarted relay's reader joined the running source: what the source
  // wrote before is reported apart from any loss.
  const auto joined = reader_report(run.log(), "mid", "tipflow/dds_chain/source/out");
  CHECK(joined.found);
  CHECK(joined.before_first > 0);
  CHECK(joined.missing == 0);
  const auto firsts = first_forwarded(run.log());
  REQUIRE(firsts.size() == 2);
  CHECK(recorded_seq(out, firsts[0]));
  CHECK(recorded_seq(out, firsts[1]));
  // The killed relay's segment, and those of the processes that then left
  // without closing DDS, are removed at the end.
  CHECK(run.log().find(" in /dev/shm that processes which died had left") != std::string::npos);
  CHECK(shm_segments(ns).empty());
}

TEST_CASE("a process that stops while its peers still send to it exits cleanly, its executor detached first") {
  // The recorder's process asks to stop after 50 of 3000 messages sent at
  // 1 kHz: its executor goes away while messages keep arriving on its DDS
  // reader, which outlives it. Before the executor detached, such a message
  // reached the destroyed executor: with detach() left out, this test failed
  // 4 times in 4, the sink's process dying of SIGSEGV (exit 139) in at least
  // one of its three runs each time.
  //
  // Both edges hold every message: the relay's process starts only when the
  // recorder's reader has matched its writer, and meanwhile the source may
  // already send (it waits for the relay's reader, not for the whole chain).
  // With the graph's depth of 16, a slow match on a loaded machine once let
  // all but 16 of the 3000 messages be replaced before the relay ran.
  tt::Netns ns("detach");
  const std::string out = tmp("detach.txt");
  const std::string log = tmp("detach.log");
  const std::string graph = chain_with_depths("detach_chain.yaml", "3000", "3000");
  const std::string cmd = ns.exec(kBin + " run " + graph + kPlugins +
                                  " --no-status --arg count=3000 --arg rate=1000 --arg out=" + out +
                                  " --set recorder.stop_after=50 >" + log + " 2>&1");
  INFO(cmd);
  for (int run = 0; run < 3; ++run) {
    fs::remove(out);
    const int code = tt::sh(cmd);
    const std::string text = file_bytes(log);
    INFO(text);
    CHECK(code == 0);
    CHECK(text.find("process sink            exit code 0") != std::string::npos);
    CHECK(tt::lines(out).size() == 50);
  }
}

namespace {

// The number after `key` in `text` (the first such), or -1.
long long number_after(const std::string& text, const std::string& key) {
  const auto p = text.find(key);
  return p == std::string::npos ? -1 : std::atoll(text.c_str() + p + key.size());
}

}  // namespace

TEST_CASE("what a DDS reader never took is reported: a recorder stopped (SIGSTOP) while its writer goes on") {
  // The live chain at 2 kHz, depth 16 to the recorder. The recorder's
  // process is frozen after 20 messages, so what the relay writes meanwhile
  // overflows the shared-memory port and the writer's KEEP_LAST 16; it thaws
  // once the source has sent all 1500 and left. DDS says nothing of the
  // replaced messages; the recorder's process must. The relay's input holds
  // 3000, so that it forwards them all even after a slow start (with 16, the
  // relay once forwarded only 337, which the port held through the freeze).
  tt::Netns ns("lost");
  const auto chain = live_chain(ns, "lost", "3000", "16", "--arg count=1500 --arg rate=2000");
  const std::string& out = chain.out;
  tt::Background& run = *chain.run;
  const pid_t sink = running_child(run, "sink");
  kill(sink, SIGSTOP);
  const bool src_left = tt::eventually([&] { return child_running(run.pid(), "src") < 0; }, 60);
  kill(sink, SIGCONT);
  REQUIRE(src_left);
  const int code = run.wait(120);
  const std::string log = run.log();
  INFO(log);
  CHECK(code == 0);
  const auto sink_report = reader_report(log, "sink", "tipflow/dds_chain/relay/out");
  REQUIRE(sink_report.found);
  INFO(sink_report.line);
  CHECK(sink_report.line.find("(from process 'mid', depth 16)") != std::string::npos);
  CHECK(sink_report.missing > 0);
  CHECK(sink_report.taken >= static_cast<long long>(tt::lines(out).size()));
  // Everything the relay wrote is taken or reported, and so is everything
  // the source wrote to the relay (whose reader was never frozen, but may
  // have had its queue replaced while its process waited for the recorder:
  // then it says so too).
  const long long forwarded = number_after(log.substr(log.find("  relay ")), " runs, ");
  CHECK(sink_report.taken + sink_report.missing + sink_report.before_first + sink_report.after_last == forwarded);
  const auto mid_report = reader_report(log, "mid", "tipflow/dds_chain/source/out");
  if (mid_report.found) {
    INFO(mid_report.line);
    CHECK(mid_report.taken + mid_report.missing + mid_report.before_first + mid_report.after_last == 1500);
  }
}

namespace {

// A source in process src feeding a recorder in process sink, each run on
// its own (`--process`), so that no supervisor restarts either.
std::string two_process_chain(const std::string& name, const std::string& peer_timeout) {
  return write_file(name, R"(name: dds_pair
args:
  out: {default: /dev/null}
  count: {default: "100000"}
components:
  source: {type: counter_source, process: src, params: {count: "${count}", rate_hz: 200}}
  recorder: {type: recorder, process: sink, params: {path: "${out}"}}
connections:
  - source.out -> recorder.in: {depth: 64}
transport:
  peer_timeout: )" + peer_timeout + "\n");
}

}  // namespace

TEST_CASE("a process whose feeder goes without finishing waits for it to come back, and past transport.peer_timeout ends with code 4") {
  tt::Netns ns("gone");
  const std::string out = tmp("gone.txt");
  fs::remove(out);
  // peer_timeout 60 lets the feeder come back; 10 is still long enough for
  // the first match (it bounds that wait too).
  const bool comes_back = GENERATE(true, false);
  const std::string graph = two_process_chain("gone.yaml", comes_back ? "60" : "10");
  tt::Background sink(ns.exec(kBin + " run " + graph + kPlugins + " --process sink --arg out=" + out), tmp("gone_sink.log"));
  tt::Background first(ns.exec(kBin + " run " + graph + kPlugins + " --process src"), tmp("gone_src1.log"));
  REQUIRE(tt::eventually([&] { return tt::lines(out).size() >= 5; }));
  // Stopped by a signal, the source does not say it finished: its
  // participant is deleted, which is all the recorder sees.
  first.signal(SIGTERM);
  CHECK(first.wait(60) == 0);
  // Its participant's disposal is sent once, best effort: if it is lost,
  // the recorder learns of the source's end from its lease (20 s) instead.
  const auto said_either = [&](const std::string& before, const std::string& after) {
    const std::string log = sink.log();
    for (const char* how : {"its DDS participant was deleted: it was stopped or failed, or its end was lost on the way",
                            "its DDS lease ran out: killed, hung or cut off"})
      if (log.find(before + how + after) != std::string::npos) return true;
    return false;
  };
  if (!comes_back) {
    const int cs = sink.wait(90);
    INFO(sink.log());
    CHECK(cs == 4);
    CHECK(said_either("process 'src', which feeds this one, went without finishing (",
                      ") and was not back within transport.peer_timeout (10 s): this process ends with code 4"));
    return;
  }
  CHECK(tt::eventually([&] {
    return said_either("process 'src', which feeds this one, went without saying it had finished (",
                       "); waiting for it to come back (at most transport.peer_timeout, 60 s)\n");
  }));
  tt::Background second(ns.exec(kBin + " run " + graph + kPlugins + " --process src --arg count=30"),
                        tmp("gone_src2.log"));
  const int c2 = second.wait(60), cs = sink.wait(60);
  INFO(sink.log() << "\n---\n" << second.log());
  CHECK(c2 == 0);
  CHECK(cs == 0);
  CHECK(sink.log().find("tipflow run [sink]: process 'src' is back") != std::string::npos);
  CHECK(sink.log().find("every process feeding this one has finished") != std::string::npos);
  // The second source's 30, numbered from 0 again, after the first's
  // (the second waited for the recorder to match it before it sent).
  const auto rec = tt::lines(out);
  REQUIRE(rec.size() >= 35);
  const auto seq = [&](std::size_t i) { return std::stol(rec[i].substr(rec[i].find(' ') + 1)); };
  for (std::size_t k = 0; k < 30; ++k) CHECK(seq(rec.size() - 30 + k) == static_cast<long>(k));
  CHECK(seq(rec.size() - 31) >= 4);
}

TEST_CASE("a process that gives up for a lost feeder says so, and the process it feeds stops at once, naming the cause") {
  // The chain src -> mid -> sink, each run on its own; peer_timeout 10.
  tt::Netns ns("gaveup");
  const std::string out = tmp("gaveup.txt");
  fs::remove(out);
  std::string chain = file_bytes(kGraphs + "dds_chain.yaml");
  const std::string timeout = "peer_timeout: 60";
  REQUIRE(chain.find(timeout) != std::string::npos);
  chain.replace(chain.find(timeout), timeout.size(), "peer_timeout: 10");
  const std::string graph = write_file("gaveup_chain.yaml", chain);
  const auto run = [&](const std::string& process, const std::string& extra) {
    return std::make_unique<tt::Background>(
        ns.exec(kBin + " run " + graph + kPlugins + " --no-status --process " + process + extra),
        tmp("gaveup_" + process + ".log"));
  };
  auto sink = run("sink", " --arg out=" + out);
  auto mid = run("mid", "");
  auto src = run("src", " --arg count=100000 --arg rate=200");
  REQUIRE(tt::eventually([&] { return tt::lines(out).size() >= 5; }));
  src->signal(SIGTERM);
  CHECK(src->wait(60) == 0);
  const int cm = mid->wait(90), cs = sink->wait(30);
  INFO(mid->log() << "\n---\n" << sink->log());
  CHECK(cm == 4);
  CHECK(cs == 4);
  CHECK(mid->log().find("process 'src', which feeds this one, went without finishing (") != std::string::npos);
  // The recorder names the relay and, through it, the source; without the
  // relay's word it would have waited its own 10 s and named the relay only.
  CHECK(sink->log().find("process 'mid', which feeds this one, gave up: process 'src' went without finishing (") !=
        std::string::npos);
  CHECK(sink->log().find("and was not back within transport.peer_timeout (10 s): this process ends with code 4") !=
        std::string::npos);
}

TEST_CASE("processes that disagree on an edge's message type refuse each other, naming both sides") {
  tt::Netns ns("mismatch");
  tt::Background a(ns.exec(kBin + " run " + kGraphs + "dds_mismatch_a.yaml" + kPlugins + " --process a"), tmp("mm_a.log"));
  tt::Background b(ns.exec(kBin + " run " + kGraphs + "dds_mismatch_b.yaml" + kPlugins + " --process b"), tmp("mm_b.log"));
  const int ca = a.wait(60), cb = b.wait(60);
  INFO(a.log() << "\n---\n" << b.log());
  CHECK(ca == 3);
  CHECK(cb == 3);
  for (const std::string& log : {a.log(), b.log()}) {
    CHECK(log.find("refused peer on topic tipflow/dds_mismatch/source/out") != std::string::npos);
    CHECK(log.find("process 'a'") != std::string::npos);
    CHECK(log.find("process 'b'") != std::string::npos);
  }
  CHECK(a.log().find("tipflow::msg::TipDetection@v1") != std::string::npos);
  CHECK(a.log().find("tipflow::msg::HandPose@v1") != std::string::npos);
}

#ifdef TIPFLOW_CYCLONE_SUB
TEST_CASE("a Cyclone DDS subscriber receives tipflow's images intact") {
  tt::Netns ns("cyclone");
  const std::string type = tipflow::transport::wire_type_name("tipflow/Image");
  tt::Background sub(ns.exec(std::string(TIPFLOW_CYCLONE_SUB) + " 0 tipflow/dds_cyclone/source/image '" + type + "' 8 60"),
                     tmp("cyclone_sub.log"));
  tt::Background cam(ns.exec(kBin + " run " + kGraphs + "dds_cyclone.yaml" + kPlugins + " --process cam"),
                     tmp("cyclone_cam.log"));
  const int cc = cam.wait(90), cs = sub.wait(90);
  INFO(cam.log() << "\n---\n" << sub.log());
  CHECK(cc == 0);
  REQUIRE(cs == 0);
  CHECK(sub.log().find("of 8 images, the last 7, 0 damaged") != std::string::npos);
}

TEST_CASE("a Cyclone DDS subscriber on another machine receives tipflow's compact images intact") {
  tt::Netns alpha("cyc_alpha"), beta("cyc_beta");
  tt::link_pair(alpha, beta);
  // The viewer process is never started: Cyclone stands in for it on host beta.
  const std::string graph = write_file("dds_cyclone_hosts.yaml", R"(name: dds_cyclone_hosts
components:
  source: {type: image_source, process: cam, params: {count: 8, rate_hz: 10}}
  viewer: {type: image_check, process: viewer, params: {path: /dev/null}}
connections:
  - source.image -> viewer.image: {depth: 8}
processes: {cam: {host: alpha}, viewer: {host: beta}}
transport:
  discovery: initial_peers
  hosts: {alpha: 198.18.0.1, beta: 198.18.0.2}
  initial_peers: [198.18.0.1, 198.18.0.2]
  peer_timeout: 60
)");
  const std::string type = tipflow::transport::wire_type_name("tipflow/Image", nullptr, tipflow::transport::WireForm::Compact);
  tt::Background sub(beta.exec(std::string(TIPFLOW_CYCLONE_SUB) + " 0 tipflow/dds_cyclone_hosts/source/image/compact '" +
                               type + "' 8 60 compact 198.18.0.2 198.18.0.1"),
                     tmp("cyclone_hosts_sub.log"));
  tt::Background cam(alpha.exec(kBin + " run " + graph + kPlugins + " --process cam --host alpha"),
                     tmp("cyclone_hosts_cam.log"));
  const int cc = cam.wait(90), cs = sub.wait(90);
  INFO(cam.log() << "\n---\n" << sub.log());
  CHECK(cc == 0);
  REQUIRE(cs == 0);
  CHECK(sub.log().find("reading tipflow/dds_cyclone_hosts/source/image/compact as tipflow::msg::CompactImage@v1") !=
        std::string::npos);
  CHECK(sub.log().find("of 8 images, the last 7, 0 damaged") != std::string::npos);
}
#endif
