#include "tipflow/edge_motion/kinematic_gate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace tipflow::edge_motion {

namespace {

constexpr double kMinDepth = 0.05;  // m; nearer than this a point cannot be imaged sensibly

void check_gate(const Gate& gate) {
  const Eigen::Matrix3d& K = gate.K;
  if (!K.allFinite() || !(K(0, 0) > 0.0) || !(K(1, 1) > 0.0) || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
    throw EdgeMotionError("gate K must be a pinhole matrix [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  auto check_pose = [](const Eigen::Isometry3d& T, const char* name) {
    const Eigen::Matrix3d R = T.linear();
    if (!T.matrix().allFinite() || !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-3) || R.determinant() < 0.0)
      throw EdgeMotionError(std::string("gate ") + name + " is not a rigid transform (rotation not orthonormal within 1e-3)");
  };
  check_pose(gate.T_cam_hand_prev, "T_cam_hand_prev");
  check_pose(gate.T_cam_hand_cur, "T_cam_hand_cur");
}

Eigen::Isometry3d relative_motion(const Gate& gate) { return gate.T_cam_hand_cur * gate.T_cam_hand_prev.inverse(); }

}  // namespace

Eigen::Matrix3d fundamental_matrix(const Gate& gate) {
  check_gate(gate);
  const Eigen::Isometry3d T_rel = relative_motion(gate);
  const Eigen::Vector3d t = T_rel.translation();
  Eigen::Matrix3d t_cross;
  t_cross << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d K_inv = gate.K.inverse();
  return K_inv.transpose() * t_cross * T_rel.linear() * K_inv;
}

KinematicGate::KinematicGate(const Gate& gate, const Params& params)
    : K_(gate.K), reach_(params.gate_reach), sigma2_(params.gate_sigma_px * params.gate_sigma_px) {
  check_gate(gate);
  K_inv_ = K_.inverse();
  const Eigen::Isometry3d T_rel_inv = relative_motion(gate).inverse();
  R_inv_ = T_rel_inv.linear();
  t_inv_ = T_rel_inv.translation();
  hand_cur_ = gate.T_cam_hand_cur.translation();
}

Eigen::Vector2d KinematicGate::project_prev(const Eigen::Vector3d& x_cur) const {
  const Eigen::Vector3d x = K_ * (R_inv_ * x_cur + t_inv_);
  return x.head<2>() / x.z();
}

double KinematicGate::mahalanobis(cv::Point2f p, cv::Point2f d, const cv::Matx22f& cov) const {
  const Eigen::Vector3d ray = K_inv_ * Eigen::Vector3d(p.x, p.y, 1.0);
  // Depths z with |z ray - hand| <= reach; a ray that misses the sphere uses its closest approach.
  const double rr = ray.squaredNorm(), rh = ray.dot(hand_cur_);
  const double disc = rh * rh - rr * (hand_cur_.squaredNorm() - reach_ * reach_);
  const double half = disc > 0.0 ? std::sqrt(disc) : 0.0;
  double z_near = std::max(kMinDepth, (rh - half) / rr), z_far = (rh + half) / rr;
  // The point must also lie in front of the previous camera: depth_prev(z) = slope z + offset.
  const double slope = (R_inv_ * ray).z(), offset = t_inv_.z();
  if (slope > 0.0) z_near = std::max(z_near, (kMinDepth - offset) / slope);
  else if (slope < 0.0) z_far = std::min(z_far, (kMinDepth - offset) / slope);
  else if (offset < kMinDepth) return std::numeric_limits<double>::infinity();
  if (z_far < z_near) return std::numeric_limits<double>::infinity();

  // Mahalanobis distance from q = p - d to the segment [a, b] of the epipolar line.
  const Eigen::Vector2d a = project_prev(z_near * ray), b = project_prev(z_far * ray);
  const Eigen::Vector2d q(p.x - d.x, p.y - d.y);
  Eigen::Matrix2d S{{cov(0, 0) + sigma2_, cov(0, 1)}, {cov(1, 0), cov(1, 1) + sigma2_}};
  const Eigen::Matrix2d S_inv = S.inverse();
  const Eigen::Vector2d ab = b - a, aq = q - a;
  const double len = ab.dot(S_inv * ab);
  const double s = len > 0.0 ? std::clamp(ab.dot(S_inv * aq) / len, 0.0, 1.0) : 0.0;
  const Eigen::Vector2d r = aq - s * ab;
  return std::sqrt(r.dot(S_inv * r));
}

double KinematicGate::factor(cv::Point2f p, cv::Point2f d, const cv::Matx22f& cov) const {
  const double m = mahalanobis(p, d, cov);
  return std::exp(-0.5 * m * m);
}

}  // namespace tipflow::edge_motion
