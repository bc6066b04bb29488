# Two "machines" (network namespaces in the tests): the source on host alpha,
# relay and recorder on host beta, discovering each other by initial peers.
name: dds_two_hosts
args:
  out: {default: /tmp/dds_two_hosts.txt, doc: the recorder's output file}
  count: {default: "50", doc: how many messages}
components:
  source:
    type: counter_source
    process: src
    params: {count: "${count}", rate_hz: 200}
  relay:
    type: relay
    process: mid
  recorder:
    type: recorder
    process: sink
    params: {path: "${out}"}
connections:
  - source.out -> relay.in: {depth: 16}
  - relay.out -> recorder.in: {depth: 16}
processes:
  src: {host: alpha}
  mid: {host: beta}
  sink: {host: beta}
transport:
  discovery: initial_peers
  hosts: {alpha: 198.18.0.1, beta: 198.18.0.2}
  initial_peers: [198.18.0.1, 198.18.0.2]
  peer_timeout: 60
