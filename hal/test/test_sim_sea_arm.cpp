#include "test_support.hpp"
#include "tipflow/hal/error.hpp"
#include "tipflow/hal/sim_sea_arm.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace tipflow::hal;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.001;

JointCommand hold(const Eigen::VectorXd& q) { return {q, Eigen::VectorXd()}; }

// Commands target every tick for `seconds`, returns the largest |q_j - target_j|
// seen from `after` seconds on.
double track(SimSeaArm& arm, const Eigen::VectorXd& target, int joint, double seconds, double after) {
    double worst = 0.0;
    const int ticks = static_cast<int>(std::lround(seconds / kDt));
    for (int t = 1; t <= ticks; ++t) {
        arm.command(hold(target));
        arm.step(kDt);
        if (t * kDt >= after - 1e-12) worst = std::max(worst, std::abs(arm.state().position[joint] - target[joint]));
    }
    return worst;
}

}  // namespace

TEST_CASE("an angle step of 15 degrees settles within 0.5 degrees in 1 s", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    for (int j = 0; j < m.dof(); ++j) {
        for (double sign : {1.0, -1.0}) {
            INFO("joint " << m.joint_names()[j] << " sign " << sign);
            SimSeaArm arm(m);
            Eigen::VectorXd target = m.home();
            target[j] += sign * 15.0 * kDeg;
            const double worst_after_1s = track(arm, target, j, 1.5, 1.0);
            CHECK(worst_after_1s < 0.5 * kDeg);
        }
    }
}

TEST_CASE("the arm holds still at home against gravity", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    double worst = 0.0;
    for (int t = 0; t < 2000; ++t) {
        arm.command(hold(m.home()));
        arm.step(kDt);
        worst = std::max(worst, (arm.state().position - m.home()).cwiseAbs().maxCoeff());
    }
    CHECK(worst < 0.05 * kDeg);
    // The springs carry the gravity load: k * deflection equals the model's g(q).
    const JointState s = arm.state();
    CHECK((s.torque - m.gravity_torques(s.position)).cwiseAbs().maxCoeff() < 0.05);
    CHECK(s.torque.cwiseAbs().maxCoeff() > 1.0);
}

TEST_CASE("without gravity compensation the arm sags, so the hold test can fail", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArmOptions o;
    o.hal.gravity_compensation = false;
    SimSeaArm arm(m, o);
    for (int t = 0; t < 20; ++t) {
        arm.command(hold(m.home()));
        arm.step(kDt);
    }
    CHECK((arm.state().position - m.home()).cwiseAbs().maxCoeff() > 0.05 * kDeg);
}
