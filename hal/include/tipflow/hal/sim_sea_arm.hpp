#pragma once

#include "tipflow/hal/robot_model.hpp"
#include "tipflow/hal/sea_actuator.hpp"
#include "tipflow/hal/sea_hal.hpp"

#include <Eigen/Cholesky>

#include <vector>

namespace tipflow::hal {

struct SimSeaArmOptions {
    SeaHalOptions hal;       // hal.watchdog_timeout is replaced by watchdog_timeout below
    double watchdog_timeout = -1.0;  // s; < 0: the model's (robot yaml)
    int substeps = 10;       // mechanics substeps per control period (10 kHz at 1 kHz control)
    bool gravity = true;     // gravity acts on the links
};

// A simulated Domo arm behind the SeaHal interface: per joint a motor through a
// gearbox and a series spring (SeaActuator, its force loop run once per control
// period) driving the links, whose rigid-body dynamics M(q) qdd + C(q,qd) qd + g(q)
// = tau_spring - b qd come from the model's inertias via KDL. Semi-implicit Euler
// over `substeps`; M, C qd and g are evaluated once per control period and held
// over its substeps (they change little in 1 ms, the springs are what is stiff).
// Deterministic: the same calls give bit-identical states.
class SimSeaArm : public SeaHal {
public:
    explicit SimSeaArm(const RobotModel& model, SimSeaArmOptions options = {});

    // Puts the arm at rest at q with the springs carrying gravity; clears the controller.
    void reset(const Eigen::VectorXd& q);

    const RobotModel& model() const { return model_; }
    const std::vector<SeaActuator>& actuators() const { return actuators_; }

protected:
    Sensors read_sensors() const override;
    Eigen::VectorXd model_torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qddot) const override;
    void drive(const Eigen::VectorXd& torque_setpoint, double dt) override;

private:
    RobotModel model_;
    SimSeaArmOptions sim_;
    std::vector<SeaActuator> actuators_;
    Eigen::VectorXd q_, qdot_;
    Eigen::VectorXd damping_;  // link viscous friction per joint
};

}  // namespace tipflow::hal
