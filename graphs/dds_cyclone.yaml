# For the DDS interoperability test: process cam publishes eight 640x480 BGR
# images on tipflow/dds_cyclone/source/image; the `viewer` process is never
# started by tipflow: a Cyclone DDS subscriber stands in for it on the topic.
name: dds_cyclone
components:
  source: {type: image_source, process: cam, params: {count: 8, rate_hz: 10}}
  viewer: {type: image_check, process: viewer, params: {path: /dev/null}}
connections:
  - source.image -> viewer.image: {depth: 8}
transport:
  peer_timeout: 60
