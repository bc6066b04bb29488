#pragma once

#include "tipflow/hal/robot_config.hpp"

namespace tipflow::hal {

// One Series Elastic Actuator's drive side: the motor (its angle referred to the
// joint, i.e. shaft angle / gear ratio, with the rotor inertia reflected through the
// gearbox) pushing the link through the series spring, and the inner force loop,
// paper §5: "a simple PID control loop around the deflection of a spring".
// The link side is integrated by whoever owns the link dynamics (SimSeaArm).
class SeaActuator {
public:
    explicit SeaActuator(const SeaJointParams& params);

    // Puts the motor at rest where the spring carries tau at link angle q.
    void reset(double q, double tau = 0.0);

    double deflection(double q) const { return theta_m_ - q; }
    double spring_torque(double q) const { return params_.stiffness * (theta_m_ - q); }

    // Inner PID, once per control period dt; the motor torque it returns (joint side,
    // saturated at motor_torque_limit) is held until the next call.
    double update_force_loop(double tau_desired, double q, double qdot, double dt);

    // Motor acceleration for the current motor torque and spring state.
    double motor_acceleration(double q) const;
    // Semi-implicit Euler substep of the motor side with a given acceleration.
    void integrate(double motor_accel, double h) {
        theta_m_dot_ += h * motor_accel;
        theta_m_ += h * theta_m_dot_;
    }

    double motor_angle() const { return theta_m_; }
    double motor_velocity() const { return theta_m_dot_; }
    double motor_torque() const { return motor_torque_; }
    const SeaJointParams& params() const { return params_; }

private:
    SeaJointParams params_;
    double inertia_;  // reflected, kg m^2
    double theta_m_ = 0.0;
    double theta_m_dot_ = 0.0;
    double motor_torque_ = 0.0;
    double integral_ = 0.0;  // of the torque error, N m s
};

}  // namespace tipflow::hal
