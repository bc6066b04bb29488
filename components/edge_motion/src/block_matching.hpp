#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"

namespace tipflow::edge_motion {

// A frame prepared for matching: the blurred image and, when the coarse search is on, its
// half-resolution level (cv::pyrDown).
struct MatchImage {
  cv::Mat full;
  cv::Mat half;
};

MatchImage prepare_match_image(const cv::Mat& blurred, const Params& params);

struct BlockMatch {
  cv::Point2f d;    // motion prev -> cur of the patch centred at (x, y) in cur
  cv::Matx22f cov;  // covariance of d, floor included
};

// SSD error surface over offsets e in centre + [-radius, radius]^2, row-major.
struct SsdSurface {
  int radius = 0;
  int side = 1;  // 2 radius + 1
  cv::Point centre;
  std::vector<int> values;

  explicit SsdSurface(int r) : radius(r), side(2 * r + 1), values(static_cast<size_t>(side * side)) {}
  int at(int ex, int ey) const { return values[(ey - centre.y + radius) * side + (ex - centre.x + radius)]; }
};

// Block matching of a cur patch against prev, coarse-to-fine: an optional search at half
// resolution picks the centre of the full-resolution SSD surface, whose best cell is refined to
// sub-pixel and whose shape gives the covariance. Holds its scratch surfaces so that matching
// many edges allocates nothing.
class BlockMatcher {
 public:
  explicit BlockMatcher(const Params& params);

  // (x, y) must be at least border() px from every side of both images.
  BlockMatch match(const MatchImage& prev, const MatchImage& cur, int x, int y);
  int border() const { return border_; }

 private:
  struct Refined {
    cv::Point2f offset;  // of the cur patch in prev, sub-pixel
    double lambda_max;   // larger eigenvalue of the patch's gradient structure tensor
  };

  Refined refine(const cv::Mat& prev, const cv::Mat& cur, int x, int y, cv::Point best) const;
  cv::Matx22f second_moments(cv::Point2f best, int ssd_min, double lambda_max) const;

  int r_;
  int border_;
  float noise_var_;
  float floor_var_;
  SsdSurface coarse_;
  SsdSurface fine_;
};

}  // namespace tipflow::edge_motion
