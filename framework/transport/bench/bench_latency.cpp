// One-way latency between two processes: a 640x480x3 image and a 64-byte
// message (a TipDetection with one candidate: 56 B of CDR plus the 4 B
// encapsulation), through tipflow (source component -> executor -> DDS
// bridge -> executor -> sink component) and through raw Fast DDS in its best
// configuration (on one host data-sharing with loans for the plain image and
// a zero-copy take; between hosts the compact image, only the used bytes),
// on one host and across two network namespaces joined by a veth pair. Each side runs in a forked process; the send time travels in the
// message's stamp (CLOCK_MONOTONIC is one clock for every process, and for
// every network namespace, of a machine). Needs root for the namespaces.
// The machine's load changes from second to second (other users of the two
// cores), so raw and tipflow take turns: each case runs in `rounds` rounds,
// raw then tipflow, and the figures pool every round.
//
// usage: tipflow_dds_bench_latency [image_samples=300] [small_samples=2000] [rounds=3] [case filter]
// (the filter, a part of a case's name, runs only the cases that contain it)
// The one-host image runs three ways in tipflow: filled in the writer's loan
// and read in place (the default), the same copied out by the reader
// (transport.read_in_place: false), and published from the heap.
#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "bench_common.hpp"

namespace tb = tipflow::transport::bench;

namespace {

// Runs `side` in a child process, in network namespace `ns` if given.
pid_t spawn(const std::string& ns, const std::function<int()>& side) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  if (!ns.empty()) {
    const int fd = open(("/var/run/netns/" + ns).c_str(), O_RDONLY);
    if (fd < 0 || setns(fd, CLONE_NEWNET) != 0) {
      std::perror("setns");
      _exit(2);
    }
  }
  _exit(side());
}

