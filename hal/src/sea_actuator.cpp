#include "tipflow/hal/sea_actuator.hpp"

#include <algorithm>

namespace tipflow::hal {

SeaActuator::SeaActuator(const SeaJointParams& params) : params_(params), inertia_(params.reflected_inertia()) {}

void SeaActuator::reset(double q, double tau) {
    theta_m_ = q + tau / params_.stiffness;
    theta_m_dot_ = 0.0;
    motor_torque_ = tau;
    integral_ = 0.0;
}

double SeaActuator::update_force_loop(double tau_desired, double q, double qdot, double dt) {
    const double tau_s = spring_torque(q);
    const double tau_s_dot = params_.stiffness * (theta_m_dot_ - qdot);
    const double error = tau_desired - tau_s;
    // Anti-windup: the integral may supply at most a quarter of the motor's torque.
    const double i_max = params_.force.ki > 0.0 ? 0.25 * params_.motor_torque_limit / params_.force.ki : 0.0;
    integral_ = std::clamp(integral_ + error * dt, -i_max, i_max);
    // Feed-forward of tau_d makes the locked-output steady state exact; the derivative
    // acts on the measured spring torque so a setpoint step does not kick the motor.
    const double u = tau_desired + params_.force.kp * error + params_.force.ki * integral_ - params_.force.kd * tau_s_dot;
    motor_torque_ = std::clamp(u, -params_.motor_torque_limit, params_.motor_torque_limit);
    return motor_torque_;
}

double SeaActuator::motor_acceleration(double q) const {
    return (motor_torque_ - spring_torque(q) - params_.motor_damping * theta_m_dot_) / inertia_;
}

}  // namespace tipflow::hal
