#pragma once

// Deterministic runs across processes. In one process, deterministic means a
// fixed order on a simulated clock. Split over processes, each process stays
// deterministic and every cross-process edge becomes lossless and ordered:
// the remote inputs of a process are fed by injected receiver sources (one
// per topic) that publish the next message only once it has arrived, so a
// process advances in lock-step with its inputs. The messages on every edge
// are then the same, in the same order, as in the one-process run, provided
// no component pairs unsynchronised inputs from different processes.
#include "tipflow/framework/graph.hpp"
#include "tipflow/framework/registry.hpp"
#include "tipflow/transport/dds_bridge.hpp"

namespace tipflow::transport {

// Registers the receiver component types (`dds_rx:<message name>`) in `r`.
void register_receivers(Registry& r);

// The graph as `process` runs it in lock-step: each remote topic that feeds
// it is replaced by a receiver component connected to the same inputs.
GraphDecl lockstep_graph(const ResolvedGraph& g, const std::string& process);

// The bridge the receivers take from (set while a lock-step run is on).
void set_lockstep_bridge(DdsBridge* bridge);

}  // namespace tipflow::transport
