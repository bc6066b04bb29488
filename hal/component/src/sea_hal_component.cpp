// sea_hal: the SEA hardware abstraction (paper §5) as a timer-driven source of
// joint states and hand poses, commanded by joint angles.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/hal/error.hpp"
#include "tipflow/hal/robot_model.hpp"
#include "tipflow/hal/sim_sea_arm.hpp"

namespace tipflow::hal {
namespace {

std::string robots_file(const char* name) { return std::string(TIPFLOW_HAL_ROBOTS_DIR) + "/" + name; }

std::vector<double> to_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

class SeaHalComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Series Elastic Actuator arm (paper §5): steps the simulated arm on its timer, "
          "publishes joint states and the hand pose T_cam_hand from the robot model.");
    s.input<msg::JointCommand>("command", "joint angle targets (and optional feed-forward torques)").optional();
    s.output<msg::JointState>("state", "measured joints and the watchdog flag, every publish_every ticks");
    s.output<msg::HandPose>("hand_pose", "T_cam_hand at the measured angles, stamped with the graph clock");
    s.param("backend", "sim", "hardware behind the HAL: only the simulated arm ('sim') exists today").one_of({"sim"});
    s.param("rate_hz", 1000.0, "control tick rate [Hz]; each tick steps the arm by 1/rate_hz").range(1.0, 100000.0);
    s.param("publish_every", 10, "publish state and pose every this many ticks").at_least(1);
    s.param("urdf", robots_file("domo.urdf"), "robot URDF");
    s.param("robot_yaml", robots_file("domo.yaml"), "robot YAML (camera, SEA figures, home pose)");
    s.param("watchdog_timeout", 0.05, "s without a command before the HAL holds compliantly").range(1e-4, 10.0);
    s.param("initial", std::vector<double>{}, "initial joint angles [rad] in the HAL's order; empty: the robot's home");
    s.timer("rate_hz");
  }

  void configure(const Params& p, Context&) override {
    model_ = std::make_unique<RobotModel>(RobotModel::load(p.get<std::string>("urdf"), p.get<std::string>("robot_yaml")));
    SimSeaArmOptions options;
    options.watchdog_timeout = p.get<double>("watchdog_timeout");
    arm_ = std::make_unique<SimSeaArm>(*model_, options);
    const auto initial = p.get<std::vector<double>>("initial");
    if (!initial.empty()) arm_->reset(checked_initial(initial));
    target_ = arm_->state().position;
    dt_ = 1.0 / p.get<double>("rate_hz");
    publish_every_ = p.get<std::uint64_t>("publish_every");
  }

  void process(Context& ctx) override {
    if (ctx.fired("command")) apply(*ctx.input<msg::JointCommand>("command"), ctx);
    if (!ctx.timer_fired()) return;
    // The first tick publishes the initial state; each later one advances by one period.
    if (ticks_ > 0) arm_->step(dt_);
    if (ticks_++ % publish_every_ == 0) publish(ctx);
  }

 private:
  Eigen::VectorXd checked_initial(const std::vector<double>& q) const {
    if (static_cast<int>(q.size()) != model_->dof())
      throw std::runtime_error("parameter 'initial' has " + std::to_string(q.size()) + " angles, the robot has " +
                               std::to_string(model_->dof()) + " joints");
    const auto& lim = model_->joint_limits();
    for (int i = 0; i < model_->dof(); ++i)
      if (!std::isfinite(q[i]) || q[i] < lim[i].lower || q[i] > lim[i].upper)
        throw std::runtime_error("parameter 'initial': joint '" + model_->joint_names()[i] + "' angle " +
                                 std::to_string(q[i]) + " is outside its limits");
    return Eigen::Map<const Eigen::VectorXd>(q.data(), model_->dof());
  }

  // A command naming joints updates only those; one without names lists every
  // joint in the HAL's order. A malformed command is dropped with a warning, like
  // a non-finite one inside the HAL: a bad sender must not stop the arm's loop.
  void apply(const msg::JointCommand& m, Context& ctx) {
    Eigen::VectorXd target = target_;
    Eigen::VectorXd torque;
    if (const std::string bad = map_command(m, target, torque); !bad.empty()) return refuse("dropped: " + bad, ctx);
    const CommandResult r = arm_->command(JointCommand{target, torque});
    if (r.status == CommandStatus::rejected) return refuse("rejected: " + r.reason, ctx);
    target_ = target;
  }

  // The first refusal and every 100th after it are logged, not each one of a stream.
  void refuse(const std::string& why, Context& ctx) {
    if (refused_++ % 100 == 0) ctx.warn("command " + why + " (" + std::to_string(refused_) + " refused so far)");
  }

  std::string map_command(const msg::JointCommand& m, Eigen::VectorXd& target, Eigen::VectorXd& torque) const {
    const int n = model_->dof();
    const auto& pos = m.position();
    const auto& names = m.names();
    if (!m.torque().empty() && m.torque().size() != pos.size())
      return "torque has " + std::to_string(m.torque().size()) + " entries, position " + std::to_string(pos.size());
    if (!m.torque().empty()) torque = Eigen::VectorXd::Zero(n);
    if (names.empty()) {
      if (static_cast<int>(pos.size()) != n)
        return "position has " + std::to_string(pos.size()) + " entries without names, the HAL has " + std::to_string(n);
      for (int i = 0; i < n; ++i) {
        target[i] = pos[i];
        if (torque.size()) torque[i] = m.torque()[i];
      }
      return {};
    }
    if (names.size() != pos.size())
      return std::to_string(names.size()) + " names for " + std::to_string(pos.size()) + " positions";
    for (std::size_t k = 0; k < names.size(); ++k) {
      const auto& jn = model_->joint_names();
      const auto it = std::find(jn.begin(), jn.end(), names[k]);
      if (it == jn.end()) return "unknown joint '" + names[k] + "'";
      const auto i = it - jn.begin();
      target[i] = pos[k];
      if (torque.size()) torque[i] = m.torque()[k];
    }
    return {};
  }

  void publish(Context& ctx) {
    const JointState s = arm_->state();
    const auto stamp = make_time(ctx.now_ns());
    msg::JointState js;
    js.stamp(stamp);
    js.names(model_->joint_names());
    js.position(to_std(s.position));
    js.velocity(to_std(s.velocity));
    js.deflection(to_std(s.deflection));
    js.torque(to_std(s.torque));
    js.watchdog_tripped(s.watchdog_tripped);
    ctx.publish("state", std::move(js));
    msg::HandPose hp;
    hp.stamp(stamp);
    hp.seq(published_++);
    set_hand_pose(hp, model_->T_cam_hand(s.position));
    ctx.publish("hand_pose", std::move(hp));
  }

  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<SimSeaArm> arm_;
  Eigen::VectorXd target_;  // the angles last commanded (initially the start pose)
  double dt_ = 0.001;
  std::uint64_t publish_every_ = 10, ticks_ = 0, published_ = 0, refused_ = 0;
};

}  // namespace tipflow::hal

TIPFLOW_COMPONENT(tipflow::hal::SeaHalComponent, "sea_hal")
