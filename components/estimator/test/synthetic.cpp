#include "synthetic.hpp"

#include "tipflow/estimator/estimator.hpp"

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

namespace {

// One edge at pixel x running along dir.
void push_edge(EdgeFrame& f, const Eigen::Vector2d& x, const Eigen::Vector2d& dir) {
  f.edges.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()),
                     static_cast<float>(std::atan(dir.y() / (std::abs(dir.x()) > 1e-9 ? dir.x() : 1e-9))), 1.0f});
}

// A tool's two sides in the image from pixel b to pixel e, r_b pixels from
// the axis's image at b and r_e at e.
void push_sides(EdgeFrame& f, const Eigen::Vector2d& b, const Eigen::Vector2d& e, double r_b, double r_e) {
  const Eigen::Vector2d d = (e - b).normalized(), n(-d.y(), d.x());
  for (const double s : {-1.0, 1.0})
    for (double t = 0; t <= 1.0; t += 0.02)
      push_edge(f, b + t * (e - b) + s * ((1 - t) * r_b + t * r_e) * n, e + s * r_e * n - (b + s * r_b * n));
}

}  // namespace

EdgeFrame faced_frame(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& end,
                      const Eigen::Vector3d& axis, double face, double body) {
  EdgeFrame f;
  f.T_cam_hand = T;
  const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  for (int k = 0; k < 64 && face > 0; ++k) {
    const double phi = 2 * M_PI * k / 64;
    const Eigen::Vector3d p = end + face * (std::cos(phi) * u + std::sin(phi) * w);
    const Eigen::Vector3d q = end + face * (std::cos(phi + 0.01) * u + std::sin(phi + 0.01) * w);
    push_edge(f, predict(cam, T, p), predict(cam, T, q) - predict(cam, T, p));
  }
  // The sides: the outline of the body's image, `body` across the axis in
  // the image, from 3 body widths behind the end to the end (or to the point).
  const Eigen::Vector2d e = predict(cam, T, end), b = predict(cam, T, end - 3 * body * axis);
  const double r_end = (face > 0 ? face : 0.0) * cam.K(0, 0) / (T * end).z();
  const double r_back = body * cam.K(0, 0) / (T * (end - 3 * body * axis)).z();
  push_sides(f, b, e, r_back, r_end);
  return f;
}

EdgeFrame domed_frame(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& apex,
                      const Eigen::Vector3d& axis, double dome) {
  EdgeFrame f;
  f.T_cam_hand = T;
  const Eigen::Vector3d centre_h = apex - dome * axis;
  const Eigen::Vector2d c = predict(cam, T, centre_h), b = predict(cam, T, centre_h - 3 * dome * axis);
  const Eigen::Vector2d d = (c - b).normalized();
  // The outline: the sphere's points whose ray from the camera grazes it, a
  // circle about the camera-to-centre line.
  const Eigen::Vector3d C = T * centre_h;
  const double k = 1.0 - dome * dome / C.squaredNorm();
  const Eigen::Vector3d on = C * k, ray = C.normalized();
  const Eigen::Vector3d u = ray.unitOrthogonal(), w = ray.cross(u);
  const double rho = dome * std::sqrt(k);
  // Its points are in the camera frame already.
  const auto image = [&](const Eigen::Vector3d& p) { return predict(cam, Eigen::Isometry3d::Identity(), p); };
  for (int j = 0; j < 128; ++j) {
    const double phi = 2 * M_PI * j / 128;
    const Eigen::Vector2d x = image(on + rho * (std::cos(phi) * u + std::sin(phi) * w));
    const Eigen::Vector2d y = image(on + rho * (std::cos(phi + 0.01) * u + std::sin(phi + 0.01) * w));
    if ((x - c).dot(d) >= 0) push_edge(f, x, y - x);
  }
  const double r_c = dome * cam.K(0, 0) / C.z();
  const double r_b = dome * cam.K(0, 0) / (T * (centre_h - 3 * dome * axis)).z();
  push_sides(f, b, c, r_b, r_c);
  return f;
}

}  // namespace tipflow::estimator::synthetic
