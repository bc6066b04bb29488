#include "arm_model.hpp"
#include "tipflow/controller/controller.hpp"

#include <catch2/catch.hpp>

using namespace tipflow::controller;
using namespace tipflow::controller::testing;

namespace {

double spring_energy(const ArmModel& arm, const Scenario& s, const Eigen::VectorXd& q) {
    const StepInput in = input_at(arm, s, q);
    const TargetGeometry g = target_geometry(in);
    return (g.x_d_hand - in.tip_hand).squaredNorm() + (g.x_o_hand - in.palm_hand).squaredNorm();
}

}  // namespace

TEST_CASE("eq 14-15 apply the gains to the wrist and arm columns", "[controller]") {
    const ArmModel arm;
    std::mt19937 rng(3);
    const Scenario s = make_scenario(arm, rng);
    Eigen::VectorXd q = s.q_goal;
    q[1] += 0.05;
    q[4] -= 0.05;
    const StepInput in = input_at(arm, s, q);
    Config cfg;
    cfg.max_velocity = Eigen::VectorXd::Constant(1, 1e6);
    const StepOutput out = ToolController(cfg).step(in);
    const Vector6d arm_wrench = cfg.sigma_tarm * out.wrench_tip_world + cfg.sigma_parm * out.wrench_palm_world;
    const Vector6d wrist_wrench = cfg.sigma_twrist * out.wrench_tip_world + cfg.sigma_pwrist * out.wrench_palm_world;
    for (int j : {0, 1, 2, 3}) CHECK(out.delta[j] == Approx(in.J_world.col(j).dot(arm_wrench)));
    for (int j : {4, 5}) CHECK(out.delta[j] == Approx(in.J_world.col(j).dot(wrist_wrench)));
    CHECK((out.q_command - (q + out.delta)).norm() < 1e-15);
    // eq 13: the world wrench is the hand wrench rotated.
    const Eigen::Matrix3d R = in.T_world_hand.linear();
    const Eigen::Vector3d f_t = out.geometry.x_d_hand - in.tip_hand;
    CHECK((out.wrench_tip_world.head<3>() - R * f_t).norm() < 1e-12);
    CHECK((out.wrench_tip_world.tail<3>() - R * in.tip_hand.cross(f_t)).norm() < 1e-12);

    // A joint in neither list does not move.
    Config partial = cfg;
    partial.arm_joints = {0, 1, 2};
    CHECK(ToolController(partial).step(in).delta[3] == 0.0);
}

TEST_CASE("a small step lowers the energy of the virtual springs", "[controller]") {
    const ArmModel arm;
    std::mt19937 rng(4);
    for (int trial = 0; trial < 20; ++trial) {
        const Scenario s = make_scenario(arm, rng);
        Eigen::VectorXd q = s.q_goal + 0.05 * Eigen::VectorXd::Random(6);
        Config cfg;
        for (double* g : {&cfg.sigma_tarm, &cfg.sigma_parm, &cfg.sigma_twrist, &cfg.sigma_pwrist}) *g = 0.05;
        const StepOutput out = ToolController(cfg).step(input_at(arm, s, q));
        CHECK(spring_energy(arm, s, out.q_command) < spring_energy(arm, s, q));
    }
}

TEST_CASE("the step respects the velocity limit and the joint limits", "[controller]") {
    const ArmModel arm;
    std::mt19937 rng(5);
    const Scenario s = make_scenario(arm, rng);
    const Eigen::VectorXd q = s.q_goal + 0.3 * Eigen::VectorXd::Ones(6);
    const StepInput in = input_at(arm, s, q);

    Config unlimited;
    unlimited.max_velocity = Eigen::VectorXd::Constant(1, 1e6);
    const Eigen::VectorXd free_delta = ToolController(unlimited).step(in).delta;

    Config cfg;
    cfg.max_velocity = Eigen::VectorXd::Constant(6, 0.5);
    cfg.dt = 0.02;
    const StepOutput out = ToolController(cfg).step(in);
    CHECK(out.velocity_limited);
    CHECK(out.delta.cwiseAbs().maxCoeff() == Approx(0.01));
    CHECK(out.delta.normalized().dot(free_delta.normalized()) == Approx(1.0));

    cfg.q_min = q.array() - 1e-3;
    cfg.q_max = q.array() + 1e-3;
    const StepOutput clamped = ToolController(cfg).step(in);
    CHECK(clamped.joint_limited);
    CHECK((clamped.q_command.array() >= cfg.q_min.array()).all());
    CHECK((clamped.q_command.array() <= cfg.q_max.array()).all());
    CHECK((clamped.delta - (clamped.q_command - q)).norm() < 1e-15);
}

TEST_CASE("bad input is rejected with a message naming it", "[controller]") {
    const ArmModel arm;
    std::mt19937 rng(6);
    const Scenario s = make_scenario(arm, rng);
    const StepInput good = input_at(arm, s, s.q_goal);
    const ToolController ctl{Config{}};
    CHECK_NOTHROW(ctl.step(good));

    StepInput in = good;
    in.J_world = Jacobian::Zero(6, 5);
    CHECK_THROWS_WITH(ctl.step(in), Catch::Contains("J_world"));
    in = good;
    in.z_f = 0.0;
    CHECK_THROWS_WITH(ctl.step(in), Catch::Contains("z_f"));
    in = good;
    in.tip_hand = in.palm_hand;
    CHECK_THROWS_WITH(ctl.step(in), Catch::Contains("tool length"));
    in = good;
    in.T_world_cam.linear() *= 1.5;
    CHECK_THROWS_WITH(ctl.step(in), Catch::Contains("T_world_cam"));

    Config cfg;
    cfg.wrist_joints = {3, 4};
    CHECK_THROWS_WITH(ToolController(cfg), Catch::Contains("both"));
    cfg = Config{};
    cfg.wrist_joints = {4, 7};
    CHECK_THROWS_WITH(ToolController(cfg).step(good), Catch::Contains("wrist joint 7"));
    cfg = Config{};
    cfg.q_min = Eigen::VectorXd::Zero(6);
    cfg.q_max = Eigen::VectorXd::Zero(5);
    CHECK_THROWS_AS(ToolController(cfg), ControllerError);
    cfg.q_max = Eigen::VectorXd::Zero(6);
    cfg.q_min = Eigen::VectorXd::Zero(3);
    cfg.q_max = Eigen::VectorXd::Zero(3);
    CHECK_THROWS_WITH(ToolController(cfg).step(good), Catch::Contains("joint limits"));
    cfg = Config{};
    cfg.sigma_parm = -1.0;
    CHECK_THROWS_WITH(ToolController(cfg), Catch::Contains("sigma"));
}
