#include "tipflow/hal/sea_hal.hpp"

#include "tipflow/hal/error.hpp"

#include <algorithm>
#include <cmath>

namespace tipflow::hal {
namespace {

// First non-finite entry of v, or -1.
Eigen::Index first_non_finite(const Eigen::VectorXd& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i])) return i;
    return -1;
}

void check_positive(double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw HalError(std::string("SeaHal: option ") + name + " must be > 0");
}

}  // namespace

SeaHal::SeaHal(std::vector<std::string> names, std::vector<JointLimits> limits, std::vector<PidGains> position_gains,
               SeaHalOptions options)
    : names_(std::move(names)), limits_(std::move(limits)), gains_(std::move(position_gains)), options_(options) {
    if (names_.empty() || limits_.size() != names_.size() || gains_.size() != names_.size())
        throw HalError("SeaHal: need the same non-zero number of joint names, limits and gains");
    check_positive(options_.watchdog_timeout, "watchdog_timeout");
    check_positive(options_.control_period, "control_period");
    check_positive(options_.setpoint_speed, "setpoint_speed");
    check_positive(options_.setpoint_acceleration, "setpoint_acceleration");
    check_positive(options_.feedforward_ramp, "feedforward_ramp");
    if (!(options_.feedforward_limit >= 0.0 && options_.feedforward_limit <= 1.0))
        throw HalError("SeaHal: option feedforward_limit must be in [0, 1]");
    check_positive(options_.guard_speed, "guard_speed");
    if (!(options_.limit_margin >= 0.0) || !(options_.hold_gain_scale >= 0.0) || !(options_.guard_damping >= 0.0))
        throw HalError("SeaHal: options limit_margin, hold_gain_scale and guard_damping must be >= 0");
    for (std::size_t i = 0; i < limits_.size(); ++i)
        if (limits_[i].upper - limits_[i].lower <= 2.0 * options_.limit_margin)
            throw HalError("SeaHal: joint '" + names_[i] + "' has a range no wider than twice limit_margin");
    const Eigen::Index n = dof();
    target_ = setpoint_ = setpoint_velocity_ = setpoint_acceleration_ = integral_ = torque_ff_ = torque_setpoint_ = Eigen::VectorXd::Zero(n);
}

void SeaHal::reset_controller() {
    const Sensors s = read_sensors();
    for (int i = 0; i < dof(); ++i)
        setpoint_[i] = std::clamp(s.position[i], limits_[i].lower + options_.limit_margin,
                                  limits_[i].upper - options_.limit_margin);
    target_ = setpoint_;
    setpoint_velocity_.setZero();
    integral_.setZero();
    torque_ff_.setZero();
    setpoint_acceleration_.setZero();
    torque_setpoint_ = options_.gravity_compensation ? model_torques(s.position, setpoint_acceleration_)
                                                     : Eigen::VectorXd::Zero(dof());
    since_command_ = 0.0;
    tripped_ = false;
}

CommandResult SeaHal::command(const JointCommand& cmd) {
    if (cmd.position.size() != dof())
        throw HalError("SeaHal::command: position has " + std::to_string(cmd.position.size()) + " entries, expected " +
                       std::to_string(dof()));
    if (cmd.torque.size() != 0 && cmd.torque.size() != dof())
        throw HalError("SeaHal::command: torque has " + std::to_string(cmd.torque.size()) + " entries, expected 0 or " +
                       std::to_string(dof()));
    for (const auto* v : {&cmd.position, &cmd.torque}) {
        const Eigen::Index bad = first_non_finite(*v);
        if (bad >= 0) {
            ++rejected_;
            return {CommandStatus::rejected, std::string(v == &cmd.position ? "position" : "torque") + " of joint '" +
                                                 names_[bad] + "' is not finite"};
        }
    }
    bool clamped = false;
    for (int i = 0; i < dof(); ++i) {
        const double lo = limits_[i].lower + options_.limit_margin, hi = limits_[i].upper - options_.limit_margin;
        target_[i] = std::clamp(cmd.position[i], lo, hi);
        const double ff_max = options_.feedforward_limit * limits_[i].effort;
        torque_ff_[i] = cmd.torque.size() ? std::clamp(cmd.torque[i], -ff_max, ff_max) : 0.0;
        clamped = clamped || target_[i] != cmd.position[i] || (cmd.torque.size() && torque_ff_[i] != cmd.torque[i]);
    }
    if (tripped_) integral_.setZero();
    tripped_ = false;
    since_command_ = 0.0;
    if (!clamped) return {};
    ++clamped_;
    return {CommandStatus::clamped, "command limited to the joint limits"};
}

void SeaHal::step(double dt) {
    if (!(dt >= 0.0) || !std::isfinite(dt)) throw HalError("SeaHal::step: dt must be finite and >= 0");
    pending_ += dt;
    // A tick is run when the pending time reaches the period up to rounding of the caller's sums.
    while (pending_ >= options_.control_period * (1.0 - 1e-9)) {
        control_tick();
        pending_ -= options_.control_period;
    }
}

