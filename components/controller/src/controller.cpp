#include "tipflow/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace tipflow::controller {

namespace {

void require(bool ok, const std::string& what) {
    if (!ok) throw ControllerError(what);
}

bool rigid(const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d R = T.linear();
    return T.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
           R.determinant() > 0.0;
}

void check_joint_list(const std::vector<int>& joints, const char* name) {
    for (int j : joints) {
        require(j >= 0, std::string("config: ") + name + " holds a negative joint index");
    }
}

}  // namespace

ToolController::ToolController(Config config) : config_(std::move(config)) {
    check_joint_list(config_.arm_joints, "arm_joints");
    check_joint_list(config_.wrist_joints, "wrist_joints");
    for (int j : config_.arm_joints) {
        require(std::find(config_.wrist_joints.begin(), config_.wrist_joints.end(), j) ==
                    config_.wrist_joints.end(),
                "config: joint " + std::to_string(j) + " is both an arm and a wrist joint");
    }
    for (double s : {config_.sigma_tarm, config_.sigma_parm, config_.sigma_twrist, config_.sigma_pwrist}) {
        require(std::isfinite(s) && s >= 0.0, "config: controller gains sigma must be finite and >= 0");
    }
    require(std::isfinite(config_.dt) && config_.dt > 0.0, "config: dt must be positive");
    if (config_.max_velocity.size() == 0) config_.max_velocity = Eigen::VectorXd::Ones(1);
    require(config_.max_velocity.allFinite() && (config_.max_velocity.array() > 0.0).all(),
            "config: max_velocity must be positive");
    require(config_.q_min.size() == config_.q_max.size(), "config: q_min and q_max differ in size");
    require((config_.q_min.array() <= config_.q_max.array()).all(), "config: q_min exceeds q_max");
}

void ToolController::check(const StepInput& in) const {
    const auto n = in.q.size();
    require(n > 0 && in.q.allFinite(), "input: q is empty or not finite");
    require(in.J_world.cols() == n, "input: J_world has " + std::to_string(in.J_world.cols()) +
                                        " columns for " + std::to_string(n) + " joints");
    require(in.J_world.allFinite(), "input: J_world is not finite");
    for (int j : config_.arm_joints) require(j < n, "config: arm joint " + std::to_string(j) + " out of range");
    for (int j : config_.wrist_joints) require(j < n, "config: wrist joint " + std::to_string(j) + " out of range");
    require(config_.max_velocity.size() == 1 || config_.max_velocity.size() == n,
            "config: max_velocity needs 1 or " + std::to_string(n) + " entries");
    require(config_.q_min.size() == 0 || config_.q_min.size() == n,
            "config: joint limits need " + std::to_string(n) + " entries");
    require(rigid(in.T_world_hand), "input: T_world_hand is not rigid");
    require(rigid(in.T_world_cam), "input: T_world_cam is not rigid");
    require(in.K.allFinite() && in.K(0, 0) > 0.0 && in.K(1, 1) > 0.0 && in.K(2, 2) == 1.0,
            "input: K is not a camera matrix");
    require(in.tip_hand.allFinite() && in.palm_hand.allFinite(), "input: tip or palm is not finite");
    require(std::isfinite(in.z_f) && in.z_f > 0.0, "input: z_f must be a positive depth");
    require(std::isfinite(in.target.u) && std::isfinite(in.target.v) && std::isfinite(in.target.theta),
            "input: target is not finite");
    const double l = in.tool_length >= 0.0 ? in.tool_length : (in.tip_hand - in.palm_hand).norm();
    require(std::isfinite(l) && l > 1e-6, "input: tool length l must be positive (tip and palm coincide?)");
}

StepOutput ToolController::step(const StepInput& in) const {
    check(in);
    StepOutput out;
    out.geometry = target_geometry(in);
    const TargetGeometry& g = out.geometry;

    // eq 11-12: springs at the tip and the palm, as wrenches at the hand origin.
    const Vector6d Hf_t = force_jacobian_transpose(in.tip_hand) * (g.x_d_hand - in.tip_hand);
    const Vector6d Hf_p = force_jacobian_transpose(in.palm_hand) * (g.x_o_hand - in.palm_hand);
    // eq 13: rotate force and torque into {W}.
    const Eigen::Matrix3d R = in.T_world_hand.linear();
    out.wrench_tip_world << R * Hf_t.head<3>(), R * Hf_t.tail<3>();
    out.wrench_palm_world << R * Hf_p.head<3>(), R * Hf_p.tail<3>();

    // eq 14-15: Jacobian transpose over the wrist and the arm columns.
    const Vector6d f_wrist = config_.sigma_twrist * out.wrench_tip_world + config_.sigma_pwrist * out.wrench_palm_world;
    const Vector6d f_arm = config_.sigma_tarm * out.wrench_tip_world + config_.sigma_parm * out.wrench_palm_world;
    const auto n = in.q.size();
    out.delta = Eigen::VectorXd::Zero(n);
    for (int j : config_.wrist_joints) out.delta[j] = in.J_world.col(j).dot(f_wrist);
    for (int j : config_.arm_joints) out.delta[j] = in.J_world.col(j).dot(f_arm);

    // One scale for all joints keeps the direction of the step.
    double scale = 1.0;
    for (Eigen::Index j = 0; j < n; ++j) {
        const double limit = config_.dt * (config_.max_velocity.size() == 1 ? config_.max_velocity[0]
                                                                             : config_.max_velocity[j]);
        if (std::abs(out.delta[j]) > limit) scale = std::min(scale, limit / std::abs(out.delta[j]));
    }
    out.velocity_limited = scale < 1.0;
    out.delta *= scale;

    out.q_command = in.q + out.delta;
    if (config_.q_min.size() == n) {
        const Eigen::VectorXd clamped = out.q_command.cwiseMax(config_.q_min).cwiseMin(config_.q_max);
        out.joint_limited = (clamped - out.q_command).cwiseAbs().maxCoeff() > 0.0;
        out.q_command = clamped;
        out.delta = out.q_command - in.q;
    }
    return out;
}

ImageErrors ToolController::errors(const StepInput& in) const {
    const Eigen::Isometry3d T_cam_hand = in.T_world_cam.inverse() * in.T_world_hand;
    return controller::errors(in.K, T_cam_hand, in.tip_hand, in.palm_hand, in.target);
}

}  // namespace tipflow::controller
