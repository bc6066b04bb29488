#pragma once

#include "tipflow/controller/controller.hpp"

#include <random>

// A self-contained 6-DOF arm for the tests: three shoulder joints (z, y, x),
// an elbow (y), a two-joint wrist (pitch y, roll x), the hand 0.06 m past the
// wrist centre with x_H along the forearm and tools along +z_H.
namespace tipflow::controller::testing {

struct ArmModel {
    double upper_arm = 0.30;
    double forearm = 0.25;
    double wrist_to_palm = 0.06;

    Eigen::Isometry3d fk(const Eigen::VectorXd& q) const;
    Jacobian jacobian_world(const Eigen::VectorXd& q) const;  // analytic, hand origin
};

// A reachable task: the goal configuration, the camera (looking across the
// tool at depth z_f, so the tool lies in the z = z_f plane at the goal) and
// the target that the goal configuration achieves exactly.
struct Scenario {
    Eigen::VectorXd q_goal;
    Eigen::Isometry3d T_world_cam;
    Eigen::Matrix3d K;
    Eigen::Vector3d tip_hand;
    ImageTarget target;
    double z_f;
};

Scenario make_scenario(const ArmModel& arm, std::mt19937& rng);

// The controller's input at configuration q for a scenario.
StepInput input_at(const ArmModel& arm, const Scenario& s, const Eigen::VectorXd& q);

}  // namespace tipflow::controller::testing
