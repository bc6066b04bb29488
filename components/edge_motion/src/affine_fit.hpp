#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"

namespace tipflow::edge_motion {

struct AffineFit {
  cv::Matx23d M;  // x_cur = M * [x_prev; 1]
  int inliers;
};

// Robust global 2D affine motion fitted to the edges' measured motions with their covariances.
AffineFit fit_affine(const std::vector<MotionEdge>& edges, const Params& params);

// Mahalanobis distance, under the edge's covariance, between the edge's measured motion and the
// motion the affine model gives at the edge's previous position p - d.
double affine_mahalanobis(const cv::Matx23d& M, const MotionEdge& edge);

}  // namespace tipflow::edge_motion
