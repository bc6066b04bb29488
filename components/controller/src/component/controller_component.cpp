// controller: the image-space Jacobian-transpose tool controller of paper §5
// (eq 10-15) closing the loop from joint states to joint commands.
#include <algorithm>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "tipflow/controller/controller.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/hal/robot_model.hpp"

namespace tipflow::controller {
namespace {

std::string robots_file(const char* name) { return std::string(TIPFLOW_HAL_ROBOTS_DIR) + "/" + name; }

Eigen::Vector3d vec3(const std::vector<double>& v, const char* name) {
  if (v.size() != 3) throw std::runtime_error(std::string("parameter '") + name + "' needs 3 numbers");
  return {v[0], v[1], v[2]};
}

}  // namespace

class ControllerComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Servos the estimated tool tip to an image target and the tool to its image orientation "
          "(paper §5, eq 10-15), commanding joint angles.");
    s.input<msg::JointState>("joint_state", "measured joint angles; each one may run a control step");
    s.input<msg::TipEstimate>("estimate", "the tip x_t in {H}; invalid ones are ignored").latched();
    s.input<msg::ImageTarget>("target", "where the tip should be in the image, and the tool's angle").latched();
    s.output<msg::JointCommand>("command", "joint angle targets q + delta theta, named");
    s.param("urdf", robots_file("domo.urdf"), "robot URDF");
    s.param("robot_yaml", robots_file("domo.yaml"), "robot YAML (camera pose is in the URDF, K here)");
    const Config gains;
    s.param("sigma_tarm", gains.sigma_tarm, "gain of the tip spring on the arm joints (eq 15) [rad/m^2]").at_least(0.0);
    s.param("sigma_parm", gains.sigma_parm, "gain of the palm spring on the arm joints (eq 15) [rad/m^2]").at_least(0.0);
    s.param("sigma_twrist", gains.sigma_twrist, "gain of the tip spring on the wrist joints (eq 14) [rad/m^2]")
        .at_least(0.0);
    s.param("sigma_pwrist", gains.sigma_pwrist, "gain of the palm spring on the wrist joints (eq 14) [rad/m^2]")
        .at_least(0.0);
    s.param("z_f", -1.0, "depth of the target plane [m]; < 0: the tip's depth at the first step");
    s.param("tool_length", -1.0, "l of Figure 7 [m]; < 0: |x_t - x_p|");
    s.param("palm_hand", std::vector<double>{0, 0, 0}, "palm point x_p in {H} [m] (eq 12)");
    s.param("rate_hz", 30.0, "control steps per second at most; joint states in between are skipped")
        .range(0.1, 10000.0);
    s.param("max_velocity", 1.0, "joint speed bound of a step, |delta theta| <= max_velocity dt [rad/s]")
        .range(1e-6, 100.0);
  }

  void configure(const Params& p, Context&) override {
    model_ = std::make_unique<hal::RobotModel>(
        hal::RobotModel::load(p.get<std::string>("urdf"), p.get<std::string>("robot_yaml")));
    Config c;
    c.arm_joints = model_->arm_joints();
    c.wrist_joints = model_->wrist_joints();
    c.sigma_tarm = p.get<double>("sigma_tarm");
    c.sigma_parm = p.get<double>("sigma_parm");
    c.sigma_twrist = p.get<double>("sigma_twrist");
    c.sigma_pwrist = p.get<double>("sigma_pwrist");
    period_ns_ = from_seconds(1.0 / p.get<double>("rate_hz"));
    c.dt = 1.0 / p.get<double>("rate_hz");
    c.max_velocity = Eigen::VectorXd::Constant(1, p.get<double>("max_velocity"));
    c.q_min.resize(model_->dof());
    c.q_max.resize(model_->dof());
    for (int i = 0; i < model_->dof(); ++i) {
      c.q_min[i] = model_->joint_limits()[i].lower;
      c.q_max[i] = model_->joint_limits()[i].upper;
    }
    config_ = c;
    z_f_param_ = p.get<double>("z_f");
    tool_length_ = p.get<double>("tool_length");
    palm_ = vec3(p.get<std::vector<double>>("palm_hand"), "palm_hand");
  }

  void process(Context& ctx) override {
    if (const auto e = ctx.input<msg::TipEstimate>("estimate"); e && e->valid())
      tip_ = Eigen::Vector3d(e->tip_hand()[0], e->tip_hand()[1], e->tip_hand()[2]);
    const auto target = ctx.input<msg::ImageTarget>("target");
    const auto state = ctx.input<msg::JointState>("joint_state");
    if (!tip_ || !target) return;
    const std::int64_t stamp = state->stamp().nanosec();
    if (last_step_ns_ && stamp - *last_step_ns_ < period_ns_ - period_ns_ / 100) return;
    Config c = config_;
    if (last_step_ns_) c.dt = to_seconds(stamp - *last_step_ns_);
    last_step_ns_ = stamp;
    const StepOutput out = ToolController(c).step(input(joint_angles(*state), *target));
    msg::JointCommand cmd;
    cmd.stamp(state->stamp());
    cmd.names(model_->joint_names());
    cmd.position(std::vector<double>(out.q_command.data(), out.q_command.data() + out.q_command.size()));
    ctx.publish("command", std::move(cmd));
  }

 private:
  // The state's angles in the model's joint order, matched by name.
  Eigen::VectorXd joint_angles(const msg::JointState& s) const {
    const int n = model_->dof();
    if (s.names().empty() && static_cast<int>(s.position().size()) == n)
      return Eigen::Map<const Eigen::VectorXd>(s.position().data(), n);
    if (s.names().size() != s.position().size())
      throw std::runtime_error("joint state has " + std::to_string(s.names().size()) + " names for " +
                               std::to_string(s.position().size()) + " positions");
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) {
      const auto& want = model_->joint_names()[i];
      const auto it = std::find(s.names().begin(), s.names().end(), want);
      if (it == s.names().end()) throw std::runtime_error("joint state lacks joint '" + want + "'");
      q[i] = s.position()[it - s.names().begin()];
    }
    return q;
  }

  StepInput input(const Eigen::VectorXd& q, const msg::ImageTarget& t) {
    StepInput in;
    in.q = q;
    in.T_world_hand = model_->T_world_hand(q);
    in.J_world = model_->jacobian_world(q);
    in.T_world_cam = model_->T_world_cam();
    in.K = model_->camera_K();
    in.tip_hand = *tip_;
    in.palm_hand = palm_;
    in.target = ImageTarget{t.u(), t.v(), t.theta()};
    in.tool_length = tool_length_;
    // Figure 7: the target plane's depth z_f, fixed once the loop starts.
    if (!z_f_) z_f_ = z_f_param_ > 0 ? z_f_param_ : (in.T_world_cam.inverse() * in.T_world_hand * *tip_).z();
    in.z_f = *z_f_;
    return in;
  }

  std::unique_ptr<hal::RobotModel> model_;
  Config config_;
  std::int64_t period_ns_ = 0;
  std::optional<std::int64_t> last_step_ns_;
  double z_f_param_ = -1.0, tool_length_ = -1.0;
  std::optional<double> z_f_;
  Eigen::Vector3d palm_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> tip_;
};

}  // namespace tipflow::controller

TIPFLOW_COMPONENT(tipflow::controller::ControllerComponent, "controller")
