#pragma once

// Launching and supervising the processes of a graph placed on this host:
// each is this program run again with `--process NAME`; restarted per its
// policy (never | on_failure | always, at most max_restarts times); all are
// stopped (SIGTERM, then SIGKILL after a grace period) on request.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <iosfwd>
#include <string>
#include <vector>

#include "tipflow/framework/graph.hpp"

namespace tipflow::transport {

// The value a supervisor's SIGTERM carries (sigqueue) once a process of
// this host has died of a signal: the process stopped by it then leaves
// without closing its DDS participant. Fast DDS 2.9 can crash closing a
// shared-memory port that a dying peer was writing into (seen in CI: SIGSEGV
// in SharedMemTransport::CloseInputChannel under delete_participant).
constexpr int kStopAfterPeerDied = 0x74666c77;

// Set (to the restart's number) in the environment of a process the
// supervisor restarts. Such a process does not take the participant number
// of the shared-memory port its killed predecessor left: Fast DDS 2.9 would
// find that port a zombie and remove its segment, while the peers that knew
// the predecessor go on writing into the removed one and never reach the
// new process (seen once in 14 runs of the restart test; eProsima PR 4728).
constexpr const char* kRestartEnv = "TIPFLOW_RESTART";
// This process's restart number from kRestartEnv; 0 for a first start.
inline int restart_number() {
  const char* r = std::getenv(kRestartEnv);
  return r == nullptr ? 0 : std::max(0, std::atoi(r));
}

struct ChildSpec {
  ProcessDecl process;
  std::vector<std::string> argv;  // argv[0] is the program
};

struct ChildOutcome {
  std::string process;
  int exit_code = 0;     // of its last run; 128+signal if killed
  int restarts = 0;
  bool ended_run = false;  // its failure stopped a lock-step run (the others were stopped for it)
  // One of its runs died of a signal (not the SIGTERM that stops it): that
  // run left its DDS shared memory behind, and the processes stopped after
  // it left without closing DDS (kStopAfterPeerDied).
  bool died = false;
};

// Runs the children until all have ended for good or `stop` becomes true
// (then stops them). Returns each child's outcome. In a `lockstep`
// (deterministic) run no process is restarted: the others are at a step
// that a fresh process cannot rejoin, so one that fails stops them all;
// its outcome is marked `ended_run`, and any other that then dies of a
// signal other than the SIGTERM or SIGKILL sent to stop it is named in `log`.
std::vector<ChildOutcome> supervise(const std::vector<ChildSpec>& children, const std::atomic<bool>& stop,
                                    std::ostream& log, double grace_s = 5.0, bool lockstep = false);

// The Fast DDS shared-memory segments in `dir` whose owner process is gone,
// removed. A participant's segment is `fastrtps_` and 16 random hex digits
// (transport.shm_segment_bytes, 4 MiB by default), and its owner holds an
// exclusive flock on the segment's `_el` file while it lives. A process
// killed, or one that leaves without closing DDS after a peer died
// (kStopAfterPeerDied), leaves both for good: 479 MB of them had piled up
// here from test and manual runs. Written here rather than calling eProsima's
// `fastdds shm clean` (fastdds-tools), which also removes ports: a port's
// number, unlike a segment's name, is reused by the next participant that
// takes it, and the tool releases a port's lock before it removes the files.
// Each segment is removed while its lock is held here, so no live
// participant's segment is ever touched. Data-sharing pools
// (`fast_datasharing_*`) carry no owner lock and are left alone.
struct ShmCleanup {
  int segments = 0;         // removed
  std::uintmax_t bytes = 0;  // their size
  int in_use = 0;           // segments whose owner lives
};
ShmCleanup remove_dead_segments(const std::string& dir = "/dev/shm");

}  // namespace tipflow::transport
