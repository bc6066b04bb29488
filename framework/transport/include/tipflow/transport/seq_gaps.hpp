#pragma once

// What a DDS reader took from each writer, by the writer's own sequence
// numbers: every write a writer makes gets the next number, so a number
// skipped between two samples taken from that writer is a message this
// reader never took. Nothing else in DDS says so: a KEEP_LAST history
// that replaces its oldest sample, a writer whose own history replaced one
// before it was sent, a best-effort packet lost on the way, and a
// data-shared image overwritten while it was read (type_table.cpp drops it)
// are all silent. A writer's first sample may also come after others that
// were written before this reader took anything of it (a reader that
// joined a running writer, or one whose queue was replaced while its
// process waited for its peers): counted apart, because for a reader that
// joined late they were never meant for it.
#include <cstdint>
#include <map>

namespace tipflow::transport {

template <class WriterKey>
class SeqGaps {
 public:
  // One sample taken from `writer`, its sequence number `seq` (from 1).
  void saw(const WriterKey& writer, std::int64_t seq) {
    ++taken_;
    auto [it, first] = last_.try_emplace(writer, seq);
    if (first) {
      if (seq > 1) before_first_ += static_cast<std::uint64_t>(seq - 1);
      return;
    }
    // Samples of one writer are taken in order; an older one (never seen
    // here) would only say the numbering is not this one's.
    if (seq > it->second + 1) missing_ += static_cast<std::uint64_t>(seq - it->second - 1);
    if (seq > it->second) it->second = seq;
  }
  std::uint64_t taken() const { return taken_; }
  // Skipped between samples taken from the same writer.
  std::uint64_t missing() const { return missing_; }
  // Written by each writer before the first sample taken from it.
  std::uint64_t before_first() const { return before_first_; }
  std::size_t writers() const { return last_.size(); }
  // Written after the last sample taken from each writer, where
  // `written_by(writer)` gives how many that writer wrote (0: unknown).
  template <class F>
  std::uint64_t after_last(F written_by) const {
    std::uint64_t n = 0;
    for (const auto& [w, last] : last_) {
      const std::uint64_t total = written_by(w);
      if (total > static_cast<std::uint64_t>(last)) n += total - static_cast<std::uint64_t>(last);
    }
    return n;
  }

 private:
  std::map<WriterKey, std::int64_t> last_;
  std::uint64_t taken_ = 0, missing_ = 0, before_first_ = 0;
};

}  // namespace tipflow::transport
