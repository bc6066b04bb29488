#pragma once

// The two sides of the latency benchmark, each run in its own process.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace tipflow::transport::bench {

inline constexpr const char* kNsA = "tfdds_bench_alpha";
inline constexpr const char* kNsB = "tfdds_bench_beta";
// The first seqs of each run are dropped while discovery, caches and the
// receiving side settle: at least 20, and at least half a second's worth
// (a tipflow sink may still be starting its executor then; what arrived
// meanwhile waits in the reader's cache and shows as a burst of late samples).
inline constexpr std::uint64_t kMinWarmup = 20;
inline constexpr double kWarmupSeconds = 0.5;

// One received sample: its seq and its one-way latency in ns.
struct Sample {
  std::int64_t seq = 0;
  std::int64_t latency_ns = 0;
};

struct Case {
  std::string name;
  bool image = false;   // 640x480x3 image, else the 64-byte TipDetection
  bool netns = false;   // the two sides in two namespaces, over the veth pair
  int samples = 0;      // sent per run, seqs 0 .. samples-1
  double rate_hz = 0;
  // tipflow's source fills a heap message, which the bridge copies into the
  // writer's loan, instead of filling the loan (Context::loan) itself.
  bool heap_source = false;
  // tipflow's reader copies each image out of the writer's pool
  // (transport.read_in_place: false) instead of handing it over in place.
  bool copy_out = false;
  // How long a sink waits for the last seq: samples lost at the start
  // (sent before the reader matched) must not stall the run.
  double sink_timeout_s() const { return samples / rate_hz + 20.0; }
  std::uint64_t warmup() const {
    return std::max<std::uint64_t>(kMinWarmup, static_cast<std::uint64_t>(kWarmupSeconds * rate_hz));
  }
};

std::vector<Case> cases(int image_samples, int small_samples, bool with_netns);

// Sources return an exit code; sinks what they received, until the last seq.
int tipflow_source(const Case& c);
std::vector<Sample> tipflow_sink(const Case& c);
int raw_source(const Case& c);
std::vector<Sample> raw_sink(const Case& c);

// Namespaces kNsA (198.18.0.1/24) and kNsB (198.18.0.2/24) joined by a veth
// pair, both ends up; false when they cannot be made (not root).
bool make_namespaces();
void remove_namespaces();

// CLOCK_MONOTONIC in ns: one clock for every process of the machine.
std::int64_t mono_ns();

}  // namespace tipflow::transport::bench
