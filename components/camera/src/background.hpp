#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/camera/sim_renderer.hpp"

namespace tipflow::camera::detail {

// The scene behind the tool at time t: decoded video frames (held in memory,
// because decoding a 768x576 frame costs about 3 ms), drawn walkers, or black.
class Background {
public:
  explicit Background(const RenderConfig& config);
  // Writes the background at time t into `out` (CV_8UC3, camera size).
  void frame(double t, cv::Mat& out) const;
  int frame_count() const { return int(frames_.size()); }

private:
  void load_video(const RenderConfig& config);
  void draw_walkers(double t, cv::Mat& out) const;

  BackgroundMode mode_;
  cv::Size size_;
  double rate_;
  double fps_ = 10.0;
  std::vector<cv::Mat> frames_;  // video frames, or the empty procedural scene
};

}  // namespace tipflow::camera::detail
