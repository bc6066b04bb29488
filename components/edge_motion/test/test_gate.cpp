#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <Eigen/Geometry>

#include "tipflow/edge_motion/kinematic_gate.hpp"

namespace em = tipflow::edge_motion;

namespace {

struct Observation {
  cv::Point2f p;  // current position
  cv::Point2f d;  // motion prev -> cur
};

cv::Point2f project(const Eigen::Matrix3d& K, const Eigen::Vector3d& x_cam) {
  const Eigen::Vector3d u = K * x_cam;
  return {static_cast<float>(u.x() / u.z()), static_cast<float>(u.y() / u.z())};
}

Observation observe(const em::Gate& g, const Eigen::Vector3d& prev_cam, const Eigen::Vector3d& cur_cam, cv::RNG& rng,
                    double noise_px) {
  const cv::Point2f p_prev = project(g.K, prev_cam), p_cur = project(g.K, cur_cam);
  const cv::Point2f noise(static_cast<float>(rng.gaussian(noise_px)), static_cast<float>(rng.gaussian(noise_px)));
  return {p_cur, p_cur - p_prev + noise};
}

em::Gate moving_hand() {
  em::Gate g;
  g.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  g.T_cam_hand_prev = Eigen::Translation3d(0.02, 0.08, 0.55) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0.5).normalized());
  g.T_cam_hand_cur = g.T_cam_hand_prev * Eigen::AngleAxisd(0.06, Eigen::Vector3d(0.2, 1, 0.3).normalized());
  g.T_cam_hand_cur.translation() += Eigen::Vector3d(0.006, -0.003, 0.002);
  return g;
}

// Points of a held tool and fist: a box around the hand origin stretched along +z_H.
std::vector<Eigen::Vector3d> hand_points(cv::RNG& rng, int n) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i)
    pts.emplace_back(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.3));
  return pts;
}

const cv::Matx22f kCov(0.1f, 0.0f, 0.0f, 0.1f);

}  // namespace

TEST_CASE("hand-attached points satisfy the epipolar constraint of F") {
  const em::Gate g = moving_hand();
  const Eigen::Matrix3d F = em::fundamental_matrix(g);
  cv::RNG rng(5);
  for (const auto& x_h : hand_points(rng, 50)) {
    const cv::Point2f a = project(g.K, g.T_cam_hand_prev * x_h), b = project(g.K, g.T_cam_hand_cur * x_h);
    const Eigen::Vector3d x_prev(a.x, a.y, 1), x_cur(b.x, b.y, 1);
    const Eigen::Vector3d line = F * x_prev;
    REQUIRE(std::abs(x_cur.dot(line)) / line.head<2>().norm() < 0.01);  // px from the epipolar line
    const Eigen::Vector3d off(b.x + 4.0 * line.x() / line.head<2>().norm(), b.y + 4.0 * line.y() / line.head<2>().norm(), 1);
    REQUIRE(std::abs(off.dot(line)) / line.head<2>().norm() == Approx(4.0).margin(0.01));
  }
}

TEST_CASE("the kinematic gate passes hand-fixed points and rejects independent motion") {
  const em::Gate g = moving_hand();
  const em::KinematicGate gate(g, em::Params{});
  cv::RNG rng(9);

  int passed = 0;
  const auto pts = hand_points(rng, 300);
  for (const auto& x_h : pts) {
    const Observation o = observe(g, g.T_cam_hand_prev * x_h, g.T_cam_hand_cur * x_h, rng, 0.3);
    if (gate.factor(o.p, o.d, kCov) > 0.5) ++passed;
  }
  CAPTURE(passed);
  REQUIRE(passed >= 0.95 * pts.size());

  // People behind the tool, 1-3 m away, walking 5 cm per frame mostly across the view. Motion
  // along its epipolar line, at a depth the hand can reach, is indistinguishable from the hand's,
  // so every walker far off its epipolar line must be rejected and most walkers overall.
  const Eigen::Matrix3d F = em::fundamental_matrix(g);
  int rejected = 0, off_line = 0, off_line_rejected = 0;
  const int n_independent = 300;
  for (int i = 0; i < n_independent; ++i) {
    const Eigen::Vector3d x_prev(rng.uniform(-1.0, 1.0), rng.uniform(-0.7, 0.7), rng.uniform(1.0, 3.0));
    const Eigen::Vector3d v(rng.uniform(0.5, 1.0) * (rng.uniform(0, 2) ? 1 : -1), rng.uniform(-0.2, 0.2), rng.uniform(-0.4, 0.4));
    const Observation o = observe(g, x_prev, x_prev + 0.05 * v.normalized(), rng, 0.3);
    const double gate_value = gate.factor(o.p, o.d, kCov);
    const Eigen::Vector3d line = F * Eigen::Vector3d(o.p.x - o.d.x, o.p.y - o.d.y, 1.0);
    const double line_distance = std::abs(line.dot(Eigen::Vector3d(o.p.x, o.p.y, 1.0))) / line.head<2>().norm();
    if (gate_value < 0.1) ++rejected;
    if (line_distance > 6.0) {
      ++off_line;
      if (gate_value < 0.01) ++off_line_rejected;
    }
  }
  CAPTURE(rejected, off_line, off_line_rejected);
  REQUIRE(off_line > n_independent / 4);
  REQUIRE(off_line_rejected == off_line);
  REQUIRE(rejected >= n_independent / 2);
}

TEST_CASE("with the hand at rest the gate falls back to the rotation-only prediction") {
  em::Gate g = moving_hand();
  g.T_cam_hand_cur = g.T_cam_hand_prev;
  REQUIRE(em::fundamental_matrix(g).isZero(1e-12));
  const em::KinematicGate gate(g, em::Params{});
  const cv::Point2f p(300, 200);
  REQUIRE(gate.factor(p, {0.0f, 0.0f}, kCov) > 0.99);
  // gate_sigma_px = 1.5 px of calibration slack: 5 px of unexplained motion is well outside it.
  REQUIRE(gate.factor(p, {5.0f, 0.0f}, kCov) < 0.01);
  REQUIRE(gate.factor(p, {0.0f, -5.0f}, kCov) < 0.01);

  // Pure rotation about the camera centre: points move by the homography K R K^-1.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  g.T_cam_hand_cur = Eigen::Isometry3d(R) * g.T_cam_hand_prev;
  const em::KinematicGate rotating(g, em::Params{});
  const Eigen::Vector3d q = g.K * R * g.K.inverse() * Eigen::Vector3d(300, 200, 1);
  const cv::Point2f moved(static_cast<float>(q.x() / q.z()), static_cast<float>(q.y() / q.z()));
  REQUIRE(cv::norm(moved - p) > 4.0);
  REQUIRE(rotating.factor(moved, moved - p, kCov) > 0.99);
  REQUIRE(rotating.factor(moved, {0.0f, 0.0f}, kCov) < 0.01);
}

TEST_CASE("an ambiguous edge is not rejected for motion it cannot measure") {
  em::Gate g = moving_hand();
  g.T_cam_hand_cur = g.T_cam_hand_prev;
  const em::KinematicGate gate(g, em::Params{});
  // Variance 25 px^2 along x: a 5 px error along x is within the measurement's own ambiguity.
  const cv::Matx22f along_x(25.0f, 0.0f, 0.0f, 0.1f);
  REQUIRE(gate.factor({300, 200}, {5.0f, 0.0f}, along_x) > 0.6);
  REQUIRE(gate.factor({300, 200}, {0.0f, 5.0f}, along_x) < 0.01);
}
