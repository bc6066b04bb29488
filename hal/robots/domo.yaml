# Domo-like robot: the figures the HAL, the simulator, the controller and the
# estimator need beside the URDF (robots/domo.urdf). Units: m, rad, s, kg, N m.
chain:
  base: base_link          # world frame {W}
  hand: hand               # hand frame {H}

camera:
  frame: camera_optical    # OpenCV optical frame in the URDF
  width: 640
  height: 480
  K: [525, 0, 319.5,  0, 525, 239.5,  0, 0, 1]

gravity: [0, 0, -9.81]
watchdog_timeout: 0.050    # s without a command before the HAL holds compliantly

# Home: the hand holds a tool of tool_length upright about 0.5 m in front of the
# camera, its tip near the image centre (checked by test_robot_model.cpp).
home:
  tool_length: 0.20
  joints:
    r_shoulder_pitch: -0.32
    r_shoulder_roll: -0.05
    r_shoulder_yaw: 0.22
    r_elbow: -1.54
    r_wrist_pitch: 0.90
    r_wrist_yaw: 0.06

# Series Elastic Actuators (Meka/Domo class: brushless motor, ball screw or
# harmonic reduction ~120:1, a torsion/linear spring of a few hundred N m/rad).
#   rotor_inertia        kg m^2 at the motor (reflected: gear_ratio^2 * rotor_inertia)
#   stiffness            N m/rad, series spring at the joint
#   motor_damping        N m s/rad, gearbox viscous friction referred to the joint
#   link_damping         N m s/rad, joint bearing viscous friction
#   motor_torque_limit   N m, peak motor torque referred to the joint
#   force_pid [kp,ki,kd] inner loop on spring torque: motor torque (joint side) =
#                        tau_d + kp*e + ki*int(e) - kd*d(tau_s)/dt, e = tau_d - tau_s
#                        kp dimensionless (N m / N m), ki 1/s, kd s
#   position_pid         outer loop on joint angle: tau_d = g(q) + M(q) qdd_sp + tau_ff +
#                        kp*(q_sp - q) + ki*int(q_sp - q) + kd*(qdot_sp - qdot)
#                        kp N m/rad, ki N m/(rad s), kd N m s/rad
sea:
  r_shoulder_pitch: {gear_ratio: 120, rotor_inertia: 1.5e-5, stiffness: 400, motor_damping: 0.3, link_damping: 0.05,
                     motor_torque_limit: 50, force_pid: [40, 10, 0.3], position_pid: [80, 40, 6.0]}
  r_shoulder_roll:  {gear_ratio: 120, rotor_inertia: 1.5e-5, stiffness: 400, motor_damping: 0.3, link_damping: 0.05,
                     motor_torque_limit: 50, force_pid: [40, 10, 0.3], position_pid: [80, 40, 6.0]}
  r_shoulder_yaw:   {gear_ratio: 120, rotor_inertia: 8.0e-6, stiffness: 300, motor_damping: 0.2, link_damping: 0.03,
                     motor_torque_limit: 25, force_pid: [40, 10, 0.3], position_pid: [40, 20, 2.5]}
  r_elbow:          {gear_ratio: 120, rotor_inertia: 8.0e-6, stiffness: 300, motor_damping: 0.2, link_damping: 0.03,
                     motor_torque_limit: 25, force_pid: [40, 10, 0.3], position_pid: [40, 20, 2.5]}
  r_wrist_pitch:    {gear_ratio: 120, rotor_inertia: 2.5e-6, stiffness: 150, motor_damping: 0.05, link_damping: 0.01,
                     motor_torque_limit: 8, force_pid: [40, 10, 0.2], position_pid: [10, 5, 0.3]}
  r_wrist_yaw:      {gear_ratio: 120, rotor_inertia: 2.5e-6, stiffness: 150, motor_damping: 0.05, link_damping: 0.01,
                     motor_torque_limit: 8, force_pid: [40, 10, 0.2], position_pid: [10, 5, 0.3]}

# The robot's body as simple volumes, a prior for the tip estimator: a tip cannot
# be inside the robot. frame: hand ({H}) or world ({W}).
body:
  - {name: fist, frame: hand, shape: box, center: [0, 0, 0], half_extents: [0.045, 0.045, 0.045]}
  # The simulated sleeve is up to 46 mm from the forearm's axis: the capsule encloses it.
  - {name: forearm, frame: hand, shape: capsule, a: [-0.06, 0, 0], b: [-0.31, 0, 0], radius: 0.05}
  - {name: torso, frame: world, shape: box, center: [0, 0, 0.25], half_extents: [0.15, 0.125, 0.25]}
  - {name: head, frame: world, shape: sphere, center: [0, 0, 0.62], radius: 0.11}
