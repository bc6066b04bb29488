tipflow: 1
name: sim_demo
description: >
  The paper's experiment on the simulated Domo (Kemp & Edsinger 2006, §6): a
  tool is placed in the hand; the arm explores it for about 15 s (200 frames)
  while the multi-scale detector watches it move; the batch estimator puts its
  tip in the hand frame; tipflow then has the arm explore once more while the
  detectors look near the tip that estimate predicts, and estimates again
  (sweeps: 2, passes: 2; 1 and 1 are the paper's single pass); the
  controller then servoes the tip to an image
  target, still for a while and then moving on a circle. It prints the
  estimate and its errors against the simulator's truth, writes plots, and
  exits.
args:
  tool: {default: bottle, doc: "simulated tool: bottle, cup, brush, screwdriver or marker"}
  report: {default: out/sim_demo, doc: directory for the report and plots}
  seed: {default: 1, doc: seed of the sensor noise}
  calib_deg: {default: 0.0, doc: "kinematic calibration error of the reported hand pose: constant bias (deg); the truth stays exact"}
  jitter_deg: {default: 0.0, doc: per-frame jitter of the reported hand pose (deg)}
settings:
  on_error: stop
components:
  hal:
    type: sea_hal
    doc: the simulated Domo arm, 1 kHz SEA control
  camera:
    type: camera
    params: {backend: sim, tool: "${tool}", rate_hz: 13.4, seed: "${seed}",
             pose_bias_deg: "${calib_deg}", pose_jitter_deg: "${jitter_deg}"}
  edges:
    type: edge_motion
    doc: with the hand pose connected, the kinematic gate (robust mode) weighs edges by rigid hand motion
    params: {gate: true}
  tip:
    type: tip_voter
    doc: swap with --set tip.type=edge_max_detector
    params: {top_k: 5, prior_sigma: 10, refine: true}
  tip_alt:
    type: edge_max_detector
    doc: "tipflow: the 2005 detector alongside; the estimator keeps its estimate when clearly more distal (a sharp tip)"
    params: {top_k: 5}
  estimator:
    type: estimator
    params: {mode: batch, samples: 200, passes: 2, robot_yaml: "${graph_dir}/../hal/robots/domo.yaml", end_correction: 1.0}
  controller:
    type: controller
    doc: >
      sigma_tarm 3 for the simulated Domo: its SEA joints follow a command with
      lag, and the library's 1 (right for the kinematic model its tests step)
      left the servoed tip 2-9 px off; 3 gives 1-2 px (docs/results.md)
    params: {sigma_tarm: 3.0}
  behaviour:
    type: tool_use_behaviour
    params:
      label: "${tool}"
      sweeps: 2   # tipflow: explore again, detecting near the first estimate's tip (docs/results.md)
      report_dir: "${report}"
      target_u: 319.5
      target_v: 239.5
      target_theta: -1.5708   # tool upright in the image, as at home: Jacobian-transpose control is local (§5)
      target_hold: 5.0
      target_circle_px: 40.0
      target_period: 8.0
      servo_duration: 12.0
connections:
  - hal.state -> behaviour.joint_state
  - hal.state -> controller.joint_state
  - behaviour.command -> hal.command
  - controller.command -> behaviour.servo_command
  - behaviour.target -> controller.target
  - hal.hand_pose -> camera.hand_pose
  - camera.image -> edges.image
  - camera.pose -> edges.hand_pose
  - edges.edges -> tip.edges
  - camera.pose -> tip.pose
  - tip.detection -> estimator.detection
  - edges.edges -> tip_alt.edges
  - camera.pose -> tip_alt.pose
  - tip_alt.detection -> estimator.detection_alt
  - edges.edges -> estimator.edges
  - camera.pose -> estimator.hand_pose
  - estimator.estimate -> controller.estimate
  - estimator.estimate -> behaviour.estimate
  - estimator.estimate -> tip.estimate
  - estimator.estimate -> tip_alt.estimate
  - camera.truth -> behaviour.truth
