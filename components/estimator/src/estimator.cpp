#include "tipflow/estimator/estimator.hpp"

#include "cost_model.hpp"
#include "initialisation.hpp"
#include "median.hpp"
#include "search.hpp"
#include "validate.hpp"
#include "tipflow/estimator/tool_end.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace tipflow::estimator {

namespace {

using detail::CostModel;
using detail::Optimum;

std::string fmt(const Eigen::Vector3d& x) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", x.x(), x.y(), x.z());
    return buf;
}

// Fraction of the frames in which x projects inside the image, at least 5 %
// of its smaller side from the edge (1 when the image size is unknown).
double in_view_fraction(const CostModel& model, const Camera& camera, const Eigen::Vector3d& x) {
    if (camera.width <= 0 || camera.height <= 0 || model.frames() == 0) return 1.0;
    const double margin = 0.05 * std::min(camera.width, camera.height);
    int inside = 0;
    for (int f = 0; f < model.frames(); ++f) {
        double u = 0, v = 0;
        if (model.project(f, x, u, v) && u >= margin && v >= margin && u <= camera.width - 1 - margin &&
            v <= camera.height - 1 - margin)
            ++inside;
    }
    return double(inside) / model.frames();
}

// The paper takes the tip to be the most distal part moving with the hand:
// among well-supported optima, the one farthest from the hand wins. tipflow,
// beyond the paper: an optimum is out of that race when another, within
// Config::distal_margin (30 mm) of its distance from the hand, has a posterior
// more than 1 / Config::distal_posterior_ratio (0.75) times its own. Optima a
// fist's or a handle's length apart are still told apart by distance alone, as
// the paper says; optima a few millimetres apart, which distance cannot tell
// apart, are told apart by the data. Measured: with every candidate of a frame
// allowed to explain it, a point beside the tool where clutter candidates of
// many frames happen to line up is well supported too (79 frames against the
// tip's 129, at 0.45 of its posterior), and without the rule it won whenever
// it lay a few millimetres farther out: 32-114 mm errors on 4 of 109 simulated
// sequences, 1.7-4.7 mm with it, and no sequence worse by more than 0.8 mm.
// Out of the race as well: an optimum whose supporting frames are, for
// Config::shared_detections (0.7) of them or more, explained by the same
// candidates as a better-supported optimum's. It is the same thing seen
// again, at a depth those views do not fix, not another part: on the shared
// sample played backwards, edge-max's pass 1 had the tip (35 frames) and a
// point 0.1 m beyond it along the first half's lines of sight (31 frames,
// 27 of them by the tip's own candidates, its views spread 5.7 deg rms
// against the tip's 19); as the more distal it won, 153 mm off. On the 287
// simulated sequences one estimate moved by more than 1 mm (2.3 -> 4.3 mm).
// Also beyond the paper: the tip was in view while the robot watched it, so
// optima that sit at or beyond the image's edge in more than a tenth of the
// frames come second. Something the frame cuts off, as the forearm leaving
// the image is, moves with the hand too and can lie farther from it than a
// short tool's tip; without the robot's body in the prior, this keeps it from
// winning.
std::vector<Alternative> rank_alternatives(const CostModel& model, const Camera& camera, const Config& config,
                                           const std::vector<Optimum>& optima) {
    std::vector<Alternative> alts;
    // Which candidate of each frame explains each optimum (-1: none).
    std::vector<std::vector<int>> explained;
    int best_support = 0;
    for (const Optimum& o : optima) {
        Alternative a;
        a.tip_hand = o.x;
        a.log_posterior = -o.cost;
        auto& by = explained.emplace_back(static_cast<std::size_t>(model.frames()), -1);
        for (int f = 0; f < model.frames(); ++f) by[static_cast<std::size_t>(f)] = model.explaining_candidate(f, o.x);
        a.support = static_cast<int>(std::count_if(by.begin(), by.end(), [](int k) { return k >= 0; }));
        a.distance_from_hand = o.x.norm();
        a.in_view = in_view_fraction(model, camera, o.x);
        best_support = std::max(best_support, a.support);
        alts.push_back(a);
    }
    const double needed = std::max<double>(
        {double(config.min_detections), config.min_support_fraction * model.frames(),
         config.support_ratio * best_support});
    bool any_in_view = false;
    for (Alternative& a : alts) {
        a.well_supported = a.support >= needed;
        any_in_view = any_in_view || (a.well_supported && a.in_view >= kMinInView);
    }
    // The pool: well supported, and in view if any such is.
    const auto in_pool = [&](const Alternative& a) {
        return a.well_supported && (!any_in_view || a.in_view >= kMinInView);
    };
    for (Alternative& a : alts) {
        if (!in_pool(a)) continue;
        for (const Alternative& b : alts) {
            if (&b == &a || !in_pool(b) || b.log_posterior <= 0.0) continue;
            if (std::abs(b.distance_from_hand - a.distance_from_hand) <= config.distal_margin &&
                a.log_posterior < config.distal_posterior_ratio * b.log_posterior)
                a.outweighed = true;
        }
    }
    for (std::size_t i = 0; i < alts.size(); ++i) {
        Alternative& a = alts[i];
        if (!in_pool(a) || a.support == 0) continue;
        for (std::size_t j = 0; j < alts.size(); ++j) {
            const Alternative& b = alts[j];
            if (j == i || !in_pool(b) || b.support <= a.support) continue;
            int shared = 0;
            for (std::size_t f = 0; f < explained[i].size(); ++f)
                shared += explained[i][f] >= 0 && explained[i][f] == explained[j][f];
            if (shared >= config.shared_detections * a.support) {
                a.shadowed = true;
                break;
            }
        }
    }
    int chosen = -1;
    for (std::size_t i = 0; i < alts.size(); ++i) {
        const Alternative& a = alts[i];
        if (!in_pool(a) || a.outweighed || a.shadowed) continue;
        if (chosen < 0 || a.distance_from_hand > alts[static_cast<std::size_t>(chosen)].distance_from_hand)
            chosen = static_cast<int>(i);
    }
    if (chosen < 0) {
        throw EstimatorError("no 3D point is consistent with at least " +
                             std::to_string(config.min_detections) + " detections (best explains " +
                             std::to_string(best_support) + " of " + std::to_string(model.frames()) +
                             " frames)");
    }
    alts[chosen].chosen = true;
    return alts;
}

