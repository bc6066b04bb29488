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

namespace {

// A mix of garbage: huge values, NaN, inf, random angles in and out of range, random torques.
JointCommand garbage_command(const RobotModel& m, std::mt19937& rng) {
    std::uniform_int_distribution<int> kind(0, 5);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    JointCommand c{Eigen::VectorXd(m.dof()), Eigen::VectorXd()};
    const bool with_torque = kind(rng) % 2 == 0;
    if (with_torque) c.torque.resize(m.dof());
    for (int i = 0; i < m.dof(); ++i) {
        const JointLimits& l = m.joint_limits()[i];
        switch (kind(rng)) {
            case 0: c.position[i] = 1e6 * unit(rng); break;
            case 1: c.position[i] = unit(rng) > 0.97 ? nan : l.upper + 1.0; break;
            case 2: c.position[i] = unit(rng) > 0.97 ? -inf : l.lower - 1.0; break;
            default: c.position[i] = l.lower + (l.upper - l.lower) * (0.5 + 0.7 * unit(rng)); break;
        }
        if (with_torque) c.torque[i] = unit(rng) > 0.95 ? inf : 3.0 * l.effort * unit(rng);
    }
    return c;
}

}  // namespace

TEST_CASE("garbage commands never drive a joint past its angle or velocity limits", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    const unsigned seed = GENERATE(2024u, 7u, 99u);
    INFO("seed " << seed);
    SimSeaArm arm(m);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> hold_ticks(1, 400);
    int rejected = 0;
    double worst_speed_ratio = 0.0, worst_outside = -1.0;
    for (int burst = 0; burst < 60; ++burst) {
        const JointCommand c = garbage_command(m, rng);
        rejected += arm.command(c).status == CommandStatus::rejected;
        for (int t = hold_ticks(rng); t > 0; --t) {
            arm.step(kDt);
            const JointState s = arm.state();
            for (int i = 0; i < m.dof(); ++i) {
                const JointLimits& l = m.joint_limits()[i];
                worst_outside = std::max({worst_outside, s.position[i] - l.upper, l.lower - s.position[i]});
                worst_speed_ratio = std::max(worst_speed_ratio, std::abs(s.velocity[i]) / l.velocity);
            }
            REQUIRE(s.position.allFinite());
        }
    }
    INFO("worst overshoot past a limit " << worst_outside << " rad, worst speed " << worst_speed_ratio
                                         << " x limit, rejected " << rejected);
    CHECK(worst_outside < 0.0);
    CHECK(worst_speed_ratio < 1.10);  // documented tolerance: 10% over the velocity limit
    CHECK(rejected > 0);
    CHECK(arm.state().commands_rejected == static_cast<std::uint64_t>(rejected));
}

TEST_CASE("the watchdog trips after its timeout and a fresh command clears it", "[sim_sea_arm][watchdog]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    Eigen::VectorXd target = m.home();
    target[3] += 10.0 * kDeg;
    REQUIRE(arm.command(hold(target)).status == CommandStatus::accepted);
    const int timeout_ticks = static_cast<int>(std::lround(m.watchdog_timeout() / kDt));
    for (int t = 1; t < timeout_ticks; ++t) {
        arm.step(kDt);
        REQUIRE_FALSE(arm.state().watchdog_tripped);
    }
    arm.step(kDt);
    CHECK(arm.state().watchdog_tripped);
    CHECK(arm.state().watchdog_trips == 1);
    // Holding: the setpoint froze where the joint was, and it stays there.
    const Eigen::VectorXd held = arm.state().position_setpoint;
    for (int t = 0; t < 500; ++t) arm.step(kDt);
    const JointState s = arm.state();
    CHECK(s.watchdog_tripped);
    CHECK(s.watchdog_trips == 1);
    CHECK((s.position_setpoint - held).norm() == 0.0);
    CHECK((s.position - held).cwiseAbs().maxCoeff() < 0.5 * kDeg);
    CHECK(std::abs(s.position[3] - target[3]) > 1.0 * kDeg);  // it did not go on to the old target
    arm.command(hold(target));
    CHECK_FALSE(arm.state().watchdog_tripped);
    CHECK(track(arm, target, 3, 1.0, 1.0) < 0.5 * kDeg);
    CHECK(arm.state().watchdog_trips == 1);
}

