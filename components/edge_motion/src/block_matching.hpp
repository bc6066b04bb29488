#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"

namespace tipflow::edge_motion {

struct BlockMatch {
  cv::Point2f d;    // motion prev -> cur of the patch centred at (x, y) in cur
  cv::Matx22f cov;  // covariance of d, floor included
};

// Block matching of a cur patch against prev over the search window, with an SSD error surface.
// Holds its scratch buffer so that matching many edges allocates once.
class BlockMatcher {
 public:
  explicit BlockMatcher(const Params& params);

  // (x, y) must be at least border() px from every side of both images.
  BlockMatch match(const cv::Mat& prev, const cv::Mat& cur, int x, int y);
  int border() const { return border_; }

 private:
  struct Refined {
    cv::Point2f offset;  // of the cur patch in prev, sub-pixel
    double lambda_max;   // larger eigenvalue of the patch's gradient structure tensor
  };

  void fill_ssd(const cv::Mat& prev, const cv::Mat& cur, int x, int y);
  Refined refine(const cv::Mat& prev, const cv::Mat& cur, int x, int y, int bx, int by) const;
  cv::Matx22f second_moments(cv::Point2f best, int ssd_min, double lambda_max) const;

  int r_;
  int R_;
  int side_;  // 2R + 1
  int border_;
  float noise_var_;
  float floor_var_;
  std::vector<int> ssd_;  // side_ x side_, indexed by (e_y + R) * side_ + (e_x + R)
};

}  // namespace tipflow::edge_motion
