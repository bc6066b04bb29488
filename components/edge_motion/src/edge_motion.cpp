#include "tipflow/edge_motion/edge_motion.hpp"

#include <optional>

#include <opencv2/imgproc.hpp>

#include "affine_fit.hpp"
#include "block_matching.hpp"
#include "edge_detection.hpp"
#include "tipflow/edge_motion/kinematic_gate.hpp"

namespace tipflow::edge_motion {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw EdgeMotionError(what);
}

void check_params(const Params& p) {
  require(p.blur_sigma >= 0.0, "Params.blur_sigma must be >= 0");
  require(p.canny_low >= 0.0 && p.canny_high >= p.canny_low, "Params.canny_low/canny_high must satisfy 0 <= low <= high");
  require(p.canny_aperture == 3 || p.canny_aperture == 5 || p.canny_aperture == 7, "Params.canny_aperture must be 3, 5 or 7");
  require(p.max_edges >= 1, "Params.max_edges must be >= 1");
  require(p.patch_radius >= 1, "Params.patch_radius must be >= 1");
  require(p.search_radius >= 1, "Params.search_radius must be >= 1");
  require(p.coarse_search_radius >= 0, "Params.coarse_search_radius must be >= 0");
  require(p.match_noise_sigma > 0.0, "Params.match_noise_sigma must be > 0");
  require(p.cov_floor_sigma > 0.0, "Params.cov_floor_sigma must be > 0");
  require(p.affine_iterations >= 1, "Params.affine_iterations must be >= 1");
  require(p.huber_k > 0.0 && p.tukey_c > 0.0, "Params.huber_k and Params.tukey_c must be > 0");
  require(p.gate_reach > 0.0 && p.gate_sigma_px > 0.0, "Params.gate_reach and Params.gate_sigma_px must be > 0");
}

void check_images(const cv::Mat& prev, const cv::Mat& cur) {
  require(!prev.empty(), "prev_gray is empty");
  require(!cur.empty(), "cur_gray is empty");
  require(prev.type() == CV_8UC1, "prev_gray must be CV_8UC1 (8-bit grey), got type " + std::to_string(prev.type()));
  require(cur.type() == CV_8UC1, "cur_gray must be CV_8UC1 (8-bit grey), got type " + std::to_string(cur.type()));
  require(prev.size() == cur.size(), "prev_gray is " + std::to_string(prev.cols) + "x" + std::to_string(prev.rows) +
                                         " but cur_gray is " + std::to_string(cur.cols) + "x" + std::to_string(cur.rows));
}

cv::Mat smoothed(const cv::Mat& gray, double sigma) {
  if (sigma <= 0.0) return gray;
  cv::Mat out;
  cv::GaussianBlur(gray, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace

EdgeMotion::EdgeMotion(Params params) : params_(params) { check_params(params_); }

Result EdgeMotion::process(const cv::Mat& prev_gray, const cv::Mat& cur_gray, const Gate* gate) const {
  check_images(prev_gray, cur_gray);
  std::optional<KinematicGate> kinematic;
  if (gate) kinematic.emplace(*gate, params_);

  const cv::Mat cur_smooth = smoothed(cur_gray, params_.blur_sigma);
  const MatchImage prev = prepare_match_image(smoothed(prev_gray, params_.blur_sigma), params_);
  const MatchImage cur = prepare_match_image(cur_smooth, params_);
  BlockMatcher matcher(params_);
  std::vector<EdgePoint> points;
  Result result;
  result.edges_detected = detect_edges(cur_smooth, params_, matcher.border(), points);

  result.edges.reserve(points.size());
  for (const EdgePoint& e : points) {
    const BlockMatch m = matcher.match(prev, cur, e.x, e.y);
    result.edges.push_back({cv::Point2f(static_cast<float>(e.x), static_cast<float>(e.y)), e.theta, m.d, m.cov, 0.0f, 1.0f});
  }

  const AffineFit fit = fit_affine(result.edges, params_);
  result.affine = fit.M;
  result.inliers = fit.inliers;
  // Motion significance (§3.1): Mahalanobis distance from the global affine motion, gated.
  for (MotionEdge& e : result.edges) {
    if (kinematic) e.gate = static_cast<float>(kinematic->factor(e.p, e.d, e.cov));
    e.weight = static_cast<float>(affine_mahalanobis(fit.M, e)) * e.gate;
  }
  return result;
}

}  // namespace tipflow::edge_motion
