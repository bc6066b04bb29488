#include "tipflow/edge_motion/edge_motion.hpp"

#include <cstring>
#include <mutex>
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

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const size_t row_bytes = static_cast<size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0) return false;
  return true;
}

}  // namespace

struct EdgeMotion::Scratch {
  std::mutex mutex;
  // gray[latest] is a copy of the last cur_gray, smooth[latest] its blur; the other pair is the
  // next call's output.
  cv::Mat gray[2], smooth[2];
  int latest = 0;
  bool primed = false;
  EdgeBuffers edge_buffers;
  std::vector<EdgePoint> points;
};

EdgeMotion::EdgeMotion(Params params) : params_(params), scratch_(std::make_shared<Scratch>()) { check_params(params_); }

Result EdgeMotion::process(const cv::Mat& prev_gray, const cv::Mat& cur_gray, const Gate* gate) const {
  check_images(prev_gray, cur_gray);
  std::optional<KinematicGate> kinematic;
  if (gate) kinematic.emplace(*gate, params_);

  // A moved-from EdgeMotion has no scratch and works without one.
  std::unique_lock<std::mutex> lock;
  if (scratch_) lock = std::unique_lock(scratch_->mutex, std::try_to_lock);
  Scratch unshared;
  Scratch& scratch = lock.owns_lock() ? *scratch_ : unshared;

  cv::Mat prev_smooth = prev_gray, cur_smooth = cur_gray;
  if (params_.blur_sigma > 0.0) {
    const double sigma = params_.blur_sigma;
    const int next = 1 - scratch.latest;
    // Each frame is blurred once: as cur_gray, then again as the next call's prev_gray.
    if (scratch.primed && same_pixels(scratch.gray[scratch.latest], prev_gray)) {
      prev_smooth = scratch.smooth[scratch.latest];
    } else {
      prev_smooth = cv::Mat();  // a new image, not the caller's
      cv::GaussianBlur(prev_gray, prev_smooth, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    }
    cv::GaussianBlur(cur_gray, scratch.smooth[next], cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    cur_gray.copyTo(scratch.gray[next]);
    cur_smooth = scratch.smooth[next];
    scratch.latest = next;
    scratch.primed = true;
  }
  const MatchImage prev = prepare_match_image(prev_smooth, params_);
  const MatchImage cur = prepare_match_image(cur_smooth, params_);
  BlockMatcher matcher(params_);
  std::vector<EdgePoint>& points = scratch.points;
  Result result;
  result.edges_detected = detect_edges(cur_smooth, params_, matcher.border(), scratch.edge_buffers, points);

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
