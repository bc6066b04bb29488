#include "tipflow/hal/sim_sea_arm.hpp"

#include "tipflow/hal/error.hpp"

namespace tipflow::hal {
namespace {

std::vector<PidGains> position_gains(const RobotModel& model) {
    std::vector<PidGains> g;
    for (const auto& s : model.sea()) g.push_back(s.position);
    return g;
}

SeaHalOptions with_model_watchdog(SeaHalOptions o, const RobotModel& model, double override_timeout) {
    o.watchdog_timeout = override_timeout < 0.0 ? model.watchdog_timeout() : override_timeout;
    return o;
}

}  // namespace

SimSeaArm::SimSeaArm(const RobotModel& model, SimSeaArmOptions options)
    : SeaHal(model.joint_names(), model.joint_limits(), position_gains(model),
             with_model_watchdog(options.hal, model, options.watchdog_timeout)),
      model_(model),
      sim_(options) {
    if (sim_.substeps < 1) throw HalError("SimSeaArm: substeps must be >= 1");
    damping_.resize(model_.dof());
    for (int i = 0; i < model_.dof(); ++i) {
        actuators_.emplace_back(model_.sea()[i]);
        damping_[i] = model_.sea()[i].link_damping;
    }
    reset(model_.home());
}

void SimSeaArm::reset(const Eigen::VectorXd& q) {
    if (q.size() != model_.dof() || !q.allFinite())
        throw HalError("SimSeaArm::reset: need " + std::to_string(model_.dof()) + " finite joint angles");
    q_ = q;
    qdot_ = Eigen::VectorXd::Zero(q.size());
    const Eigen::VectorXd g = sim_.gravity ? model_.gravity_torques(q_) : Eigen::VectorXd::Zero(q.size());
    for (int i = 0; i < model_.dof(); ++i) actuators_[i].reset(q_[i], g[i]);
    reset_controller();
}

SeaHal::Sensors SimSeaArm::read_sensors() const {
    Sensors s;
    s.position = q_;
    s.velocity = qdot_;
    s.deflection.resize(q_.size());
    s.torque.resize(q_.size());
    for (int i = 0; i < model_.dof(); ++i) {
        s.deflection[i] = actuators_[i].deflection(q_[i]);
        s.torque[i] = actuators_[i].spring_torque(q_[i]);
    }
    return s;
}

Eigen::VectorXd SimSeaArm::model_torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qddot) const {
    Eigen::VectorXd tau = model_.gravity_torques(q);
    if (!qddot.isZero(0.0)) tau += model_.mass_matrix(q) * qddot;
    return tau;
}

void SimSeaArm::drive(const Eigen::VectorXd& torque_setpoint, double dt) {
    const int n = model_.dof();
    for (int i = 0; i < n; ++i) actuators_[i].update_force_loop(torque_setpoint[i], q_[i], qdot_[i], dt);
    // Link dynamics terms held over the control period.
    const Eigen::LDLT<Eigen::MatrixXd> M(model_.mass_matrix(q_));
    const Eigen::VectorXd bias = model_.coriolis_torques(q_, qdot_) +
                                 (sim_.gravity ? model_.gravity_torques(q_) : Eigen::VectorXd::Zero(n));
    const double h = dt / sim_.substeps;
    Eigen::VectorXd tau(n), motor_accel(n);
    for (int k = 0; k < sim_.substeps; ++k) {
        for (int i = 0; i < n; ++i) {
            tau[i] = actuators_[i].spring_torque(q_[i]) - damping_[i] * qdot_[i];
            motor_accel[i] = actuators_[i].motor_acceleration(q_[i]);
        }
        const Eigen::VectorXd qddot = M.solve(tau - bias);
        qdot_ += h * qddot;
        q_ += h * qdot_;
        for (int i = 0; i < n; ++i) actuators_[i].integrate(motor_accel[i], h);
    }
}

}  // namespace tipflow::hal
