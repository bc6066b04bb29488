#include "cost_model.hpp"

#include <algorithm>
#include <cmath>

namespace tipflow::estimator::detail {

// Multi-candidate extension of eq 1. A frame has K candidates d_1..d_K. With
// probability m the detector missed the tip and all K are false detections
// (each ~ N_f); otherwise the tip is candidate k with rank prior pi_k ~ rho^k
// (normalised over the K) and the others are false:
//   p(D | x) = m prod_j N_f(d_j) + (1-m) sum_k pi_k N_t(d_k) prod_{j!=k} N_f(d_j)
//            = prod_j N_f(d_j) * m * [1 + sum_k w_k exp(-|d_k - T_c(x)|^2 / (2 s_t^2))]
// with w_k = (1-m)/m * pi_k * (s_f^2/s_t^2) * exp(|d_k - centre|^2 / (2 s_f^2)).
// prod N_f and m do not depend on x, so the frame's log term is log(1 + sum ...).
// For K = 1 this is eq 1 exactly, up to that constant.
CostModel::CostModel(const Camera& camera, const std::vector<Observation>& observations,
                     const Config& config) {
    const double sigma_t = config.sigma_t_px;
    const double sigma_f = config.sigma_f_px > 0.0
                               ? config.sigma_f_px
                               : 0.5 * std::max(camera.width, camera.height);
    const double m = config.false_detection_prob;
    const double cu = 0.5 * (camera.width - 1), cv = 0.5 * (camera.height - 1);
    inv_two_sigma_t2_ = 1.0 / (2.0 * sigma_t * sigma_t);
    min_depth_ = config.min_depth;
    prior_.body = &config.body;
    prior_.max_distance = config.max_distance_from_hand;

    double max_swing = 0.0;
    for (std::size_t i = 0; i < observations.size(); ++i) {
        const Observation& obs = observations[i];
        const int K = std::min<int>(obs.candidates.size(), config.max_candidates_per_frame);
        if (K == 0) continue;
        Frame fr;
        fr.P = camera.K * obs.T_cam_hand.matrix().topRows<3>();
        fr.centre = -obs.T_cam_hand.linear().transpose() * obs.T_cam_hand.translation();
        fr.begin = static_cast<int>(cands_.size());
        fr.observation = static_cast<int>(i);
        double rank_norm = 0.0;
        for (int k = 0; k < K; ++k) rank_norm += std::pow(config.rank_prior_ratio, k);
        double frame_sum = 0.0;
        for (int k = 0; k < K; ++k) {
            const Candidate& c = obs.candidates[k];
            const double pi_k = std::pow(config.rank_prior_ratio, k) / rank_norm;
            const double r2 = (c.u - cu) * (c.u - cu) + (c.v - cv) * (c.v - cv);
            const double w = (1.0 - m) / m * pi_k * (sigma_f * sigma_f) / (sigma_t * sigma_t) *
                             std::exp(r2 / (2.0 * sigma_f * sigma_f));
            // exp(-e2/(2 s_t^2)) * w < 1e-13 contributes nothing to log(1 + sum).
            const double max_e2 = w > 0.0 ? std::max(0.0, (std::log(w) + 30.0) / inv_two_sigma_t2_) : 0.0;
            cands_.push_back({c.u, c.v, w, max_e2});
            frame_sum += w;
        }
        fr.end = static_cast<int>(cands_.size());
        frames_.push_back(fr);
        max_swing += std::log1p(frame_sum);
    }
    max_behind_ = static_cast<int>(std::floor(config.max_behind_fraction * frames_.size()));
    // No data can outweigh the prior: the penalty exceeds twice the largest
    // possible change of the log likelihood.
    penalty_ = 10.0 + 2.0 * max_swing;
    penalty_slope_ = penalty_ / 0.01;
}

double CostModel::candidate_depth(int f, const Eigen::Vector3d& x) const {
    const Matrix34& P = frames_[f].P;
    return P.row(2).leftCols<3>().dot(x) + P(2, 3);
}

Eigen::Vector2d CostModel::candidate(int f, int k) const {
    const Cand& c = cands_[frames_[f].begin + k];
    return {c.u, c.v};
}

double CostModel::neg_log_likelihood(const Eigen::Vector3d& x, int* frames_behind) const {
    double sum = 0.0;
    int behind = 0;
    for (int f = 0; f < frames(); ++f) {
        const Frame& fr = frames_[f];
        double u, v;
        if (!project(f, x, u, v)) {
            ++behind;  // the tip cannot be seen: every candidate is false, log(1) = 0
            continue;
        }
        double s = 0.0;
        for (int k = fr.begin; k < fr.end; ++k) {
            const Cand& c = cands_[k];
            const double e2 = (c.u - u) * (c.u - u) + (c.v - v) * (c.v - v);
            if (e2 < c.max_e2) s += c.weight * std::exp(-e2 * inv_two_sigma_t2_);
        }
        // log(1 + s) rather than log1p: s is either large or negligible, and log is 3x faster.
        if (s > 0.0) sum += std::log(1.0 + s);
    }
    if (frames_behind != nullptr) *frames_behind = behind;
    return -sum;
}

double CostModel::log_prior_penalty(const Eigen::Vector3d& x, int frames_behind) const {
    double penalty = 0.0;
    const double depth = prior_.penetration(x);
    if (depth > 0.0) penalty += penalty_ + penalty_slope_ * depth;
    if (frames_behind > max_behind_) {
        penalty += penalty_ * (1.0 + double(frames_behind - max_behind_) / frames_.size());
    }
    return penalty;
}

double CostModel::neg_log_posterior(const Eigen::Vector3d& x) const {
    int behind = 0;
    const double nll = neg_log_likelihood(x, &behind);
    return nll + log_prior_penalty(x, behind);
}

int CostModel::explaining_candidate(int f, const Eigen::Vector3d& x) const {
    double u, v;
    if (!project(f, x, u, v)) return -1;
    const Frame& fr = frames_[f];
    double total = 1.0, best = 0.0;
    int best_k = -1;
    for (int k = fr.begin; k < fr.end; ++k) {
        const Cand& c = cands_[k];
        const double e2 = (c.u - u) * (c.u - u) + (c.v - v) * (c.v - v);
        const double term = e2 < c.max_e2 ? c.weight * std::exp(-e2 * inv_two_sigma_t2_) : 0.0;
        total += term;
        if (term > best) {
            best = term;
            best_k = k - fr.begin;
        }
    }
    return best > 0.5 * total ? best_k : -1;
}

}  // namespace tipflow::estimator::detail
