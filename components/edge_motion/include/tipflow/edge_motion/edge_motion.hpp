#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace tipflow::edge_motion {

// Raised for bad input: empty or mismatched images, wrong pixel type, bad parameters or gate.
class EdgeMotionError : public std::invalid_argument {
 public:
  explicit EdgeMotionError(const std::string& what) : std::invalid_argument("edge_motion: " + what) {}
};

// Settings of the Kemp & Edsinger (2005) motion measurement, summarised in §3.1 of the 2006 paper.
// Pixel quantities are in pixels of the input images; grey levels are 8-bit units.
struct Params {
  double blur_sigma = 1.0;        // Gaussian pre-blur of both frames before Canny and matching (px); 0 = off
  double canny_low = 40.0;        // Canny hysteresis thresholds on the Sobel gradient magnitude
  double canny_high = 100.0;
  int canny_aperture = 3;         // Sobel aperture: 3, 5 or 7
  bool canny_l2_gradient = true;  // L2 (true) or L1 gradient magnitude
  int max_edges = 1000;           // evenly subsample (raster order) when Canny finds more
  int patch_radius = 3;           // block matching patch is (2r+1)^2 px
  int search_radius = 7;          // full-resolution offsets searched in [-R, R]^2 px (around the coarse match)
  int coarse_search_radius = 0;   // if > 0, half-resolution offsets [-Rc, Rc]^2 searched first: range +-2 Rc px
  double match_noise_sigma = 3.0; // per-pixel grey-level noise floor of the matching likelihood
  double cov_floor_sigma = 0.25;  // isotropic floor added to every covariance (px), keeps exact matches finite
  int affine_iterations = 12;     // most IRLS iterations of the affine fit: half Huber, then half Tukey; each stage stops on convergence
  double huber_k = 2.0;           // Mahalanobis distance where the first IRLS stage turns from L2 to L1
  double tukey_c = 4.0;           // Mahalanobis distance beyond which the second stage rejects an edge
  double gate_reach = 0.4;        // kinematic gate: hand-attached points (tool, fist, forearm) lie this close to the hand origin (m)
  double gate_sigma_px = 1.5;     // kinematic gate: calibration uncertainty of the predicted motion (px)
};

// One Canny edge of the current frame with its measured image motion.
struct MotionEdge {
  cv::Point2f p;      // position in the current frame (px)
  float theta;        // direction along the edge, perpendicular to the gradient, in [-pi/2, pi/2]
  cv::Point2f d;      // image motion of this edge point from the previous frame to the current one (px)
  cv::Matx22f cov;    // covariance of d (px^2), including the isotropic floor
  float weight;       // Mahalanobis distance of d from the global affine motion, times gate
  float gate = 1.0f;  // kinematic gate factor in [0, 1]; 1 when no gate is given
};

// Kinematics of the hand for the kinematic gate: T_cam_hand of both frames and the intrinsics K.
struct Gate {
  Eigen::Isometry3d T_cam_hand_prev = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_cam_hand_cur = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
};

struct Result {
  std::vector<MotionEdge> edges;
  cv::Matx23d affine;     // global motion: x_cur = affine * [x_prev; 1]
  int inliers = 0;        // edges within tukey_c of the affine model
  int edges_detected = 0; // Canny edges before subsampling and border removal
};

class EdgeMotion {
 public:
  explicit EdgeMotion(Params params = {});

  // prev_gray and cur_gray: CV_8UC1 of equal size. Edges are detected in cur_gray and matched back
  // into prev_gray. With gate, each weight is multiplied by the edge's kinematic gate factor.
  // Called frame after frame (prev_gray = the last call's cur_gray), the previous frame's blur is
  // reused: a copy of that frame is kept and compared, so the caller may reuse its buffers.
  // Safe to call from several threads; a call that finds the buffers busy works without them.
  Result process(const cv::Mat& prev_gray, const cv::Mat& cur_gray, const Gate* gate = nullptr) const;

  const Params& params() const { return params_; }

 private:
  struct Scratch;

  Params params_;
  // Per-frame buffers kept across calls, and the last cur_gray with its blur. Copies share it.
  std::shared_ptr<Scratch> scratch_;
};

}  // namespace tipflow::edge_motion
