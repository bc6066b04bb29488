#pragma once

#include "tipflow/hal/robot_config.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace tipflow::hal {

// Joint vectors are in the HAL's joint order (joint_names()).
struct JointCommand {
    Eigen::VectorXd position;  // rad, one per joint
    Eigen::VectorXd torque;    // feed-forward N m; empty: none
};

struct JointState {
    double time = 0.0;                 // s, the caller's clock as summed by step()
    Eigen::VectorXd position;          // rad
    Eigen::VectorXd velocity;          // rad/s
    Eigen::VectorXd deflection;        // spring deflection, rad
    Eigen::VectorXd torque;            // N m implied by the deflection (k * deflection)
    Eigen::VectorXd position_setpoint; // rad, the rate-limited setpoint of the outer loop
    Eigen::VectorXd torque_setpoint;   // N m, what the outer loop asked the force loop for
    bool watchdog_tripped = false;
    std::uint64_t watchdog_trips = 0;     // times the watchdog has tripped
    std::uint64_t commands_rejected = 0;  // commands with NaN/inf, dropped
    std::uint64_t commands_clamped = 0;   // commands limited to the joint limits
};

enum class CommandStatus { accepted, clamped, rejected };

struct CommandResult {
    CommandStatus status = CommandStatus::accepted;
    std::string reason;  // empty when accepted
};

struct SeaHalOptions {
    double watchdog_timeout = 0.050;  // s without a command before holding compliantly
    double control_period = 0.001;    // s, the outer loop's period (1 kHz)
    double limit_margin = 0.03;       // rad kept between a setpoint and an angle limit
    double setpoint_speed = 0.7;      // fraction of the velocity limit the setpoint may move at
    double setpoint_acceleration = 4.0; // setpoint acceleration bound, in velocity limits per second (1/s)
    double hold_gain_scale = 0.25;    // outer-loop gain factor while the watchdog holds
    double feedforward_limit = 0.1;   // feed-forward torque bound, fraction of the effort limit
    double feedforward_ramp = 0.2;    // rad over which feed-forward fades out toward a limit
    double guard_speed = 0.9;         // fraction of the velocity limit above which the guard acts
    double guard_damping = 4.0;       // guard damping, in units of the joint's position kd
    bool gravity_compensation = true; // add the model's g(q) + M(q) qddot_sp to the torque setpoint
};

// The Series Elastic Actuator hardware abstraction (paper §5): per joint an inner
// PID on spring deflection (the backend's force loop) under an outer PID on joint
// angle (here) that commands the desired torque. No threads: the caller's clock
// drives step(), so runs are deterministic. Whatever is commanded, setpoints stay
// inside the angle limits (minus limit_margin), move at most setpoint_speed times
// the velocity limit, and torque setpoints stay inside the effort limits.
class SeaHal {
public:
    SeaHal(std::vector<std::string> names, std::vector<JointLimits> limits, std::vector<PidGains> position_gains,
           SeaHalOptions options);
    virtual ~SeaHal() = default;

    int dof() const { return static_cast<int>(names_.size()); }
    const std::vector<std::string>& joint_names() const { return names_; }
    const std::vector<JointLimits>& joint_limits() const { return limits_; }
    const SeaHalOptions& options() const { return options_; }

    // Wrong vector sizes throw HalError. Any NaN/inf entry rejects the whole command
    // (the previous one stays in force, the watchdog is not fed); finite entries past
    // a limit are clamped to it. An accepted or clamped command feeds the watchdog.
    CommandResult command(const JointCommand& cmd);

    // Advances by dt seconds of the caller's clock, running the outer loop once per
    // control_period (a remainder carries over to the next call).
    void step(double dt);

    JointState state() const;
    double time() const { return time_; }
    bool watchdog_tripped() const { return tripped_; }

protected:
    struct Sensors {
        Eigen::VectorXd position, velocity, deflection, torque;
    };
    virtual Sensors read_sensors() const = 0;
    // The model's feed-forward torque for holding q while accelerating at qddot:
    // g(q) + M(q) qddot (only g(q) when qddot is zero).
    virtual Eigen::VectorXd model_torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qddot) const = 0;
    // Hands the torque setpoints to the force loops and advances the plant by dt.
    virtual void drive(const Eigen::VectorXd& torque_setpoint, double dt) = 0;
    // Backends call this after moving the joints (reset): setpoints := angles.
    void reset_controller();

private:
    void control_tick();
    void trip_watchdog(const Eigen::VectorXd& q);
    void advance_setpoint(const Eigen::VectorXd& target, double dt);
    double guarded_feedforward(int i, double q) const;
    double velocity_guard(int i, double qdot, double drive) const;

    std::vector<std::string> names_;
    std::vector<JointLimits> limits_;
    std::vector<PidGains> gains_;
    SeaHalOptions options_;

    Eigen::VectorXd target_;          // last valid commanded angles (clamped)
    Eigen::VectorXd torque_ff_;       // last valid feed-forward torque (clamped)
    Eigen::VectorXd setpoint_;        // rate-limited setpoint
    Eigen::VectorXd setpoint_velocity_;
    Eigen::VectorXd setpoint_acceleration_;
    Eigen::VectorXd integral_;        // of the angle error, rad s
    Eigen::VectorXd torque_setpoint_;
    double time_ = 0.0;
    double pending_ = 0.0;            // caller time not yet run as control ticks
    double since_command_ = 0.0;
    bool tripped_ = false;
    std::uint64_t trips_ = 0;
    std::uint64_t rejected_ = 0;
    std::uint64_t clamped_ = 0;
};

}  // namespace tipflow::hal
