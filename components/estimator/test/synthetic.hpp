#pragma once

#include "tipflow/estimator/tool_end.hpp"
#include "tipflow/estimator/types.hpp"

#include <random>
#include <vector>

// Synthetic tool-turning sequences shared by the tests and the benchmark.
namespace tipflow::estimator::synthetic {

Camera camera();  // 640x480, f = 525, c = (319.5, 239.5)

// A hand 0.4-0.7 m in front of the camera, the tool pointing up in the image,
// turned mostly about axes across +z_H; every pose keeps `keep_visible` in view.
std::vector<Eigen::Isometry3d> turning_hand_poses(int n, unsigned seed,
                                                  const Eigen::Vector3d& keep_visible);

Candidate noisy_projection(const Camera& cam, const Eigen::Isometry3d& T_cam_hand,
                           const Eigen::Vector3d& p_hand, double noise_px, std::mt19937& rng);
Candidate uniform_outlier(const Camera& cam, std::mt19937& rng);

// One candidate per frame: the tip with noise, or a uniform outlier.
std::vector<Observation> single_candidate_sequence(int n, const Eigen::Vector3d& tip, double noise_px,
                                                   double outlier_fraction, unsigned seed,
                                                   std::vector<bool>* is_outlier = nullptr);

// A tool seen from T whose end is a flat face: a disc of radius `face`
// about `axis` at `end`, projected point by point (so a tilted face is an
// ellipse reaching beyond its centre along the tool), and its two sides,
// from 3 `body` behind the end, `body` from the axis there and `face` at the
// end (a cone to the point when face is 0).
EdgeFrame faced_frame(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& end,
                      const Eigen::Vector3d& axis, double face, double body);

// A tool seen from T whose end is rounded: a cylinder of radius `dome`
// about `axis` capped by a hemisphere whose apex is `apex`. Its edges are
// the sphere's exact outline (the circle where the cone of sight touches
// it), on the half beyond the cap's centre along the tool, and the two
// sides from 3 `dome` behind that centre to it.
EdgeFrame domed_frame(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& apex,
                      const Eigen::Vector3d& axis, double dome);

inline const Eigen::Vector3d kTip{0.01, -0.005, 0.25};

// The multi-scale voter's estimate as the end corrections take it: a disc
// centre in {H} with its radius [m].
inline Estimate disc(const Eigen::Vector3d& centre, double radius) {
  Estimate e;
  e.tip_hand = centre;
  e.tip_radius = radius;
  return e;
}

}  // namespace tipflow::estimator::synthetic
