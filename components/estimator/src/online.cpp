#include "tipflow/estimator/estimator.hpp"

#include "validate.hpp"

#include <algorithm>
#include <string>
#include <utility>

namespace tipflow::estimator {

OnlineEstimator::OnlineEstimator(Camera camera, Config config, int reoptimise_every)
    : camera_(std::move(camera)), config_(std::move(config)), reoptimise_every_(reoptimise_every) {
    validate(camera_, config_);
    if (reoptimise_every_ < 1) throw EstimatorError("OnlineEstimator: reoptimise_every must be >= 1");
}

void OnlineEstimator::add(Observation observation) {
    try {
        validate_observations({observation});
    } catch (const EstimatorError& e) {
        throw EstimatorError("OnlineEstimator::add: observation " + std::to_string(observations_.size()) +
                             " rejected: " + e.what());
    }
    observations_.push_back(std::move(observation));
    if (++since_refit_ >= reoptimise_every_) refit();
}

std::optional<Estimate> OnlineEstimator::refit() {
    since_refit_ = 0;
    std::vector<Eigen::Vector3d> warm;
    if (current_) {
        for (const Alternative& a : current_->alternatives) warm.push_back(a.tip_hand);
    }
    // Warm starts carry the search between refits, so a quarter of the RANSAC suffices.
    Config cfg = config_;
    if (current_) cfg.ransac_iterations = std::max(1, config_.ransac_iterations / 4);
    try {
        current_ = estimate_tip(camera_, observations_, cfg, warm);
        last_error_.clear();
    } catch (const EstimatorError& e) {
        last_error_ = e.what();
    }
    return current_;
}

}  // namespace tipflow::estimator
