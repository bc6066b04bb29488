#include "test_support.hpp"
#include "tipflow/hal/sea_actuator.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace tipflow::hal;

namespace {

// The standard SEA bench test: output locked (q = 0), a torque step at the force loop.
struct StepResponse {
    double peak = 0.0;
    double final = 0.0;
};

StepResponse locked_output_step(const SeaJointParams& p, double tau_step, int substeps = 10) {
    SeaActuator a(p);
    a.reset(0.0, 0.0);
    const double dt = 0.001, h = dt / substeps;
    StepResponse r;
    for (int tick = 0; tick < 1000; ++tick) {
        a.update_force_loop(tau_step, 0.0, 0.0, dt);
        for (int k = 0; k < substeps; ++k) {
            a.integrate(a.motor_acceleration(0.0), h);
            r.peak = std::max(r.peak, a.spring_torque(0.0));
        }
    }
    r.final = a.spring_torque(0.0);
    return r;
}

}  // namespace

TEST_CASE("a torque step on a locked SEA overshoots under 10% and settles", "[sea_actuator]") {
    const RobotModel& m = test::domo();
    for (int i = 0; i < m.dof(); ++i) {
        INFO("joint " << m.joint_names()[i]);
        const double step = 0.5 * m.joint_limits()[i].effort;
        const StepResponse r = locked_output_step(m.sea()[i], step);
        CHECK(r.peak < 1.10 * step);
        CHECK(r.final == Approx(step).epsilon(0.01));
    }
}

TEST_CASE("the spring torque is stiffness times deflection", "[sea_actuator]") {
    SeaJointParams p;
    p.stiffness = 250.0;
    SeaActuator a(p);
    a.reset(0.3, 5.0);
    CHECK(a.deflection(0.3) == Approx(5.0 / 250.0));
    CHECK(a.spring_torque(0.3) == Approx(5.0));
    CHECK(a.spring_torque(0.31) == Approx(5.0 - 250.0 * 0.01));
}

TEST_CASE("the motor torque saturates at the motor's limit", "[sea_actuator]") {
    SeaJointParams p;
    p.motor_torque_limit = 10.0;
    p.force = {40.0, 0.0, 0.0};
    SeaActuator a(p);
    a.reset(0.0, 0.0);
    CHECK(a.update_force_loop(1000.0, 0.0, 0.0, 0.001) == Approx(10.0));
    CHECK(a.update_force_loop(-1000.0, 0.0, 0.0, 0.001) == Approx(-10.0));
}
