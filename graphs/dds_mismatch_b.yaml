# See dds_mismatch_a.yaml: here source.out carries hand poses (paired in
# process b with local ticks).
name: dds_mismatch
components:
  source: {type: pose_source, process: a, params: {count: 5}}
  ticks: {type: counter_source, process: b, params: {count: 5}}
  sink: {type: pair_recorder, process: b, params: {path: /dev/null}}
connections:
  - source.out -> sink.b
  - ticks.out -> sink.a
transport:
  peer_timeout: 20