// Largest angle between the viewing rays of the inlier frames at x, as the
// ray farthest from the mean against all others (two linear passes).
double viewpoint_change(const CostModel& model, const std::vector<int>& frames, const Eigen::Vector3d& x) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int f : frames) mean += (model.camera_centre(f) - x).normalized();
    int far = frames.front();
    double far_dot = 2.0;
    for (int f : frames) {
        const double d = (model.camera_centre(f) - x).normalized().dot(mean.normalized());
        if (d < far_dot) far_dot = d, far = f;
    }
    const Eigen::Vector3d r = (model.camera_centre(far) - x).normalized();
    double widest = 0.0;
    for (int f : frames) {
        const double c = std::clamp(r.dot((model.camera_centre(f) - x).normalized()), -1.0, 1.0);
        widest = std::max(widest, std::acos(c));
    }
    return widest;
}

void fill_inliers(const CostModel& model, const std::vector<Observation>& observations,
                  const Camera& camera, Estimate& e) {
    e.chosen_candidate.assign(observations.size(), -1);
    double sq = 0.0;
    std::vector<double> radii;
    const double focal = 0.5 * (camera.K(0, 0) + camera.K(1, 1));
    for (int f = 0; f < model.frames(); ++f) {
        const int k = model.explaining_candidate(f, e.tip_hand);
        if (k < 0) continue;
        const int obs = model.observation_index(f);
        e.chosen_candidate[obs] = k;
        e.inlier_frames.push_back(obs);
        double u = 0.0, v = 0.0;
        model.project(f, e.tip_hand, u, v);
        sq += (model.candidate(f, k) - Eigen::Vector2d(u, v)).squaredNorm();
        const double scale = observations[obs].candidates[k].scale;
        if (scale >= 0.0) radii.push_back(scale * model.candidate_depth(f, e.tip_hand) / focal);
    }
    e.detections_used = static_cast<int>(e.inlier_frames.size());
    e.detections_total = model.frames();
    e.reprojection_rms_px = e.detections_used > 0 ? std::sqrt(sq / e.detections_used) : 0.0;
    if (!radii.empty()) {
        e.tip_radius = detail::upper_median(radii);
    }
}

void fill_covariance(const CostModel& model, const Config& config, Estimate& e) {
    const Eigen::Matrix3d H = detail::hessian(model, e.tip_hand, config.hessian_step);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
    Eigen::Vector3d lambda = eig.eigenvalues();
    const double floor = std::max(1e-9 * std::abs(lambda.maxCoeff()), 1e-6);
    if (!(lambda.minCoeff() > floor)) {
        e.warnings.push_back("the posterior is not curved in every direction at the optimum; "
                             "the covariance is regularised there");
        lambda = lambda.cwiseMax(floor);
    }
    e.covariance = eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
}

