#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"

namespace tipflow::edge_motion {

// F = K^-T [t]_x R K^-1 with (R, t) of T_rel = T_cur * T_prev^-1, so that a point rigidly attached
// to the hand satisfies x_cur^T F x_prev = 0 (homogeneous pixels).
Eigen::Matrix3d fundamental_matrix(const Gate& gate);

// Tests whether an edge's measured motion is one the hand's own motion could have produced.
// A hand-attached point seen at p in the current frame lies on the ray K^-1 p at a depth z that
// keeps it within `reach` of the hand origin; reprojecting that depth interval into the previous
// frame gives a segment of the epipolar line of p. The gate is exp(-m^2/2), m the Mahalanobis
// distance of the measured previous position p - d to that segment under cov + gate_sigma_px^2 I.
// As t -> 0 the segment shrinks to the pure-rotation homography point K R^T K^-1 p, so the gate
// degrades gracefully to a point test instead of a degenerate (F = 0) epipolar test.
class KinematicGate {
 public:
  KinematicGate(const Gate& gate, const Params& params);

  double mahalanobis(cv::Point2f p, cv::Point2f d, const cv::Matx22f& cov) const;
  double factor(cv::Point2f p, cv::Point2f d, const cv::Matx22f& cov) const;

 private:
  Eigen::Vector2d project_prev(const Eigen::Vector3d& x_cur) const;

  Eigen::Matrix3d K_;
  Eigen::Matrix3d K_inv_;
  Eigen::Matrix3d R_inv_;      // T_rel^-1 rotation: current camera coordinates -> previous
  Eigen::Vector3d t_inv_;
  Eigen::Vector3d hand_cur_;   // hand origin in current camera coordinates
  double reach_;
  double sigma2_;
};

}  // namespace tipflow::edge_motion
