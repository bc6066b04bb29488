#pragma once

#include "tipflow/estimator/types.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace tipflow::estimator {

// MAP estimate of the tool tip in {H} (paper §3.2, eq 1-2) from a batch of
// observations. Throws EstimatorError when the detections cannot support one.
Estimate estimate_tip(const Camera& camera, const std::vector<Observation>& observations,
                      const Config& config = {});

// As estimate_tip, with extra Nelder-Mead starting points (e.g. a previous optimum).
Estimate estimate_tip(const Camera& camera, const std::vector<Observation>& observations,
                      const Config& config, const std::vector<Eigen::Vector3d>& extra_starts);

// T_c(x_t): the pixel where a point of {H} appears. Throws EstimatorError when
// the point is not in front of the camera.
Eigen::Vector2d predict(const Camera& camera, const Eigen::Isometry3d& T_cam_hand,
                        const Eigen::Vector3d& tip_hand);

// Mean distance [px] between the predicted tip and labelled pixels (Figure 8).
double mean_prediction_error(const Camera& camera,
                             const std::vector<Eigen::Isometry3d>& T_cam_hand,
                             const std::vector<Eigen::Vector2d>& labelled_px,
                             const Eigen::Vector3d& tip_hand);

// The paper's assumption (§3) that the tip is the most distal moving part, as
// a choice between two estimates (tipflow: the multi-scale voter's and
// edge-max's): `candidate` wins only when it lies more than `margin`
// (kDistalMargin by default, types.hpp) farther from the hand than `current`.
inline bool clearly_more_distal(const Eigen::Vector3d& candidate, const Eigen::Vector3d& current,
                                double margin = kDistalMargin) {
  return candidate.norm() > current.norm() + margin;
}

// tipflow, beyond the paper: a tip that stays in view (in_view, the fraction
// of frames it projects well inside the image, >= kMinInView) beats one at
// the image's edge whatever their distances; the forearm leaving the frame is
// more distal than a short tool's tip. Otherwise as above. The estimator's
// choice among its own optima puts those in view first in the same way, with
// Config::distal_margin as the tolerance (estimator.cpp, rank_alternatives).
inline bool clearly_more_distal(const Estimate& candidate, const Estimate& current, double margin = kDistalMargin) {
  const bool in = candidate.in_view >= kMinInView, cur_in = current.in_view >= kMinInView;
  if (in != cur_in) return in;
  return clearly_more_distal(candidate.tip_hand, current.tip_hand, margin);
}

// tipflow, beyond the paper: the second detector (edge-max) is there for a
// sharp tip that the voter misses. That tip lies farther out along the same
// tool than the voter's estimate on the tool's handle: seen from the hand,
// in nearly the same direction. A farther point in another direction is
// another part that moves with the hand, as a forearm drawn rigid with it,
// not the end of the tool. Measured: 10.7° between the two first estimates
// on the eval's screwdriver, 77° and 83° where two 320×240 sequences'
// edge-max estimates lay on the forearm. The angle only decides between two
// estimates both in view (or both not): one in view against one at the
// image's edge is clearly_more_distal's call alone. An estimate within
// kDistalMargin of the hand has no direction to compare, and only the
// distance counts.
constexpr double kSameToolAngleDeg = 30.0;
// The angle between two estimates' directions from the hand [deg].
inline double angle_from_hand_deg(const Estimate& a, const Estimate& b) {
  const double c = a.tip_hand.normalized().dot(b.tip_hand.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}
inline bool farther_along_same_tool(const Estimate& candidate, const Estimate& current,
                                    double margin = kDistalMargin) {
  if (!clearly_more_distal(candidate, current, margin)) return false;
  if ((candidate.in_view >= kMinInView) != (current.in_view >= kMinInView)) return true;  // the candidate is in view
  if (current.tip_hand.norm() < kDistalMargin) return true;
  return angle_from_hand_deg(candidate, current) <= kSameToolAngleDeg;
}

// tipflow, beyond the paper: a second detector's estimate that lies farther
// than the first's only along the first's lines of sight is the same place
// in the images at another depth, no farther end. Edge-max's detections lie
// along the tool's outline, not at one point, and their optimum can slide
// along the lines of sight: on a dark hand (docs/results-perception.md,
// twenty-fifth session) edge-max's estimates lay 62-72 mm behind the voter's
// right ones, 9-13 deg from its mean line of sight, and won as the more
// distal. True when `candidate` lies more than kMaxEndWidth (tool_end.hpp,
// a tool end's width: nearer, both may be that end) from `current` and
// within kAlongSightDeg of the mean line of sight at `current`, from there
// towards the camera centres of `T_cam_hand`.
constexpr double kAlongSightDeg = 20.0;
bool only_deeper_along_sight(const std::vector<Eigen::Isometry3d>& T_cam_hand, const Eigen::Vector3d& candidate,
                             const Eigen::Vector3d& current, double* angle_deg = nullptr);

// Validates a camera and a configuration; throws EstimatorError naming the field.
void validate(const Camera& camera, const Config& config);

// Incremental use of the same model: every `reoptimise_every` additions the
// estimate is recomputed, Nelder-Mead warm-started from the previous optima
// alongside a fresh (cheaper) RANSAC search.
class OnlineEstimator {
public:
    OnlineEstimator(Camera camera, Config config = {}, int reoptimise_every = 10);

    void add(Observation observation);
    // The estimate of the latest re-optimisation; nullopt until one succeeded.
    std::optional<Estimate> current() const { return current_; }
    // Re-optimise now with all observations so far; returns the new estimate.
    std::optional<Estimate> refit();
    // Why the latest re-optimisation gave no estimate (empty if it gave one).
    const std::string& last_error() const { return last_error_; }
    std::size_t size() const { return observations_.size(); }

private:
    Camera camera_;
    Config config_;
    int reoptimise_every_;
    int since_refit_ = 0;
    std::vector<Observation> observations_;
    std::optional<Estimate> current_;
    std::string last_error_;
};

}  // namespace tipflow::estimator