// The sink writes its samples into a pipe; the parent reads them.
std::vector<tb::Sample> run_pair(const tb::Case& c, bool raw, bool have_ns) {
  const std::string ns_a = have_ns ? tb::kNsA : "", ns_b = have_ns && c.netns ? tb::kNsB : ns_a;
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t sink = spawn(ns_b, [&] {
    close(fds[0]);
    const auto lat = raw ? tb::raw_sink(c) : tb::tipflow_sink(c);
    const auto* p = reinterpret_cast<const char*>(lat.data());
    std::size_t left = lat.size() * sizeof(tb::Sample);
    while (left > 0) {
      const ssize_t n = write(fds[1], p, left);
      if (n <= 0) return 1;
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    return 0;
  });
  const pid_t source = spawn(ns_a, [&] {
    close(fds[0]);
    close(fds[1]);
    return raw ? tb::raw_source(c) : tb::tipflow_source(c);
  });
  close(fds[1]);
  std::vector<tb::Sample> lat;
  tb::Sample v;
  while (read(fds[0], &v, sizeof v) == static_cast<ssize_t>(sizeof v)) lat.push_back(v);
  close(fds[0]);
  waitpid(source, nullptr, 0);
  waitpid(sink, nullptr, 0);
  return lat;
}

struct Stats {
  double median_us = 0, p99_us = 0;
  std::size_t n = 0, lost = 0;
};

// Pools the rounds' samples past the warm-up seqs.
Stats stats(const std::vector<std::vector<tb::Sample>>& rounds, std::size_t sent_per_round, std::uint64_t warmup) {
  Stats s;
  std::vector<std::int64_t> v;
  for (const auto& r : rounds) {
    std::size_t got = 0;
    for (const auto& x : r)
      if (x.seq >= static_cast<std::int64_t>(warmup)) v.push_back(x.latency_ns), ++got;
    s.lost += sent_per_round - std::min(sent_per_round, got);
  }
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  s.median_us = v[v.size() / 2] * 1e-3;
  s.p99_us = v[std::min(v.size() - 1, v.size() * 99 / 100)] * 1e-3;
  return s;
}

std::string first_line(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return "";
  char buf[128] = {};
  const bool got = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  std::string s = got ? buf : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The kernel's DAMON monitor, where it runs, wakes every sampling interval
// and holds a CPU for milliseconds (1-5.6 ms every 0.51 s on the VM these
// figures come from, seen with `perf sched timehist`): on two cores that
// is the late tail of every case. Said before the figures, so that a reader
// of them knows.
void note_kdamonds() {
  const std::string root = "/sys/kernel/mm/damon/admin/kdamonds/";
  const int n = std::atoi(first_line(root + "nr_kdamonds").c_str());
  for (int i = 0; i < n; ++i) {
    const std::string k = root + std::to_string(i) + "/";
    if (first_line(k + "state") != "on") continue;
    const std::string c = k + "contexts/0/";
    std::printf("note: kernel DAMON monitor kdamond.%d is on (%s, sampling every %s us); its runs delay whatever "
                "they find on their CPU\n",
                i, first_line(c + "operations").c_str(), first_line(c + "monitoring_attrs/intervals/sample_us").c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int image_n = argc > 1 ? std::atoi(argv[1]) : 300;
  const int small_n = argc > 2 ? std::atoi(argv[2]) : 2000;
  const int rounds = std::max(1, argc > 3 ? std::atoi(argv[3]) : 3);
  const std::string only = argc > 4 ? argv[4] : "";
  const bool have_ns = tb::make_namespaces();
  note_kdamonds();
  std::printf("%-48s %8s %6s %12s %12s %8s\n", "case", "samples", "lost", "median [us]", "p99 [us]", "vs raw");
  std::fflush(stdout);  // not again from the forked sides
  for (tb::Case c : tb::cases(image_n, small_n, have_ns)) {
    if (c.name.find(only) == std::string::npos) continue;
    const std::size_t measured = static_cast<std::size_t>(std::max(1, c.samples / rounds));
    const std::uint64_t warmup = c.warmup();
    c.samples = static_cast<int>(measured + warmup);  // per round
    // On one host the image also runs two other ways: with the reader
    // copying each image out of the writer's pool, as tipflow did before it
    // read them in place; and with a source that publishes a heap message
    // (copied into the loan by the bridge), as a component that does not use
    // Context::loan does.
    const bool one_host_image = c.image && !c.netns;
    tb::Case heap = c, copied = c;
    heap.heap_source = true;
    copied.copy_out = true;
    std::vector<std::vector<tb::Sample>> raw_rounds, tf_rounds, heap_rounds, copied_rounds;
    for (int r = 0; r < rounds; ++r) {
      raw_rounds.push_back(run_pair(c, true, have_ns));
      tf_rounds.push_back(run_pair(c, false, have_ns));
      if (one_host_image) {
        copied_rounds.push_back(run_pair(copied, false, have_ns));
        heap_rounds.push_back(run_pair(heap, false, have_ns));
      }
    }
    const Stats raw = stats(raw_rounds, measured, warmup);
    std::printf("%-48s %8zu %6zu %12.1f %12.1f %8s\n", ("raw Fast DDS, " + c.name).c_str(), raw.n, raw.lost,
                raw.median_us, raw.p99_us, "");
    auto row = [&](const std::string& name, const Stats& tf) {
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, "%.2fx", raw.median_us > 0 ? tf.median_us / raw.median_us : 0.0);
      std::printf("%-48s %8zu %6zu %12.1f %12.1f %8s\n", name.c_str(), tf.n, tf.lost, tf.median_us, tf.p99_us, ratio);
    };
    row("tipflow, " + c.name + (one_host_image ? ", loaned" : ""), stats(tf_rounds, measured, warmup));
    if (one_host_image) {
      row("tipflow, " + c.name + ", loaned, copied out", stats(copied_rounds, measured, warmup));
      row("tipflow, " + c.name + ", heap", stats(heap_rounds, measured, warmup));
    }
    std::fflush(stdout);
  }
  if (have_ns) tb::remove_namespaces();
  return 0;
}
