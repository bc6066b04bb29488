#include "validate.hpp"

#include "tipflow/estimator/estimator.hpp"

#include <cmath>
#include <string>

namespace tipflow::estimator {

namespace {

void require(bool ok, const std::string& what) {
    if (!ok) throw EstimatorError(what);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

void validate(const Camera& camera, const Config& c) {
    require(camera.width > 0 && camera.height > 0, "camera: width and height must be positive");
    require(camera.K.allFinite() && camera.K(0, 0) > 0.0 && camera.K(1, 1) > 0.0,
            "camera: K must be finite with positive fx, fy");
    require(camera.K(2, 0) == 0.0 && camera.K(2, 1) == 0.0 && camera.K(2, 2) == 1.0,
            "camera: the last row of K must be [0 0 1]");
    require(positive(c.sigma_t_px), "config: sigma_t_px must be positive");
    require(std::isfinite(c.sigma_f_px), "config: sigma_f_px must be finite");
    require(c.false_detection_prob > 0.0 && c.false_detection_prob < 1.0,
            "config: false_detection_prob (m) must lie in (0, 1)");
    require(positive(c.rank_prior_ratio), "config: rank_prior_ratio must be positive");
    require(c.max_candidates_per_frame >= 1, "config: max_candidates_per_frame must be >= 1");
    require(positive(c.max_distance_from_hand), "config: max_distance_from_hand must be positive");
    require(std::isfinite(c.min_depth) && c.min_depth >= 0.0, "config: min_depth must be >= 0");
    require(c.max_behind_fraction >= 0.0 && c.max_behind_fraction <= 1.0,
            "config: max_behind_fraction must lie in [0, 1]");
    require(c.ransac_iterations >= 1, "config: ransac_iterations must be >= 1");
    require(c.max_starts >= 1, "config: max_starts must be >= 1");
    require(positive(c.nm_initial_step) && positive(c.nm_xtol),
            "config: nm_initial_step and nm_xtol must be positive");
    require(c.nm_max_evaluations >= 10, "config: nm_max_evaluations must be >= 10");
    require(c.min_detections >= 2, "config: min_detections must be >= 2");
    require(std::isfinite(c.min_viewpoint_change) && c.min_viewpoint_change >= 0.0,
            "config: min_viewpoint_change must be >= 0");
    require(positive(c.hessian_step), "config: hessian_step must be positive");
    require(std::isfinite(c.distal_margin) && c.distal_margin >= 0.0, "config: distal_margin must be >= 0");
    require(c.distal_posterior_ratio >= 0.0 && c.distal_posterior_ratio <= 1.0,
            "config: distal_posterior_ratio must lie in [0, 1]");
    require(std::isfinite(c.shared_detections) && c.shared_detections > 0.0,
            "config: shared_detections must be positive (above 1: off)");
    for (std::size_t i = 0; i < c.body.size(); ++i) {
        const BodyVolume& v = c.body[i];
        const std::string name = "config: body[" + std::to_string(i) + "]";
        require(v.a.allFinite() && v.b.allFinite() && v.rotation.allFinite(), name + " is not finite");
        if (v.shape == BodyVolume::Shape::Box) {
            require((v.half_extents.array() >= 0.0).all(), name + ": box half_extents must be >= 0");
            require((v.rotation.transpose() * v.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-6,
                    name + ": box rotation must be orthonormal");
        } else {
            require(v.radius >= 0.0, name + ": radius must be >= 0");
        }
    }
}

void validate_observations(const std::vector<Observation>& observations) {
    for (std::size_t i = 0; i < observations.size(); ++i) {
        const Observation& o = observations[i];
        const std::string name = "observation " + std::to_string(i);
        require(o.T_cam_hand.matrix().allFinite(), name + ": T_cam_hand is not finite");
        const Eigen::Matrix3d R = o.T_cam_hand.linear();
        require((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-3 && R.determinant() > 0.0,
                name + ": T_cam_hand is not rigid (rotation not orthonormal)");
        for (std::size_t k = 0; k < o.candidates.size(); ++k) {
            require(std::isfinite(o.candidates[k].u) && std::isfinite(o.candidates[k].v),
                    name + ": candidate " + std::to_string(k) + " has a non-finite pixel");
        }
    }
}

}  // namespace tipflow::estimator