Estimate finalise(const CostModel& model, const Camera& camera, const Config& config,
                  const std::vector<Observation>& observations, std::vector<Alternative> alts) {
    Estimate e;
    for (const Alternative& a : alts) {
        if (a.chosen) e.tip_hand = a.tip_hand, e.in_view = a.in_view;
    }
    fill_inliers(model, observations, camera, e);
    if (e.detections_used < config.min_detections) {
        throw EstimatorError("only " + std::to_string(e.detections_used) + " detections agree with the "
                             "best tip; at least " + std::to_string(config.min_detections) + " needed");
    }
    std::vector<int> inlier_frames;
    for (int f = 0; f < model.frames(); ++f) {
        if (e.chosen_candidate[model.observation_index(f)] >= 0) inlier_frames.push_back(f);
    }
    const double change = viewpoint_change(model, inlier_frames, e.tip_hand);
    if (change < config.min_viewpoint_change) {
        throw EstimatorError("the inlier detections span only " + std::to_string(change) +
                             " rad of viewpoint change; at least " +
                             std::to_string(config.min_viewpoint_change) + " rad needed");
    }
    fill_covariance(model, config, e);
    e.on_prior_boundary = model.prior().penetration(e.tip_hand) > 0.0 ||
                          model.prior().distance_to_boundary(e.tip_hand) < config.boundary_margin;
    if (e.on_prior_boundary) {
        e.warnings.push_back("the optimum " + fmt(e.tip_hand) +
                             " lies on the boundary of the prior (robot body or 1 m limit)");
    }
    for (const Alternative& a : alts) {
        if (a.well_supported && !a.chosen) {
            if (a.in_view < kMinInView && a.distance_from_hand > e.tip_hand.norm()) {
                e.warnings.push_back("a more distal optimum " + fmt(a.tip_hand) + " explains " +
                                     std::to_string(a.support) + " frames but is at the image's edge in " +
                                     std::to_string(static_cast<int>(std::lround(100 * (1 - a.in_view)))) +
                                     " % of them (something the frame cuts off); chose " + fmt(e.tip_hand));
            } else if (a.shadowed) {
                e.warnings.push_back("another well-supported optimum " + fmt(a.tip_hand) + " explains " +
                                     std::to_string(a.support) + " frames, most of them by the same candidates as a "
                                     "better-supported one (the same thing, its depth less fixed by those views); chose " +
                                     fmt(e.tip_hand));
            } else if (a.outweighed && a.distance_from_hand > e.tip_hand.norm()) {
                e.warnings.push_back("another well-supported optimum " + fmt(a.tip_hand) + " explains " +
                                     std::to_string(a.support) + " frames and lies " +
                                     std::to_string(static_cast<int>(std::lround(
                                         1000 * (a.distance_from_hand - e.tip_hand.norm())))) +
                                     " mm farther from the hand, but a far more probable optimum lies within " +
                                     std::to_string(static_cast<int>(std::lround(1000 * config.distal_margin))) +
                                     " mm of its distance; chose " + fmt(e.tip_hand));
            } else {
                e.warnings.push_back("another well-supported optimum " + fmt(a.tip_hand) + " explains " +
                                     std::to_string(a.support) + " frames; chose the more distal " +
                                     fmt(e.tip_hand));
            }
        }
    }
    e.alternatives = std::move(alts);
    return e;
}

}  // namespace

bool only_deeper_along_sight(const std::vector<Eigen::Isometry3d>& T_cam_hand, const Eigen::Vector3d& candidate,
                             const Eigen::Vector3d& current, double* angle_deg) {
    if (angle_deg) *angle_deg = 90.0;
    const Eigen::Vector3d d = candidate - current;
    if (d.norm() <= kMaxEndWidth) return false;
    Eigen::Vector3d sight = Eigen::Vector3d::Zero();
    for (const auto& T : T_cam_hand) sight += (T.inverse().translation() - current).normalized();
    if (sight.norm() < 1e-9) return false;
    const double c = std::clamp(std::abs(d.normalized().dot(sight.normalized())), 0.0, 1.0);
    const double angle = std::acos(c) * 180.0 / std::numbers::pi;
    if (angle_deg) *angle_deg = angle;
    return angle < kAlongSightDeg;
}

Estimate estimate_tip(const Camera& camera, const std::vector<Observation>& observations,
                      const Config& config) {
    return estimate_tip(camera, observations, config, {});
}

Estimate estimate_tip(const Camera& camera, const std::vector<Observation>& observations,
                      const Config& config, const std::vector<Eigen::Vector3d>& extra_starts) {
    validate(camera, config);
    validate_observations(observations);
    const CostModel model(camera, observations, config);
    if (model.frames() < config.min_detections) {
        throw EstimatorError("only " + std::to_string(model.frames()) + " of " +
                             std::to_string(observations.size()) +
                             " observations have a tip candidate; at least " +
                             std::to_string(config.min_detections) + " needed");
    }
    const detail::Seeds seeds = detail::ransac_seeds(model, config, config.ransac_iterations);
    std::vector<Eigen::Vector3d> starts;
    for (const Eigen::Vector3d& s : extra_starts) {
        if (s.allFinite() && model.prior().penetration(s) == 0.0) starts.push_back(s);
    }
    starts.insert(starts.end(), seeds.points.begin(), seeds.points.end());
    if (starts.empty()) {
        throw EstimatorError(seeds.hypotheses == 0
                                 ? "too little viewpoint change: no pair of detections triangulates "
                                   "to a point in front of the camera"
                                 : "no 3D point is consistent with at least " +
                                       std::to_string(config.min_detections) + " detections");
    }
    const std::vector<Optimum> optima = detail::optimise_from(model, config, starts);
    return finalise(model, camera, config, observations, rank_alternatives(model, camera, config, optima));
}

}  // namespace tipflow::estimator
