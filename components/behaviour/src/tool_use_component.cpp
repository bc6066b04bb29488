// tool_use_behaviour: runs the paper's experiment (§6) on the robot: explore,
// wait for the batch estimate, servo the tip to an image target; then prints
// the estimate and its errors against ground truth (when the simulation
// provides it) and writes the plots.
#include <filesystem>
#include <fstream>
#include <numeric>

#include "tipflow/behaviour/plot.hpp"
#include "tipflow/behaviour/tool_use.hpp"
#include "tipflow/controller/controller.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/hal/robot_model.hpp"

namespace tipflow::behaviour {
namespace {

using msg::JointCommand;
using msg::JointState;

struct ServoSample {
  double t;
  controller::ImageErrors predicted, truth;
};

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

class ToolUseComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("The tool-use experiment of §6: explore the held tool, wait for the tip estimate, servo the tip to an "
          "image target, report errors against ground truth, then stop the graph.");
    s.input<JointState>("joint_state", "the arm's state; each one steps the behaviour");
    s.input<msg::TipEstimate>("estimate", "the batch tip estimate in {H}").optional().latched();
    s.input<JointCommand>("servo_command", "the controller's commands, forwarded while servoing").optional();
    s.input<msg::GroundTruth>("truth", "the simulator's ground truth, for the report only").optional().latched();
    s.output<JointCommand>("command", "joint angles for the SEA HAL");
    s.output<msg::ImageTarget>("target", "where the controller should put the tip");
    s.param("tool_placed_at", 0.5, "s: when the (simulated) tool is placed in the hand").at_least(0);
    s.param("explore_duration", 15.0, "s of exploration motion (paper: ~200 samples over ~15 s)").range(1, 600);
    s.param("explore_scale", 1.0, "scales the exploration amplitudes").range(0, 3);
    s.param("estimate_timeout", 20.0, "s to wait for the estimate after exploring").at_least(0);
    s.param("sweeps", 1,
            "explorations, each followed by an estimate (the paper: 1). tipflow: with 2 or more and the estimate "
            "connected back to the detectors, each later sweep re-detects near the tip the last estimate predicts")
        .range(1, 10);
    s.param("servo_duration", 10.0, "s of servoing").range(0, 3600);
    s.param("target_u", 319.5, "px: target tip position").at_least(0);
    s.param("target_v", 239.5, "px").at_least(0);
    s.param("target_theta", 0.0, "rad: target image direction palm -> tip (0 = horizontal, to the right)");
    s.param("target_hold", 4.0, "s the target stays still before it moves").at_least(0);
    s.param("target_circle_px", 0.0, "px radius of the target's circular motion after the hold (0 = still)")
        .at_least(0);
    s.param("target_period", 8.0, "s per turn of the target's circle").range(0.1, 1000);
    s.param("urdf", std::string(TIPFLOW_HAL_ROBOTS_DIR) + "/domo.urdf", "robot model");
    s.param("robot_yaml", std::string(TIPFLOW_HAL_ROBOTS_DIR) + "/domo.yaml", "robot figures and camera");
    s.param("truth_tip_hand", std::vector<double>{},
            "ground-truth tip in {H} (m) for the report; empty = none. Evaluation only: nothing else reads it");
    s.param("report_dir", "", "directory for the report and plots; empty = none");
    s.param("explore_only", false, "stop the graph when the exploration is done (recording sequences)");
    s.param("label", "", "name of the run in the report (e.g. the tool)");
  }

  void configure(const Params& p, Context&) override {
    model_ = std::make_unique<hal::RobotModel>(hal::RobotModel::load(p.get<std::string>("urdf"), p.get<std::string>("robot_yaml")));
    BehaviourParams b;
    b.tool_placed_at_s = p.get<double>("tool_placed_at");
    b.explore.duration_s = p.get<double>("explore_duration");
    for (auto& a : b.explore.amplitude) a *= p.get<double>("explore_scale");
    b.estimate_timeout_s = p.get<double>("estimate_timeout");
    b.sweeps = p.get<int>("sweeps");
    b.servo_duration_s = p.get<double>("servo_duration");
    b.target.goal = {p.get<double>("target_u"), p.get<double>("target_v"), p.get<double>("target_theta")};
    b.target.hold_s = hold_s_ = p.get<double>("target_hold");
    b.target.circle_radius_px = p.get<double>("target_circle_px");
    b.target.circle_period_s = p.get<double>("target_period");
    behaviour_ = std::make_unique<ToolUse>(b, model_->home());
    const auto truth = p.get<std::vector<double>>("truth_tip_hand");
    if (!truth.empty() && truth.size() != 3) throw std::runtime_error("truth_tip_hand needs 3 numbers (x, y, z in m)");
    if (truth.size() == 3) truth_ = Eigen::Vector3d(truth[0], truth[1], truth[2]);
    report_dir_ = p.get<std::string>("report_dir");
    label_ = p.get<std::string>("label");
    explore_only_ = p.get<bool>("explore_only");
  }

