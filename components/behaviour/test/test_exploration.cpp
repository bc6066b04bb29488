#include <catch2/catch.hpp>

#include "tipflow/behaviour/exploration.hpp"
#include "tipflow/hal/robot_model.hpp"

using namespace tipflow::behaviour;

namespace {
tipflow::hal::RobotModel domo() {
  return tipflow::hal::RobotModel::load(std::string(TIPFLOW_HAL_ROBOTS_DIR) + "/domo.urdf",
                                        std::string(TIPFLOW_HAL_ROBOTS_DIR) + "/domo.yaml");
}
}  // namespace

TEST_CASE("exploration starts and ends at home, smoothly") {
  ExplorationParams p;
  Eigen::VectorXd home = Eigen::VectorXd::LinSpaced(6, -0.5, 0.5);
  CHECK((exploration_pose(home, 0.0, p) - home).norm() == Approx(0).margin(1e-12));
  CHECK((exploration_pose(home, p.duration_s, p) - home).norm() == Approx(0).margin(1e-12));
  CHECK((exploration_pose(home, 1e-3, p) - home).norm() < 1e-5);  // zero slope at the start
  CHECK((exploration_pose(home, p.duration_s / 2, p) - home).norm() > 0.1);
}

TEST_CASE("exploration turns the tool mostly about axes across it, keeping the tip in view and inside limits") {
  const auto model = domo();
  ExplorationParams p;
  const Eigen::Vector3d tip(0, 0, 0.25);  // a long tool along +z_H
  std::vector<Eigen::Vector3d> axes;
  double across = 0, along = 0;
  double u_min = 1e9, u_max = -1e9, v_min = 1e9, v_max = -1e9;
  Eigen::Isometry3d prev = model.T_cam_hand(model.home());
  for (double t = 0; t <= p.duration_s; t += 0.075) {
    const Eigen::VectorXd q = exploration_pose(model.home(), t, p);
    for (int j = 0; j < model.dof(); ++j) {
      CHECK(q[j] > model.joint_limits()[j].lower);
      CHECK(q[j] < model.joint_limits()[j].upper);
    }
    const Eigen::Isometry3d T = model.T_cam_hand(q);
    const Eigen::Vector3d p_cam = model.camera_K() * (T * tip);
    const double u = p_cam.x() / p_cam.z(), v = p_cam.y() / p_cam.z();
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    CHECK(u > 20);
    CHECK(u < model.image_width() - 20);
    CHECK(v > 20);
    CHECK(v < model.image_height() - 20);
    // The relative rotation between frames, split along and across the tool axis.
    const Eigen::AngleAxisd d((prev.rotation().transpose() * T.rotation()));
    const Eigen::Vector3d w = d.angle() * d.axis();  // in {H}
    along += std::abs(w.z());
    across += w.head<2>().norm();
    prev = T;
  }
  CHECK(across > 3 * along);
  // Varied views: the tip sweeps a good part of the image.
  INFO("u " << u_min << ".." << u_max << ", v " << v_min << ".." << v_max);
  CHECK(u_max - u_min > 100);
  CHECK(v_max - v_min > 60);
}