void SeaHal::trip_watchdog(const Eigen::VectorXd& q) {
    tripped_ = true;
    ++trips_;
    for (int i = 0; i < dof(); ++i)
        target_[i] = std::clamp(q[i], limits_[i].lower + options_.limit_margin, limits_[i].upper - options_.limit_margin);
    setpoint_ = target_;
    setpoint_velocity_.setZero();
    setpoint_acceleration_.setZero();
    torque_ff_.setZero();
    integral_.setZero();
}

void SeaHal::advance_setpoint(const Eigen::VectorXd& target, double dt) {
    // A trapezoidal profile: speed and acceleration bounded, braking in time to stop
    // at the target, so a step command neither overspeeds the joint nor overshoots.
    for (int i = 0; i < dof(); ++i) {
        const double v_max = options_.setpoint_speed * limits_[i].velocity;
        const double a_max = options_.setpoint_acceleration * limits_[i].velocity;
        const double e = target[i] - setpoint_[i];
        const double v = setpoint_velocity_[i];
        if (std::abs(e) <= 2.0 * a_max * dt * dt && std::abs(v) <= 2.0 * a_max * dt) {
            setpoint_[i] = target[i];
            setpoint_velocity_[i] = 0.0;
            setpoint_acceleration_[i] = 0.0;
            continue;
        }
        const double v_brake = std::copysign(std::min(v_max, std::sqrt(2.0 * a_max * std::abs(e))), e);
        const double v_next = v + std::clamp(v_brake - v, -a_max * dt, a_max * dt);
        const double step = v_next * dt;
        if (step * e > 0.0 && std::abs(step) >= std::abs(e)) {
            setpoint_[i] = target[i];
            setpoint_velocity_[i] = e / dt;
        } else {
            setpoint_[i] += step;
            setpoint_velocity_[i] = v_next;
        }
        setpoint_acceleration_[i] = (setpoint_velocity_[i] - v) / dt;
    }
}

// Feed-forward fades out toward the angle limit it pushes at, so no commanded
// torque can force a joint past its limits.
double SeaHal::guarded_feedforward(int i, double q) const {
    const double ff = torque_ff_[i];
    const double room = ff > 0.0 ? limits_[i].upper - options_.limit_margin - q : q - limits_[i].lower - options_.limit_margin;
    return ff * std::clamp(room / options_.feedforward_ramp, 0.0, 1.0);
}

// Above guard_speed times the velocity limit, a drive torque that would speed the
// joint up further is withheld and the excess speed is damped.
double SeaHal::velocity_guard(int i, double qdot, double drive) const {
    const double excess = std::abs(qdot) - options_.guard_speed * limits_[i].velocity;
    if (excess <= 0.0) return drive;
    const double braking = -std::copysign(options_.guard_damping * gains_[i].kd * excess, qdot);
    return (drive * qdot > 0.0 ? 0.0 : drive) + braking;
}

void SeaHal::control_tick() {
    const double dt = options_.control_period;
    const Sensors s = read_sensors();
    since_command_ += dt;
    if (!tripped_ && since_command_ >= options_.watchdog_timeout * (1.0 - 1e-9)) trip_watchdog(s.position);
    advance_setpoint(target_, dt);
    // While the watchdog holds: softer gains, no integral, no feed-forward (compliant hold).
    const double scale = tripped_ ? options_.hold_gain_scale : 1.0;
    const Eigen::VectorXd g = options_.gravity_compensation ? model_torques(s.position, setpoint_acceleration_)
                                                            : Eigen::VectorXd::Zero(dof());
    for (int i = 0; i < dof(); ++i) {
        const PidGains& k = gains_[i];
        const double error = setpoint_[i] - s.position[i];
        if (!tripped_ && k.ki > 0.0) {
            // Anti-windup: the integral may supply at most a quarter of the effort limit.
            const double i_max = 0.25 * limits_[i].effort / k.ki;
            integral_[i] = std::clamp(integral_[i] + error * dt, -i_max, i_max);
        }
        const double pid = k.kp * error + k.ki * integral_[i] + k.kd * (setpoint_velocity_[i] - s.velocity[i]);
        const double push = guarded_feedforward(i, s.position[i]) + scale * pid;
        const double tau = g[i] + velocity_guard(i, s.velocity[i], push);
        torque_setpoint_[i] = std::clamp(tau, -limits_[i].effort, limits_[i].effort);
    }
    drive(torque_setpoint_, dt);
    time_ += dt;
}

JointState SeaHal::state() const {
    const Sensors s = read_sensors();
    JointState out;
    out.time = time_;
    out.position = s.position;
    out.velocity = s.velocity;
    out.deflection = s.deflection;
    out.torque = s.torque;
    out.position_setpoint = setpoint_;
    out.torque_setpoint = torque_setpoint_;
    out.watchdog_tripped = tripped_;
    out.watchdog_trips = trips_;
    out.commands_rejected = rejected_;
    out.commands_clamped = clamped_;
    return out;
}

}  // namespace tipflow::hal
