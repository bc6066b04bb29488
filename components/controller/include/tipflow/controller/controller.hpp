#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <vector>

namespace tipflow::controller {

// Invalid input to the controller, with a message naming the offending field.
class ControllerError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Desired tool pose in the image: the tip at pixel (u, v) and the tool's image
// orientation theta = atan2(dv, du) of the palm-to-tip direction [rad] (v down,
// so positive theta turns clockwise on screen; 0 = tip to the right of the palm).
struct ImageTarget {
    double u = 0.0;
    double v = 0.0;
    double theta = 0.0;
};

struct Config {
    std::vector<int> arm_joints{0, 1, 2, 3};   // columns of J moved by eq 15
    std::vector<int> wrist_joints{4, 5};       // columns of J moved by eq 14
    double sigma_tarm = 1.0;     // gains of eq 14-15 [rad per m^2 of virtual wrench]
    double sigma_parm = 3.0;
    double sigma_twrist = 6.0;
    double sigma_pwrist = 0.0;
    double dt = 1.0 / 30.0;                    // control period [s]
    Eigen::VectorXd max_velocity;              // [rad/s], one per joint or a single value; empty: 1 rad/s
    Eigen::VectorXd q_min;                     // joint limits [rad]; empty: none
    Eigen::VectorXd q_max;
};

// Everything one control step needs, in the frames of the shared conventions.
struct StepInput {
    Eigen::VectorXd q;                                            // N joint angles [rad]
    Eigen::Isometry3d T_world_hand = Eigen::Isometry3d::Identity();
    Jacobian J_world;              // 6xN of the hand origin: rows v_xyz then omega, world axes
    Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    Eigen::Vector3d tip_hand = Eigen::Vector3d::Zero();           // x_t in {H} [m]
    Eigen::Vector3d palm_hand = Eigen::Vector3d::Zero();          // x_p in {H} [m]
    ImageTarget target;
    double z_f = 0.5;              // fixed depth of the target along the optical axis [m]
    double tool_length = -1.0;     // l [m]; < 0: |x_t - x_p|
};

// The target points of Figure 7 in the camera {I}, hand {H} and world {W} frames.
struct TargetGeometry {
    Eigen::Vector3d x_d_cam, x_o_cam;
    Eigen::Vector3d x_d_hand, x_o_hand;
    Eigen::Vector3d x_d_world, x_o_world;
};

struct StepOutput {
    Eigen::VectorXd q_command;     // q + delta, inside the joint limits
    Eigen::VectorXd delta;         // the applied change [rad]
    Vector6d wrench_tip_world;     // W f_t (eq 11, 13)
    Vector6d wrench_palm_world;    // W f_p (eq 12, 13)
    TargetGeometry geometry;
    bool velocity_limited = false;
    bool joint_limited = false;
};

struct ImageErrors {
    double position_px = 0.0;      // |T(x_t) - (u, v)|
    double orientation_deg = 0.0;  // |image angle of x_p -> x_t minus theta|, NaN if they coincide
    Eigen::Vector2d tip_px = Eigen::Vector2d::Zero();
    Eigen::Vector2d palm_px = Eigen::Vector2d::Zero();
};

// eq 10: maps a force at x (in {H}) to the wrench [force; torque] at the hand origin.
Eigen::Matrix<double, 6, 3> force_jacobian_transpose(const Eigen::Vector3d& x);

// Figure 7: the desired tip x_d and orientation point x_o of a target.
TargetGeometry target_geometry(const StepInput& in);

// Image-space error of the predicted tool against a target (Figure 11).
ImageErrors errors(const Eigen::Matrix3d& K, const Eigen::Isometry3d& T_cam_hand,
                   const Eigen::Vector3d& tip_hand, const Eigen::Vector3d& palm_hand,
                   const ImageTarget& target);

// The Jacobian-transpose tool controller of §5 (eq 10-15).
class ToolController {
public:
    explicit ToolController(Config config);

    StepOutput step(const StepInput& in) const;
    ImageErrors errors(const StepInput& in) const;
    const Config& config() const { return config_; }

private:
    void check(const StepInput& in) const;

    Config config_;
};

}  // namespace tipflow::controller
