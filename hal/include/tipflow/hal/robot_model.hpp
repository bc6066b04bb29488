#pragma once

#include "tipflow/hal/robot_config.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

namespace tipflow::hal {

using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Kinematics and dynamics of the Domo-like arm, from a URDF (urdfdom, turned into a
// KDL chain base -> hand) plus a YAML file with the camera, the SEA figures, the
// watchdog time, the home pose and the body volumes.
// Joint vectors are in the order of joint_names(): arm joints first, then wrist.
// Not thread-safe: the KDL solvers keep scratch state (copies are independent).
class RobotModel {
public:
    static RobotModel load(const std::string& urdf_path, const std::string& yaml_path);

    RobotModel(const RobotModel& other);
    RobotModel& operator=(const RobotModel& other);
    RobotModel(RobotModel&&) noexcept;
    RobotModel& operator=(RobotModel&&) noexcept;
    ~RobotModel();

    int dof() const;
    const std::vector<std::string>& joint_names() const;
    const std::vector<JointLimits>& joint_limits() const;
    // Index of a joint by name; throws HalError naming an unknown joint.
    int joint_index(const std::string& name) const;
    // Paper §5: 4 DOF arm (position control, eq 15) and 2 DOF wrist (orientation, eq 14).
    std::vector<int> arm_joints() const;
    std::vector<int> wrist_joints() const;

    Eigen::Isometry3d T_world_hand(const Eigen::VectorXd& q) const;
    Eigen::Isometry3d T_world_cam() const;  // head fixed during tasks (paper §5)
    Eigen::Isometry3d T_cam_hand(const Eigen::VectorXd& q) const;
    // Geometric Jacobian at the hand origin: rows vx vy vz wx wy wz in world coordinates.
    Jacobian jacobian_world(const Eigen::VectorXd& q) const;
    // The same Jacobian with both blocks expressed in {H} (inverse of paper eq 13).
    Jacobian jacobian_hand(const Eigen::VectorXd& q) const;

    const CameraIntrinsics& camera() const;
    const Eigen::Matrix3d& camera_K() const;
    int image_width() const;
    int image_height() const;

    Eigen::VectorXd gravity_torques(const Eigen::VectorXd& q) const;  // N m
    Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) const;      // kg m^2
    Eigen::VectorXd coriolis_torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;
    const Eigen::Vector3d& gravity() const;  // world frame, m/s^2

    const std::vector<SeaJointParams>& sea() const;
    double watchdog_timeout() const;  // s
    const Eigen::VectorXd& home() const;
    double home_tool_length() const;  // m, the tool the home pose was checked with
    const std::vector<BodyVolume>& body_volumes() const;
    std::vector<BodyVolume> body_volumes(BodyVolume::Frame frame) const;

    const std::string& base_link() const;
    const std::string& hand_link() const;
    const std::string& camera_link() const;

private:
    struct Impl;
    explicit RobotModel(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace tipflow::hal
