#include "tipflow/camera/hand_sweep.hpp"

#include <cmath>
#include <numbers>

namespace tipflow::camera {

Eigen::Isometry3d hand_sweep_pose(double t, const HandSweep& sweep) {
  // Rest pose: the forearm (-x_H) comes in from the lower right, its elbow
  // nearer the camera, as a robot arm reaching out below its head would; the
  // tool (z_H) points up, across the forearm.
  const Eigen::Vector3d forearm = Eigen::Vector3d(0.6, 0.6, -0.45).normalized();
  const Eigen::Vector3d hint(-0.3, -1.0, 0.0);
  const Eigen::Vector3d z = (hint - forearm * forearm.dot(hint)).normalized();
  Eigen::Matrix3d rest;
  rest << -forearm, z.cross(-forearm), z;

  const double w = 2.0 * std::numbers::pi / sweep.period;
  const Eigen::Matrix3d motion =
      (Eigen::AngleAxisd(sweep.tilt_amplitude * std::sin(w * t), Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(sweep.tilt_amplitude * std::sin(1.7 * w * t + 0.5), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(sweep.roll_amplitude * std::sin(0.6 * w * t + 1.0), Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rest * motion;
  T.translation() = sweep.centre + 0.02 * Eigen::Vector3d(std::sin(0.9 * w * t), std::cos(1.3 * w * t), 0.0);
  return T;
}

}  // namespace tipflow::camera
