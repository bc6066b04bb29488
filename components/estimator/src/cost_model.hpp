#pragma once

#include "prior.hpp"
#include "tipflow/estimator/types.hpp"

#include <vector>

namespace tipflow::estimator::detail {

using Matrix34 = Eigen::Matrix<double, 3, 4>;

// The negative log posterior of eq 2 over the frames that have candidates,
// precomputed so that one evaluation is allocation-free.
class CostModel {
public:
    CostModel(const Camera& camera, const std::vector<Observation>& observations,
              const Config& config);

    double neg_log_posterior(const Eigen::Vector3d& x) const;
    double neg_log_likelihood(const Eigen::Vector3d& x, int* frames_behind) const;
    double log_prior_penalty(const Eigen::Vector3d& x, int frames_behind) const;

    // Which candidate of frame f explains x: the candidate whose posterior
    // probability of being the tip exceeds 1/2, or -1.
    int explaining_candidate(int f, const Eigen::Vector3d& x) const;
    // Pixel of x in frame f; false when x is not in front of the camera.
    bool project(int f, const Eigen::Vector3d& x, double& u, double& v) const {
        const Matrix34& P = frames_[f].P;
        const double z = P(2, 0) * x.x() + P(2, 1) * x.y() + P(2, 2) * x.z() + P(2, 3);
        // Row 3 of K [R|t] is [r3 | tz], so z is the depth of x in {C}.
        if (z <= min_depth_) return false;
        const double inv = 1.0 / z;
        u = (P(0, 0) * x.x() + P(0, 1) * x.y() + P(0, 2) * x.z() + P(0, 3)) * inv;
        v = (P(1, 0) * x.x() + P(1, 1) * x.y() + P(1, 2) * x.z() + P(1, 3)) * inv;
        return true;
    }

    int frames() const { return static_cast<int>(frames_.size()); }
    int observation_index(int f) const { return frames_[f].observation; }
    const Matrix34& projection(int f) const { return frames_[f].P; }
    const Eigen::Vector3d& camera_centre(int f) const { return frames_[f].centre; }
    int candidate_count(int f) const { return frames_[f].end - frames_[f].begin; }
    Eigen::Vector2d candidate(int f, int k) const;
    double candidate_depth(int f, const Eigen::Vector3d& x) const;
    const PriorRegion& prior() const { return prior_; }

private:
    struct Frame {
        Matrix34 P;               // K [R | t]: {H} to homogeneous pixels
        Eigen::Vector3d centre;   // camera centre in {H}
        int begin, end;           // candidate range
        int observation;
    };
    // One candidate with its likelihood-ratio weight of the multi-candidate
    // extension of eq 1 (see cost_model.cpp).
    struct Cand {
        double u, v;
        double weight;
        double max_e2;            // beyond this squared error the term is negligible
    };

    std::vector<Frame> frames_;
    std::vector<Cand> cands_;
    PriorRegion prior_;
    double inv_two_sigma_t2_;
    double min_depth_;
    int max_behind_;
    double penalty_;              // -log of "approximately zero" probability
    double penalty_slope_;        // per metre of penetration, so Nelder-Mead can leave
};

}  // namespace tipflow::estimator::detail
