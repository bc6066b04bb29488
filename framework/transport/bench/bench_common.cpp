#include <time.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "bench_common.hpp"

namespace tipflow::transport::bench {

std::int64_t mono_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

std::vector<Case> cases(int image_samples, int small_samples, bool with_netns) {
  std::vector<Case> out{{"image 640x480x3, one host", true, false, image_samples, 100.0},
                        {"64 B message, one host", false, false, small_samples, 1000.0}};
  if (with_netns) {
    out.push_back({"image 640x480x3, two namespaces", true, true, image_samples, 100.0});
    out.push_back({"64 B message, two namespaces", false, true, small_samples, 1000.0});
  }
  return out;
}

namespace {
int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

// The kernel reports a veth end operationally up a moment after `link set
// up` (link watch); until then Fast DDS does not list its address and
// filters the whitelisted interface out.
bool wait_up(const std::string& ns, const std::string& dev) {
  for (int i = 0; i < 100; ++i) {
    if (sh("ip -n " + ns + " -o link show dev " + dev + " | grep -q 'state UP'") == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}
}  // namespace

// The one-host cases run inside kNsA too, so that the benchmark never
// touches the machine's real network.
bool make_namespaces() {
  remove_namespaces();
  const std::string a = kNsA, b = kNsB;
  if (sh("ip netns add " + a + " 2>/dev/null") != 0 || sh("ip netns add " + b) != 0) return false;
  return sh("ip -n " + a + " link set lo up") == 0 && sh("ip -n " + b + " link set lo up") == 0 &&
         sh("ip link add tfbencha netns " + a + " type veth peer name tfbenchb netns " + b) == 0 &&
         sh("ip -n " + a + " addr add 198.18.0.1/24 dev tfbencha") == 0 &&
         sh("ip -n " + b + " addr add 198.18.0.2/24 dev tfbenchb") == 0 &&
         sh("ip -n " + a + " link set tfbencha up") == 0 && sh("ip -n " + b + " link set tfbenchb up") == 0 &&
         wait_up(a, "tfbencha") && wait_up(b, "tfbenchb");
}

void remove_namespaces() {
  sh(std::string("ip netns del ") + kNsA + " 2>/dev/null");
  sh(std::string("ip netns del ") + kNsB + " 2>/dev/null");
}

}  // namespace tipflow::transport::bench
