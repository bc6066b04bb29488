// controller + sea_hal in a closed loop: the predicted tip and tool angle are
// driven to the image target (paper §5, Figure 11's "predicted" error).
#include <catch2/catch.hpp>

#include "graph_run.hpp"
#include "tipflow/controller/controller.hpp"
#include "tipflow/hal/robot_model.hpp"

using namespace tipflow;
using namespace tipflow::component_test;

namespace {

const std::string kRobots = TIPFLOW_HAL_ROBOTS_DIR;
const Eigen::Vector3d kTip(0.0, 0.0, 0.2);

hal::RobotModel domo() { return hal::RobotModel::load(kRobots + "/domo.urdf", kRobots + "/domo.yaml"); }

std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

std::string loop_graph(const std::filesystem::path& dir, const controller::ImageTarget& t, bool valid_estimate,
                       const std::string& target_extra = "") {
  return "components:\n"
         "  hal: {type: sea_hal}\n"
         "  ctl: {type: controller}\n"
         "  tip: {type: probe_estimate_source, params: {tip_hand: [0, 0, 0.2], valid: " +
         std::string(valid_estimate ? "true" : "false") + "}}\n"
         "  goal: {type: image_target, params: {u: " + num(t.u) + ", v: " + num(t.v) + ", theta: " + num(t.theta) +
         target_extra + "}}\n"
         "  states: {type: probe_state_log, params: {path: " + (dir / "states.txt").string() + "}}\n"
         "  cmds: {type: probe_command_log, params: {path: " + (dir / "cmds.txt").string() + "}}\n"
         "connections: [hal.state -> ctl.joint_state, tip.estimate -> ctl.estimate, goal.target -> ctl.target,\n"
         "  ctl.command -> hal.command, hal.state -> states.state, ctl.command -> cmds.command]\n";
}

controller::ImageErrors errors_at(const hal::RobotModel& m, const std::vector<double>& row,
                                  const controller::ImageTarget& t) {
  Eigen::VectorXd q(m.dof());
  for (int i = 0; i < q.size(); ++i) q[i] = row[2 + i];
  return controller::errors(m.camera_K(), m.T_cam_hand(q), kTip, Eigen::Vector3d::Zero(), t);
}

}  // namespace

TEST_CASE("controller + sea_hal: the predicted tip reaches a displaced target and the tool its angle") {
  const auto dir = temp_dir("controller_loop");
  const hal::RobotModel model = domo();
  const controller::ImageErrors home =
      controller::errors(model.camera_K(), model.T_cam_hand(model.home()), kTip, Eigen::Vector3d::Zero(), {});
  const Eigen::Vector2d d = home.tip_px - home.palm_px;
  const controller::ImageTarget target{home.tip_px.x() + 40, home.tip_px.y() + 25, std::atan2(d.y(), d.x()) + 0.2};
  const RunResult r = run(loop_graph(dir, target, true), 5.0);
  REQUIRE(r.exit_code == 0);
  const auto states = read_rows(dir / "states.txt");
  REQUIRE(states.size() > 400);
  const auto start = errors_at(model, states.front(), target), end = errors_at(model, states.back(), target);
  CHECK(start.position_px > 40);
  CHECK(end.position_px < 2.0);
  CHECK(end.orientation_deg < 2.0);
  CHECK(states.back()[1] == 0);  // commands kept coming: no watchdog trip
  const auto cmds = read_rows(dir / "cmds.txt");
  REQUIRE(cmds.size() > 100);
  CHECK(cmds[0][1] == model.dof());  // named joints
  // At most one command per 1/30 s of joint-state time.
  for (std::size_t k = 1; k < cmds.size(); ++k) CHECK(cmds[k][0] - cmds[k - 1][0] >= 1e9 / 30 - 1e6);
}

TEST_CASE("controller: nothing is commanded without a valid estimate") {
  const auto dir = temp_dir("controller_idle");
  const RunResult r = run(loop_graph(dir, controller::ImageTarget{320, 240, 0}, false), 0.5);
  REQUIRE(r.exit_code == 0);
  CHECK(read_rows(dir / "cmds.txt").empty());
  CHECK(read_rows(dir / "states.txt").back()[1] == 1);  // the HAL, uncommanded, holds
}

TEST_CASE("controller: follows a circling image target") {
  const auto dir = temp_dir("controller_circle");
  const hal::RobotModel model = domo();
  const controller::ImageTarget centre{330, 250, -M_PI / 2};
  REQUIRE(run(loop_graph(dir, centre, true, ", amplitude_px: 20, period_s: 8"), 6.0).exit_code == 0);
  const auto states = read_rows(dir / "states.txt");
  // From 3 s on the tip should stay near the moving target.
  double worst = 0;
  for (const auto& row : states) {
    const double t = row[0] * 1e-9;
    if (t < 3.0) continue;
    const controller::ImageTarget now{centre.u + 20 * std::cos(2 * M_PI * t / 8),
                                      centre.v + 20 * std::sin(2 * M_PI * t / 8), centre.theta};
    worst = std::max(worst, errors_at(model, row, now).position_px);
  }
  CHECK(worst < 8.0);
}

TEST_CASE("controller: a bad parameter is refused by name") {
  const auto dir = temp_dir("controller_bad");
  std::string g = loop_graph(dir, controller::ImageTarget{320, 240, 0}, true);
  g.replace(g.find("ctl: {type: controller}"), 23, "ctl: {type: controller, params: {palm_hand: [0, 0]}}");
  const RunResult r = run(g, 0.1);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.reason, Catch::Contains("'palm_hand' needs 3 numbers"));
}
