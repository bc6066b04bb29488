#pragma once

#include <Eigen/Geometry>

namespace tipflow::camera {

// A smooth exploratory motion like the robot's in paper §6: the hand holds the
// tool about half a metre in front of the camera, the tool pointing up and to
// the side, and rotates it about axes across the tool and about the tool axis.
struct HandSweep {
  Eigen::Vector3d centre{0.04, 0.06, 0.5};  // palm position in {C}, metres
  double tilt_amplitude = 0.45;            // radians, rotation about x_H and y_H
  double roll_amplitude = 0.8;             // radians, rotation about the tool axis z_H
  double period = 15.0;                    // seconds for the whole pattern
};

// T_cam_hand at time t (seconds).
Eigen::Isometry3d hand_sweep_pose(double t, const HandSweep& sweep = {});

}  // namespace tipflow::camera
