#include "tipflow/estimator/estimator.hpp"

#include <string>

namespace tipflow::estimator {

Eigen::Vector2d predict(const Camera& camera, const Eigen::Isometry3d& T_cam_hand,
                        const Eigen::Vector3d& tip_hand) {
    const Eigen::Vector3d p = T_cam_hand * tip_hand;
    if (!(p.z() > 0.0)) {
        throw EstimatorError("predict: the point is not in front of the camera (z = " +
                             std::to_string(p.z()) + " m)");
    }
    const Eigen::Vector3d h = camera.K * p;
    return {h.x() / h.z(), h.y() / h.z()};
}

double mean_prediction_error(const Camera& camera, const std::vector<Eigen::Isometry3d>& T_cam_hand,
                             const std::vector<Eigen::Vector2d>& labelled_px,
                             const Eigen::Vector3d& tip_hand) {
    if (T_cam_hand.size() != labelled_px.size()) {
        throw EstimatorError("mean_prediction_error: " + std::to_string(T_cam_hand.size()) +
                             " poses but " + std::to_string(labelled_px.size()) + " labels");
    }
    if (T_cam_hand.empty()) throw EstimatorError("mean_prediction_error: no labelled frames");
    double sum = 0.0;
    for (std::size_t i = 0; i < T_cam_hand.size(); ++i) {
        sum += (predict(camera, T_cam_hand[i], tip_hand) - labelled_px[i]).norm();
    }
    return sum / T_cam_hand.size();
}

}  // namespace tipflow::estimator
