#include "synthetic.hpp"

#include <Eigen/Geometry>

namespace tipflow::estimator::synthetic {

Camera camera() {
    Camera c;
    c.width = 640;
    c.height = 480;
    c.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
    return c;
}

namespace {

bool visible(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& p) {
    const Eigen::Vector3d c = T * p;
    if (c.z() < 0.1) return false;
    const double u = cam.K(0, 0) * c.x() / c.z() + cam.K(0, 2);
    const double v = cam.K(1, 1) * c.y() / c.z() + cam.K(1, 2);
    return u > 10 && u < cam.width - 10 && v > 10 && v < cam.height - 10;
}

}  // namespace

std::vector<Eigen::Isometry3d> turning_hand_poses(int n, unsigned seed, const Eigen::Vector3d& keep_visible) {
    const Camera cam = camera();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> across(-0.7, 0.7), about_axis(-0.4, 0.4);
    std::uniform_real_distribution<double> depth(0.4, 0.7), side(-0.05, 0.05), height(0.05, 0.12);
    // Columns: x_H toward the camera (forearm behind the hand), y_H = x_C, z_H up.
    Eigen::Matrix3d R0;
    R0.col(0) = Eigen::Vector3d(0, 0, -1);
    R0.col(1) = Eigen::Vector3d(1, 0, 0);
    R0.col(2) = Eigen::Vector3d(0, -1, 0);
    std::vector<Eigen::Isometry3d> poses;
    while (static_cast<int>(poses.size()) < n) {
        const Eigen::Vector3d w(across(rng), across(rng), about_axis(rng));
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = R0 * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
        T.translation() = Eigen::Vector3d(side(rng), height(rng), depth(rng));
        if (visible(cam, T, keep_visible) && visible(cam, T, Eigen::Vector3d::Zero())) poses.push_back(T);
    }
    return poses;
}

Candidate noisy_projection(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& p,
                           double noise_px, std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, noise_px);
    const Eigen::Vector3d h = cam.K * (T * p);
    return {h.x() / h.z() + noise(rng), h.y() / h.z() + noise(rng), -1.0, 1.0};
}

Candidate uniform_outlier(const Camera& cam, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0.0, cam.width - 1.0), v(0.0, cam.height - 1.0);
    return {u(rng), v(rng), -1.0, 0.5};
}

std::vector<Observation> single_candidate_sequence(int n, const Eigen::Vector3d& tip, double noise_px,
                                                   double outlier_fraction, unsigned seed,
                                                   std::vector<bool>* is_outlier) {
    const Camera cam = camera();
    std::mt19937 rng(seed + 1000u);
    std::bernoulli_distribution outlier(outlier_fraction);
    std::vector<Observation> obs;
    if (is_outlier != nullptr) is_outlier->clear();
    for (const Eigen::Isometry3d& T : turning_hand_poses(n, seed, tip)) {
        const bool out = outlier(rng);
        obs.push_back({T, {out ? uniform_outlier(cam, rng) : noisy_projection(cam, T, tip, noise_px, rng)}});
        if (is_outlier != nullptr) is_outlier->push_back(out);
    }
    return obs;
}

}  // namespace tipflow::estimator::synthetic