  void process(Context& ctx) override {
    const Phase before = behaviour_->phase();
    if (ctx.fired("servo_command")) {
      if (before == Phase::servo) ctx.publish("command", ctx.input<JointCommand>("servo_command"));
      return;
    }
    auto state = ctx.input<JointState>("joint_state");
    auto estimate = ctx.input<msg::TipEstimate>("estimate");
    if (auto truth = ctx.input<msg::GroundTruth>("truth"))
      truth_ = Eigen::Vector3d(truth->tip_hand()[0], truth->tip_hand()[1], truth->tip_hand()[2]);
    const bool have_estimate = estimate && estimate->valid();
    // A latched input keeps handing back the last message: a new one is a new object.
    if (have_estimate && estimate.get() != counted_.get()) {
      counted_ = estimate;
      ++estimates_;
    }
    const auto step = behaviour_->step(ctx.now(), estimates_);
    const Eigen::VectorXd q = to_vector(state->position());
    if (step.command) publish_command(ctx, *step.command);
    if (step.target) publish_target(ctx, *step.target);
    if (before == Phase::explore) explored_.push_back(q);
    if (before == Phase::servo && have_estimate && step.target) record_servo(ctx.now(), q, *estimate, *step.target);
    if (behaviour_->phase() != before) on_phase_change(ctx, before, estimate);
  }

 private:
  void publish_command(Context& ctx, const Eigen::VectorXd& q) {
    JointCommand c;
    c.stamp(make_time(ctx.now_ns()));
    c.position().assign(q.data(), q.data() + q.size());
    ctx.publish("command", std::move(c));
  }

  void publish_target(Context& ctx, const ImageGoal& g) {
    msg::ImageTarget t;
    t.stamp(make_time(ctx.now_ns()));
    t.u(g.u);
    t.v(g.v);
    t.theta(g.theta);
    ctx.publish("target", std::move(t));
  }

  static Eigen::Vector3d tip_of(const msg::TipEstimate& e) {
    return {e.tip_hand()[0], e.tip_hand()[1], e.tip_hand()[2]};
  }

  void record_servo(double now, const Eigen::VectorXd& q, const msg::TipEstimate& e, const ImageGoal& g) {
    const Eigen::Isometry3d T = model_->T_cam_hand(q);
    const controller::ImageTarget target{g.u, g.v, g.theta};
    ServoSample s{now, controller::errors(model_->camera_K(), T, tip_of(e), Eigen::Vector3d::Zero(), target), {}};
    if (truth_) s.truth = controller::errors(model_->camera_K(), T, *truth_, Eigen::Vector3d::Zero(), target);
    servo_.push_back(s);
  }

  void on_phase_change(Context& ctx, Phase from, const std::shared_ptr<const msg::TipEstimate>& estimate) {
    ctx.info(std::string("phase ") + to_string(from) + " -> " + to_string(behaviour_->phase()) +
             (behaviour_->sweep() > 1 && behaviour_->phase() == Phase::explore
                  ? " (sweep " + std::to_string(behaviour_->sweep()) + ", near the estimated tip)"
                  : ""));
    if (explore_only_ && from == Phase::explore) return ctx.request_stop("exploration done", 0);
    if (from == Phase::estimate && behaviour_->phase() == Phase::explore) {
      report_estimate(ctx, *estimate, "sweep " + std::to_string(behaviour_->sweep() - 1) + "'s ");
      explored_.clear();  // the prediction error is measured over the last sweep
      return;
    }
    if (behaviour_->phase() == Phase::servo) report_estimate(ctx, *estimate);
    if (behaviour_->phase() != Phase::done) return;
    if (!behaviour_->failure().empty()) return ctx.request_stop("experiment failed: " + behaviour_->failure(), 1);
    report_servo(ctx);
    ctx.request_stop("experiment complete", 0);
  }

