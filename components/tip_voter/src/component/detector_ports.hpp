#pragma once

// What the two tip detectors (tip_voter, edge_max_detector) share so that
// swapping one for the other is one line of a graph: the same ports, the same
// re-detection parameters, and the same message conversions.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/tip_voter/types.hpp"

namespace tipflow::detector_ports {

inline void declare_ports(Spec& s) {
  s.input<msg::EdgeSet>("edges", "motion-weighted edges of a frame").sync("frame");
  s.input<msg::HandPose>("pose", "T_cam_hand of the frame: projects the estimate for re-detection")
      .optional()
      .sync("frame");
  s.input<msg::TipEstimate>("estimate", "the latest 3D tip estimate; when valid, its projection is a spatial prior")
      .optional()
      .latched();
  s.output<msg::TipDetection>("detection", "one per edge set: candidates best first (empty: none found)");
}

inline void declare_prior_params(Spec& s) {
  s.param("prior_radius", 40.0, "re-detection: only candidates this close to the predicted tip [px]; 0 = no disc")
      .at_least(0.0);
  s.param("prior_sigma", 0.0, "re-detection: Gaussian weight around the predicted tip [px]; 0 = none").at_least(0.0);
  s.param("distal_exponent", 0.0,
          "tipflow: with a pose, scores times (distance from the projected palm / the largest)^x, re-ranked: "
          "the tip is the most distal moving part; 0 = off")
      .range(0.0, 8.0);
}

struct PriorSettings {
  double radius = 40.0;
  double sigma = 0.0;
  double distal_exponent = 0.0;

  static PriorSettings from(const Params& p) {
    return {p.get<double>("prior_radius"), p.get<double>("prior_sigma"), p.get<double>("distal_exponent")};
  }
};

// The paper's assumption (§3): the tip is the hand-held part farthest from the
// hand. Candidates are re-scored by their image distance from the projected
// palm x_p (eq 12), relative to the farthest candidate, and re-sorted.
inline void prefer_distal(std::vector<tip_voter::Candidate>& cands, const msg::EdgeSet& set, const msg::HandPose* pose,
                          double exponent) {
  if (!pose || exponent <= 0 || cands.size() < 2) return;
  const double z = pose->T_cam_hand()[11];
  if (!(z > 1e-3)) return;
  const double u0 = set.K()[0] * pose->T_cam_hand()[3] / z + set.K()[2];
  const double v0 = set.K()[4] * pose->T_cam_hand()[7] / z + set.K()[5];
  double far = 0.0;
  for (const auto& c : cands) far = std::max(far, std::hypot(c.u - u0, c.v - v0));
  if (far <= 0) return;
  for (auto& c : cands) c.score *= std::pow(std::hypot(c.u - u0, c.v - v0) / far, exponent);
  std::stable_sort(cands.begin(), cands.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
}

inline std::vector<tip_voter::VotingEdge> voting_edges(const msg::EdgeSet& set) {
  std::vector<tip_voter::VotingEdge> out;
  out.reserve(set.edges().size());
  for (const auto& e : set.edges()) out.push_back({e.x(), e.y(), e.theta(), e.weight()});
  return out;
}

// The predicted tip in this frame (paper eq 12's T_c(x_t)): the estimate seen
// through the frame's pose and K, when both exist and it lies in front.
inline std::optional<tip_voter::SpatialPrior> prior_from(const msg::EdgeSet& set, const msg::HandPose* pose,
                                                        const msg::TipEstimate* estimate, const PriorSettings& s) {
  if (!pose || !estimate || !estimate->valid() || (s.radius <= 0 && s.sigma <= 0)) return std::nullopt;
  const Eigen::Matrix4d T = hand_pose(*pose).matrix();
  Eigen::Matrix3d K;
  for (int e = 0; e < 9; ++e) K(e / 3, e % 3) = set.K()[e];
  const Eigen::Vector4d tip(estimate->tip_hand()[0], estimate->tip_hand()[1], estimate->tip_hand()[2], 1.0);
  const Eigen::Vector3d p = (T * tip).head<3>();
  if (!(p.z() > 1e-3)) return std::nullopt;
  const Eigen::Vector3d uv = K * (p / p.z());
  if (!std::isfinite(uv.x()) || !std::isfinite(uv.y())) return std::nullopt;
  tip_voter::SpatialPrior prior;
  prior.u = uv.x();
  prior.v = uv.y();
  prior.radius = s.radius;
  prior.sigma = s.sigma;
  return prior;
}

inline msg::TipDetection detection_message(const msg::EdgeSet& set, const std::vector<tip_voter::Candidate>& cands) {
  msg::TipDetection d;
  d.stamp(set.stamp());
  d.seq(set.seq());
  d.candidates().reserve(cands.size());
  for (const auto& c : cands) {
    msg::TipCandidate m;
    m.u(c.u);
    m.v(c.v);
    m.scale(c.scale);
    m.score(c.score);
    d.candidates().push_back(m);
  }
  return d;
}

}  // namespace tipflow::detector_ports
