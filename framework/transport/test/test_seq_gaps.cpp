// The accounting behind the report of messages a DDS reader never took.
#include <catch2/catch.hpp>

#include "tipflow/transport/seq_gaps.hpp"

using tipflow::transport::SeqGaps;

TEST_CASE("a reader's tally: numbers skipped between one writer's samples are missing, those before its first apart") {
  SeqGaps<int> g;
  for (const std::int64_t s : {1, 2, 3}) g.saw(7, s);
  CHECK(g.taken() == 3);
  CHECK(g.missing() == 0);
  CHECK(g.before_first() == 0);
  // A KEEP_LAST queue of 4 that replaced 4..10 before they were taken.
  for (const std::int64_t s : {11, 12, 13, 14}) g.saw(7, s);
  CHECK(g.missing() == 7);
  // A second writer (a restarted peer) joined when it had written 99: apart,
  // and its numbers do not mix with the first's.
  g.saw(8, 100);
  g.saw(8, 101);
  g.saw(7, 15);
  CHECK(g.before_first() == 99);
  CHECK(g.missing() == 7);
  CHECK(g.writers() == 2);
  CHECK(g.taken() == 10);
  // A number at or below the last one seen is counted as taken, nothing more.
  g.saw(7, 15);
  g.saw(7, 3);
  CHECK(g.missing() == 7);
  g.saw(7, 20);
  CHECK(g.missing() == 11);
}

TEST_CASE("what a writer wrote after the last sample taken from it counts once its count is known") {
  SeqGaps<int> g;
  for (const std::int64_t s : {1, 2, 3, 7}) g.saw(1, s);
  g.saw(2, 5);
  // Unknown counts (0) add nothing; a count at or below the last taken adds nothing.
  CHECK(g.after_last([](int) { return std::uint64_t{0}; }) == 0);
  CHECK(g.after_last([](int w) { return std::uint64_t(w == 1 ? 7 : 4); }) == 0);
  // Writer 1 wrote 10 (8, 9, 10 never came), writer 2 wrote 9 (6..9).
  CHECK(g.after_last([](int w) { return std::uint64_t(w == 1 ? 10 : 9); }) == 7);
  // Gaps between taken samples stay apart from it.
  CHECK(g.missing() == 3);
}
