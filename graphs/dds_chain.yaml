# A three-process chain for the DDS transport's tests: numbered detections
# from a source (process src), through a relay (process mid), to a recorder
# (process sink). Run it whole with `tipflow run graphs/dds_chain.yaml
# --plugin-path build/tests/plugins/good`.
name: dds_chain
args:
  out: {default: /tmp/dds_chain.txt, doc: the recorder's output file}
  count: {default: "50", doc: how many messages}
  rate: {default: "200", doc: source rate in Hz}
components:
  source:
    type: counter_source
    process: src
    params: {count: "${count}", rate_hz: "${rate}"}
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
  src: {restart: never}
  mid: {restart: on_failure, max_restarts: 3}
  sink: {restart: never}
transport:
  peer_timeout: 60