TEST_CASE("the watchdog also runs with odd caller periods", "[sim_sea_arm][watchdog]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    arm.command(hold(m.home()));
    double t = 0.0;
    while (!arm.watchdog_tripped()) {
        arm.step(0.0037);
        t += 0.0037;
        REQUIRE(t < 1.0);
    }
    // It tripped during the call that crossed the timeout, not a call later.
    CHECK(arm.time() >= m.watchdog_timeout() - 1e-9);
    CHECK(arm.time() < m.watchdog_timeout() + 0.0037);
    CHECK(t < m.watchdog_timeout() + 0.0037 + 0.001);
}

TEST_CASE("commands with NaN or inf are rejected and do not feed the watchdog", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    Eigen::VectorXd bad = m.home();
    bad[4] = std::numeric_limits<double>::quiet_NaN();
    const CommandResult r = arm.command(hold(bad));
    CHECK(r.status == CommandStatus::rejected);
    CHECK_THAT(r.reason, Catch::Matchers::Contains("r_wrist_pitch"));
    JointCommand inf_torque{m.home(), Eigen::VectorXd::Zero(m.dof())};
    inf_torque.torque[0] = std::numeric_limits<double>::infinity();
    CHECK(arm.command(inf_torque).status == CommandStatus::rejected);
    CHECK(arm.state().commands_rejected == 2);
    for (int t = 0; t < 60; ++t) {
        arm.step(kDt);
        if (t % 10 == 0) arm.command(hold(bad));
    }
    CHECK(arm.state().watchdog_tripped);
    CHECK(arm.state().position.allFinite());
}

TEST_CASE("commands past the limits are clamped inside them", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    Eigen::VectorXd far = m.home();
    far[3] = 100.0;
    const CommandResult r = arm.command(hold(far));
    CHECK(r.status == CommandStatus::clamped);
    track(arm, far, 3, 3.0, 0.0);
    const double upper = m.joint_limits()[3].upper, margin = arm.options().limit_margin;
    CHECK(arm.state().position[3] == Approx(upper - margin).margin(0.5 * kDeg));
    CHECK(arm.state().commands_clamped > 0);
}

TEST_CASE("wrong command sizes and bad steps throw HalError", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    CHECK_THROWS_AS(arm.command(hold(Eigen::VectorXd::Zero(5))), HalError);
    CHECK_THROWS_AS(arm.command({m.home(), Eigen::VectorXd::Zero(3)}), HalError);
    CHECK_THROWS_AS(arm.step(-0.001), HalError);
    CHECK_THROWS_AS(arm.step(std::numeric_limits<double>::quiet_NaN()), HalError);
    CHECK_THROWS_AS(arm.reset(Eigen::VectorXd::Zero(2)), HalError);
    SimSeaArmOptions o;
    o.substeps = 0;
    CHECK_THROWS_AS(SimSeaArm(m, o), HalError);
}

TEST_CASE("the same commands give bit-identical states", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArm a(m), b(m);
    std::mt19937 rng_a(5), rng_b(5);
    for (int t = 0; t < 1500; ++t) {
        if (t % 37 == 0) {
            a.command(garbage_command(m, rng_a));
            b.command(garbage_command(m, rng_b));
        }
        a.step(kDt);
        b.step(kDt);
    }
    const JointState sa = a.state(), sb = b.state();
    CHECK(sa.position == sb.position);
    CHECK(sa.velocity == sb.velocity);
    CHECK(sa.torque == sb.torque);
    CHECK(sa.torque_setpoint == sb.torque_setpoint);
    CHECK(sa.position != m.home());
}

TEST_CASE("the reported torque is the spring's stiffness times its deflection", "[sim_sea_arm]") {
    const RobotModel& m = test::domo();
    SimSeaArm arm(m);
    Eigen::VectorXd target = m.home();
    target[0] -= 0.2;
    track(arm, target, 0, 0.1, 0.0);
    const JointState s = arm.state();
    for (int i = 0; i < m.dof(); ++i) CHECK(s.torque[i] == Approx(m.sea()[i].stiffness * s.deflection[i]));
}
