// What counting a DDS reader's samples by their writers' sequence numbers
// (seq_gaps.hpp) adds to every message a reader takes: the bridge's lock and
// SeqGaps::saw with a Fast DDS GUID as the key, one writer and four.
#include <fastdds/rtps/common/Guid.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <vector>

#include "tipflow/transport/seq_gaps.hpp"

namespace {

using eprosima::fastrtps::rtps::GUID_t;

double ns_per_sample(int writers, std::int64_t n) {
  std::vector<GUID_t> guids(static_cast<std::size_t>(writers));
  for (int w = 0; w < writers; ++w) {
    guids[w].guidPrefix.value[11] = static_cast<eprosima::fastrtps::rtps::octet>(w + 1);
    guids[w].entityId.value[3] = 0x03;
  }
  tipflow::transport::SeqGaps<GUID_t> gaps;
  std::mutex m;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < n; ++i) {
    std::lock_guard lk(m);
    gaps.saw(guids[static_cast<std::size_t>(i % writers)], i / writers + 1 + (i % 97 == 0));
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  if (gaps.taken() != static_cast<std::uint64_t>(n)) std::printf("(miscounted)\n");
  return ns / static_cast<double>(n);
}

}  // namespace

int main() {
  constexpr std::int64_t n = 10'000'000;
  std::printf("%-44s %10s\n", "case", "ns/sample");
  for (const int writers : {1, 4}) {
    double best = 1e9;
    for (int round = 0; round < 5; ++round) best = std::min(best, ns_per_sample(writers, n));
    std::printf("lock + SeqGaps::saw, %d writer%s (best of 5) %10.1f\n", writers, writers > 1 ? "s" : " ", best);
  }
}
