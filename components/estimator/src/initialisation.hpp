#pragma once

#include "cost_model.hpp"

#include <vector>

namespace tipflow::estimator::detail {

// Linear (DLT) triangulation of one point from two pixels; false when the
// two rays are too close to parallel (angle below min_angle) or x is behind.
bool triangulate(const CostModel& model, int f1, const Eigen::Vector2d& d1, int f2,
                 const Eigen::Vector2d& d2, double min_angle, Eigen::Vector3d& x);

struct Seeds {
    std::vector<Eigen::Vector3d> points;  // distinct, best supported first
    int hypotheses = 0;                   // triangulations that passed
    int rejected_for_angle = 0;           // pairs with too little viewpoint change
};

// RANSAC over pairs of frames (candidates drawn by the rank prior), scored
// by a truncated squared reprojection error (MSAC). Deterministic for a seed.
Seeds ransac_seeds(const CostModel& model, const Config& config, int iterations);

// Mean pixel distance between the projections of a and b over a spread of
// frames: two points that look alike in the images are one optimum.
double image_separation(const CostModel& model, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace tipflow::estimator::detail
