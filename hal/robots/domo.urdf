<?xml version="1.0"?>
<!-- A Domo-like humanoid (Edsinger-Gonzales & Weber 2004), right arm only:
     fixed torso, fixed head with a camera, 4 DOF arm (shoulder pitch/roll/yaw, elbow)
     and a 2 DOF wrist (pitch, yaw), every joint a Series Elastic Actuator.
     World frame = base_link: x forward, y left, z up, origin at the waist.
     The link "hand" is the hand frame {H}: origin at the palm centre, +z out of the fist
     along a held tool, -x back along the forearm (wrist centre at x = -0.06). -->
<robot name="domo">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.3125" ixy="0" ixz="0" iyy="0.34" iyz="0" izz="0.1525"/>
    </inertial>
  </link>

  <link name="head">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="neck_fixed" type="fixed">
    <parent link="base_link"/>
    <child link="head"/>
    <origin xyz="0 0 0.62" rpy="0 0 0"/>
  </joint>

  <link name="camera_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.00005" iyz="0" izz="0.00005"/>
    </inertial>
  </link>
  <!-- The eye: in front of the head centre, pitched down and turned toward the right arm. -->
  <joint name="camera_mount" type="fixed">
    <parent link="head"/>
    <child link="camera_link"/>
    <origin xyz="0.08 -0.03 0.04" rpy="0 0.6 -0.2"/>
  </joint>

  <!-- OpenCV optical frame: x right, y down, z forward. -->
  <link name="camera_optical"/>
  <joint name="camera_optical_fixed" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_optical"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="base_link"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.20 0.45" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.8" velocity="2.0" effort="40"/>
  </joint>

  <link name="r_upper_arm_roll_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.8" upper="0.35" velocity="2.0" effort="40"/>
  </joint>

  <!-- Upper arm 0.28 m, a 0.045 m radius cylinder hanging along -z at zero angles. -->
  <link name="r_upper_arm_link">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0127" ixy="0" ixz="0" iyy="0.0127" iyz="0" izz="0.0018"/>
    </inertial>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_upper_arm_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" velocity="2.5" effort="20"/>
  </joint>

  <!-- Forearm 0.25 m from elbow to wrist centre, radius 0.04 m. -->
  <link name="r_forearm_link">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0067" ixy="0" ixz="0" iyy="0.0067" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.05" velocity="2.5" effort="20"/>
  </joint>

  <link name="r_wrist_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_wrist_link"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="3.0" effort="6"/>
  </joint>

  <link name="r_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.00005" iyz="0" izz="0.00005"/>
    </inertial>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_wrist_link"/>
    <child link="r_wrist_yaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" velocity="3.0" effort="6"/>
  </joint>

  <!-- The fist (0.09 m, 0.5 kg with fingers): {H} at the palm centre 0.06 m past the
       wrist, x_H along the forearm away from the elbow, z_H along a held tool. -->
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0007" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0007"/>
    </inertial>
  </link>
  <joint name="palm_fixed" type="fixed">
    <parent link="r_wrist_yaw_link"/>
    <child link="hand"/>
    <origin xyz="0 0 -0.06" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