  void report_estimate(Context& ctx, const msg::TipEstimate& e, const std::string& which = "") {
    const Eigen::Vector3d tip = tip_of(e);
    char line[320];
    std::snprintf(line, sizeof line, "%sestimate: tip in {H} = (%.4f, %.4f, %.4f) m from %u of %u detections, rms %.2f px",
                  which.c_str(), tip.x(), tip.y(), tip.z(), e.detections_used(), e.detections_total(),
                  e.reprojection_rms_px());
    ctx.info(line);
    if (!e.note().empty()) ctx.info("estimator says: " + e.note());
    if (!truth_) return;
    error_3d_mm_ = (tip - *truth_).norm() * 1000;
    std::vector<double> px;
    for (const auto& q : explored_) {
      const Eigen::Isometry3d T = model_->T_cam_hand(q);
      const Eigen::Vector3d a = model_->camera_K() * (T * tip), b = model_->camera_K() * (T * *truth_);
      px.push_back((a.head<2>() / a.z() - b.head<2>() / b.z()).norm());
    }
    prediction_px_ = mean_of(px);
    std::snprintf(line, sizeof line, "%struth: tip in {H} = (%.4f, %.4f, %.4f) m; 3D error %.1f mm; mean prediction "
                  "error %.2f px over %zu exploration samples", which.c_str(), truth_->x(), truth_->y(), truth_->z(), error_3d_mm_,
                  prediction_px_, px.size());
    ctx.info(line);
  }

  // Figure 11: the errors at the end of the still-target hold, predicted and true.
  void report_servo(Context& ctx) {
    std::vector<double> pp, po, tp, to;
    const double servo_start = servo_.empty() ? 0 : servo_.front().t;
    const double hold = std::min(hold_s_, servo_.empty() ? 0.0 : servo_.back().t - servo_start);
    for (const auto& s : servo_) {
      const double ts = s.t - servo_start;
      if (ts < hold - 1.0 || ts > hold) continue;  // the last second of the hold
      pp.push_back(s.predicted.position_px);
      po.push_back(s.predicted.orientation_deg);
      tp.push_back(s.truth.position_px);
      to.push_back(s.truth.orientation_deg);
    }
    char line[256];
    std::snprintf(line, sizeof line, "servo: tip error %.2f px, %.2f deg against the predicted tip", mean_of(pp), mean_of(po));
    ctx.info(line);
    if (truth_) {
      std::snprintf(line, sizeof line, "servo: tip error %.2f px, %.2f deg against the true tip", mean_of(tp), mean_of(to));
      ctx.info(line);
    }
    if (!report_dir_.empty()) write_report(ctx, mean_of(pp), mean_of(po), mean_of(tp), mean_of(to));
  }

  void write_report(Context& ctx, double pp, double po, double tp, double to) {
    namespace fs = std::filesystem;
    fs::create_directories(report_dir_);
    const std::string name = label_.empty() ? "run" : label_;
    std::vector<double> t, pe, te;
    for (const auto& s : servo_) {
      t.push_back(s.t - servo_.front().t);
      pe.push_back(s.predicted.position_px);
      te.push_back(truth_ ? s.truth.position_px : std::nan(""));
    }
    save_png(report_dir_ + "/servo_error_" + name + ".png",
             line_chart("Tip position error while servoing (" + name + ")", "time since servo start (s)",
                        "error (px)", {{"against predicted tip", t, pe, {200, 80, 20}}, {"against true tip", t, te, {60, 60, 60}}}));
    save_png(report_dir_ + "/fig11_" + name + ".png",
             bar_chart("Controller error (" + name + ")", "error (px | deg)", {"position (px)", "orientation (deg)"},
                       {{"predicted tip", {pp, po}, {20, 20, 20}}, {"true tip", {tp, to}, {170, 170, 170}}}));
    std::ofstream y(report_dir_ + "/report_" + name + ".yaml");
    y << "label: " << name << "\nestimate_error_mm: " << error_3d_mm_ << "\nmean_prediction_error_px: " << prediction_px_
      << "\nservo_predicted_px: " << pp << "\nservo_predicted_deg: " << po << "\nservo_true_px: " << tp
      << "\nservo_true_deg: " << to << "\n";
    ctx.info("report and plots written to " + report_dir_);
  }

  std::unique_ptr<hal::RobotModel> model_;
  std::unique_ptr<ToolUse> behaviour_;
  std::optional<Eigen::Vector3d> truth_;
  std::string report_dir_, label_;
  bool explore_only_ = false;
  std::vector<Eigen::VectorXd> explored_;
  std::shared_ptr<const msg::TipEstimate> counted_;  // the last estimate counted
  int estimates_ = 0;
  std::vector<ServoSample> servo_;
  double error_3d_mm_ = std::nan(""), prediction_px_ = std::nan("");
  double hold_s_ = 4.0;  // the still-target phase, whose last second Figure 11 measures
};

}  // namespace
}  // namespace tipflow::behaviour

TIPFLOW_COMPONENT(tipflow::behaviour::ToolUseComponent, "tool_use_behaviour")
