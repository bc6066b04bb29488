#pragma once

// Bridges between msg::HandPose's row-major 4x4 array and Eigen, so that
// every component reads and writes T_cam_hand the same way.
#include <Eigen/Geometry>

#include "tipflow/framework/messages.hpp"

namespace tipflow {

// T_cam_hand of the message: p_C = T * p_H.
inline Eigen::Isometry3d hand_pose(const msg::HandPose& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int e = 0; e < 16; ++e) T.matrix()(e / 4, e % 4) = m.T_cam_hand()[e];
  return T;
}

inline void set_hand_pose(msg::HandPose& m, const Eigen::Isometry3d& T) {
  for (int e = 0; e < 16; ++e) m.T_cam_hand()[e] = T.matrix()(e / 4, e % 4);
}

}  // namespace tipflow
