tipflow: 1
name: sim_explore
description: >
  A tool is placed in the simulated hand; the arm turns it through varied
  orientations for about 15 s (200 frames, the paper's exploration) and the
  frames with their hand poses are written as a sequence in the shared format,
  with the simulator's truth.
args:
  tool: {default: bottle, doc: "simulated tool: bottle, cup, brush, screwdriver or marker"}
  out: {default: out/explore, doc: directory the sequence is written to}
  seed: {default: 1, doc: seed of the sensor noise}
  calib_deg: {default: 0.0, doc: "kinematic calibration error of the reported hand pose: constant bias (deg); the truth stays exact"}
  jitter_deg: {default: 0.0, doc: per-frame jitter of the reported hand pose (deg)}
  frames: {default: 200, doc: frames to record}
settings:
  on_error: stop
components:
  hal:
    type: sea_hal
    doc: the simulated Domo arm, 1 kHz SEA control
  behaviour:
    type: tool_use_behaviour
    doc: places the tool, explores, then stops the graph
    params: {explore_only: true, label: "${tool}"}
  camera:
    type: camera
    doc: the head camera, rendering the tool where the arm holds it
    params: {backend: sim, tool: "${tool}", rate_hz: 13.4, seed: "${seed}",
             pose_bias_deg: "${calib_deg}", pose_jitter_deg: "${jitter_deg}"}
  writer:
    type: sequence_writer
    params: {out: "${out}", max_frames: "${frames}"}
connections:
  - hal.state -> behaviour.joint_state
  - behaviour.command -> hal.command
  - hal.hand_pose -> camera.hand_pose
  - camera.image -> writer.image
  - camera.pose -> writer.hand_pose
  - hal.state -> writer.joints
  - camera.truth -> writer.truth
