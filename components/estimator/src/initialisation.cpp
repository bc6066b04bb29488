#include "initialisation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace tipflow::estimator::detail {

namespace {

constexpr double kInlierSigmas = 4.5;  // about where a candidate's responsibility falls to 1/2

struct Hypothesis {
    Eigen::Vector3d x;
    double score;
    int support;
};

int draw_rank(std::mt19937& rng, int count, double ratio) {
    // Inverse-CDF draw from pi_k ~ ratio^k over k < count.
    double total = 0.0;
    for (int k = 0; k < count; ++k) total += std::pow(ratio, k);
    double r = std::uniform_real_distribution<double>(0.0, total)(rng);
    for (int k = 0; k < count; ++k) {
        r -= std::pow(ratio, k);
        if (r <= 0.0) return k;
    }
    return count - 1;
}

// MSAC score over every `stride`-th frame.
Hypothesis score(const CostModel& model, const Eigen::Vector3d& x, double sigma_t, int stride) {
    const double cap = kInlierSigmas * kInlierSigmas;
    const double inv_s2 = 1.0 / (sigma_t * sigma_t);
    Hypothesis h{x, 0.0, 0};
    for (int f = 0; f < model.frames(); f += stride) {
        double u, v, best = cap;
        if (model.project(f, x, u, v)) {
            for (int k = 0; k < model.candidate_count(f); ++k) {
                const Eigen::Vector2d d = model.candidate(f, k);
                best = std::min(best, ((d.x() - u) * (d.x() - u) + (d.y() - v) * (d.y() - v)) * inv_s2);
            }
        }
        h.score += best;
        if (best < cap) ++h.support;
    }
    return h;
}

}  // namespace

bool triangulate(const CostModel& model, int f1, const Eigen::Vector2d& d1, int f2,
                 const Eigen::Vector2d& d2, double min_angle, Eigen::Vector3d& x) {
    Eigen::Matrix<double, 4, 4> A;
    const Matrix34& P1 = model.projection(f1);
    const Matrix34& P2 = model.projection(f2);
    A.row(0) = d1.x() * P1.row(2) - P1.row(0);
    A.row(1) = d1.y() * P1.row(2) - P1.row(1);
    A.row(2) = d2.x() * P2.row(2) - P2.row(0);
    A.row(3) = d2.y() * P2.row(2) - P2.row(1);
    // Inhomogeneous least squares: the tip is a finite point, within 1 m.
    const Eigen::Matrix<double, 4, 3> M = A.leftCols<3>();
    const Eigen::Matrix3d N = M.transpose() * M;
    x = N.ldlt().solve(-M.transpose() * A.col(3));
    if (!x.allFinite()) return false;
    if (model.candidate_depth(f1, x) <= 0.0 || model.candidate_depth(f2, x) <= 0.0) return false;
    const Eigen::Vector3d r1 = (model.camera_centre(f1) - x).normalized();
    const Eigen::Vector3d r2 = (model.camera_centre(f2) - x).normalized();
    return std::acos(std::clamp(r1.dot(r2), -1.0, 1.0)) >= min_angle;
}

double image_separation(const CostModel& model, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const int n = model.frames();
    const int step = std::max(1, n / 16);
    double sum = 0.0;
    int count = 0;
    for (int f = 0; f < n; f += step) {
        double ua, va, ub, vb;
        if (!model.project(f, a, ua, va) || !model.project(f, b, ub, vb)) continue;
        sum += std::hypot(ua - ub, va - vb);
        ++count;
    }
    // Points that are never both visible are told apart in {H}.
    return count > 0 ? sum / count : 1e3 * (a - b).norm();
}

Seeds ransac_seeds(const CostModel& model, const Config& config, int iterations) {
    Seeds seeds;
    const int n = model.frames();
    if (n < 2) return seeds;
    std::mt19937 rng(config.ransac_seed);
    std::uniform_int_distribution<int> pick(0, n - 1);
    std::vector<Hypothesis> hyps;
    hyps.reserve(iterations);
    const int stride = std::max(1, n / 40);
    for (int it = 0; it < iterations; ++it) {
        const int f1 = pick(rng);
        int f2 = pick(rng);
        if (f2 == f1) f2 = (f1 + 1 + pick(rng) % (n - 1)) % n;
        const int k1 = draw_rank(rng, model.candidate_count(f1), config.rank_prior_ratio);
        const int k2 = draw_rank(rng, model.candidate_count(f2), config.rank_prior_ratio);
        Eigen::Vector3d x;
        if (!triangulate(model, f1, model.candidate(f1, k1), f2, model.candidate(f2, k2),
                         config.min_pair_angle, x)) {
            ++seeds.rejected_for_angle;
            continue;
        }
        if (model.prior().penetration(x) > 0.0) continue;
        ++seeds.hypotheses;
        hyps.push_back(score(model, x, config.sigma_t_px, stride));
    }
    // Preemptive scoring: all hypotheses on a subset of frames, the best few on all.
    const auto by_score = [](const Hypothesis& a, const Hypothesis& b) { return a.score < b.score; };
    const std::size_t keep = std::min<std::size_t>(hyps.size(), 4 * config.max_starts + 8);
    std::partial_sort(hyps.begin(), hyps.begin() + keep, hyps.end(), by_score);
    hyps.resize(keep);
    int best_support = 0;
    for (Hypothesis& h : hyps) {
        h = score(model, h.x, config.sigma_t_px, 1);
        best_support = std::max(best_support, h.support);
    }
    std::sort(hyps.begin(), hyps.end(), by_score);
    // A seed worth a Nelder-Mead run could become a well-supported optimum.
    const double needed = 0.5 * std::max<double>({double(config.min_detections),
                                                  config.min_support_fraction * n,
                                                  config.support_ratio * best_support});
    const double min_px = kInlierSigmas * config.sigma_t_px;
    for (const Hypothesis& h : hyps) {
        if (static_cast<int>(seeds.points.size()) >= config.max_starts) break;
        if (h.support < needed || h.support < config.min_detections) continue;
        const bool distinct = std::all_of(seeds.points.begin(), seeds.points.end(),
                                          [&](const Eigen::Vector3d& p) {
                                              return image_separation(model, p, h.x) > min_px &&
                                                     (p - h.x).norm() > config.seed_separation;
                                          });
        if (distinct) seeds.points.push_back(h.x);
    }
    return seeds;
}

}  // namespace tipflow::estimator::detail
