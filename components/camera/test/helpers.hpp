#pragma once

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "tipflow/camera/hand_sweep.hpp"
#include "tipflow/camera/sim_renderer.hpp"

namespace tipflow::camera::test {

// A renderer that draws on black with no sensor noise, for truth checks.
inline RenderConfig clean_config(const std::string& tool, bool anti_aliasing = true) {
  RenderConfig c;
  c.tool = tool;
  c.background = BackgroundMode::none;
  c.noise_sigma = 0;
  c.anti_aliasing = anti_aliasing;
  return c;
}

inline RenderConfig video_config(const std::string& tool) {
  RenderConfig c;
  c.tool = tool;
  c.background_max_frames = 30;
  return c;
}

// Pixels where anything was drawn over the black background.
inline cv::Mat silhouette(const cv::Mat& bgr) {
  cv::Mat grey, mask;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, 0, 255, cv::THRESH_BINARY);
  return mask;
}

// T_cam_hand with the tool axis z_H along `axis` (camera frame) and the palm at `palm`.
inline Eigen::Isometry3d pose_with_axis(const Eigen::Vector3d& axis, const Eigen::Vector3d& palm,
                                        const Eigen::Vector3d& forearm_hint = Eigen::Vector3d(0.6, 0.8, 0.0)) {
  const Eigen::Vector3d z = axis.normalized();
  const Eigen::Vector3d x = (-forearm_hint + z * z.dot(forearm_hint)).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = palm;
  return T;
}

inline RenderInput at(const Eigen::Isometry3d& T, double t = 0.0) { return {T, std::nullopt, t}; }

}  // namespace tipflow::camera::test
