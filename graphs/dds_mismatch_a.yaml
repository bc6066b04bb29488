# With dds_mismatch_b.yaml: two versions of one graph that disagree on the
# type of source.out. Process a writes detections; b expects hand poses.
name: dds_mismatch
components:
  source: {type: counter_source, process: a, params: {count: 5}}
  sink: {type: recorder, process: b, params: {path: /dev/null}}
connections:
  - source.out -> sink.in
transport:
  peer_timeout: 20
