// sea_hal in deterministic graphs: commands move the arm, the watchdog trips
// when they stop, the pose follows the model, bad parameters are refused.
#include <catch2/catch.hpp>

#include "graph_run.hpp"
#include "tipflow/hal/robot_model.hpp"

using namespace tipflow;
using namespace tipflow::component_test;

namespace {

const std::string kRobots = TIPFLOW_HAL_ROBOTS_DIR;

hal::RobotModel domo() { return hal::RobotModel::load(kRobots + "/domo.urdf", kRobots + "/domo.yaml"); }

std::string list(const Eigen::VectorXd& q) {
  std::ostringstream s;
  s.precision(17);
  s << '[';
  for (int i = 0; i < q.size(); ++i) s << (i ? ", " : "") << q[i];
  return s.str() + ']';
}

// sea_hal commanded by a probe until `until_s`, its states and poses logged.
std::string hal_graph(const std::filesystem::path& dir, const Eigen::VectorXd& target, double until_s,
                      const std::string& hal_params = "") {
  return "components:\n"
         "  hal: {type: sea_hal" + (hal_params.empty() ? "" : ", params: {" + hal_params + "}") + "}\n"
         "  cmd: {type: probe_command_source, params: {position: " + list(target) + ", until_s: " +
         std::to_string(until_s) + "}}\n"
         "  states: {type: probe_state_log, params: {path: " + (dir / "states.txt").string() + "}}\n"
         "  poses: {type: probe_pose_log, params: {path: " + (dir / "poses.txt").string() + "}}\n"
         "connections: [cmd.command -> hal.command, hal.state -> states.state, hal.hand_pose -> poses.pose]\n";
}

// The first logged state at or after time t [s].
const std::vector<double>& state_at(const std::vector<std::vector<double>>& rows, double t) {
  for (const auto& r : rows)
    if (r[0] >= t * 1e9 - 1) return r;
  FAIL("no state at " << t << " s");
  return rows.back();
}

}  // namespace

TEST_CASE("sea_hal: a constant command moves the joints to the target at 100 Hz") {
  const auto dir = temp_dir("sea_hal_step");
  const hal::RobotModel model = domo();
  Eigen::VectorXd target = model.home();
  target[3] += 0.25;  // elbow
  target[4] -= 0.2;   // wrist pitch
  const RunResult r = run(hal_graph(dir, target, 10.0), 1.5);
  REQUIRE(r.exit_code == 0);
  const auto states = read_rows(dir / "states.txt");
  REQUIRE(states.size() == 151);  // 0, 10 ms, ..., 1.5 s
  CHECK(states[1][0] == Approx(10e6));
  const auto& first = states.front();
  CHECK(first[2 + 3] == Approx(model.home()[3]).margin(1e-9));  // the first state is the start pose
  const auto& last = states.back();
  CHECK(last[1] == 0);  // commands kept the watchdog fed
  for (int i = 0; i < model.dof(); ++i) CHECK(last[2 + i] == Approx(target[i]).margin(0.01));
}

TEST_CASE("sea_hal: each hand pose is the model's T_cam_hand at the state of the same stamp") {
  const auto dir = temp_dir("sea_hal_pose");
  const hal::RobotModel model = domo();
  Eigen::VectorXd target = model.home();
  target[0] -= 0.2;
  REQUIRE(run(hal_graph(dir, target, 10.0), 0.5).exit_code == 0);
  const auto states = read_rows(dir / "states.txt"), poses = read_rows(dir / "poses.txt");
  REQUIRE(states.size() == poses.size());
  for (std::size_t k = 0; k < states.size(); k += 10) {
    CHECK(poses[k][0] == states[k][0]);
    CHECK(poses[k][1] == k);  // seq counts publications
    Eigen::VectorXd q(model.dof());
    for (int i = 0; i < q.size(); ++i) q[i] = states[k][2 + i];
    const Eigen::Matrix4d T = model.T_cam_hand(q).matrix();
    for (int e = 0; e < 16; ++e) CHECK(poses[k][2 + e] == Approx(T(e / 4, e % 4)).margin(1e-12));
  }
}

TEST_CASE("sea_hal: the watchdog flag is set once commands stop for watchdog_timeout") {
  const auto dir = temp_dir("sea_hal_watchdog");
  const Eigen::VectorXd home = domo().home();
  SECTION("the robot file's 50 ms") {
    REQUIRE(run(hal_graph(dir, home, 0.3), 0.6).exit_code == 0);
    const auto states = read_rows(dir / "states.txt");
    CHECK(state_at(states, 0.30)[1] == 0);
    CHECK(state_at(states, 0.33)[1] == 0);
    CHECK(state_at(states, 0.37)[1] == 1);
    CHECK(states.back()[1] == 1);
  }
  SECTION("a longer timeout from the parameter") {
    REQUIRE(run(hal_graph(dir, home, 0.3, "watchdog_timeout: 0.2"), 0.6).exit_code == 0);
    const auto states = read_rows(dir / "states.txt");
    CHECK(state_at(states, 0.45)[1] == 0);
    CHECK(state_at(states, 0.52)[1] == 1);
  }
}

TEST_CASE("sea_hal: with no command connected it trips and holds its start pose") {
  const auto dir = temp_dir("sea_hal_idle");
  Eigen::VectorXd start = domo().home();
  start[2] += 0.1;
  const std::string g = "components:\n  hal: {type: sea_hal, params: {initial: " + list(start) +
                        "}}\n  states: {type: probe_state_log, params: {path: " + (dir / "states.txt").string() +
                        "}}\nconnections: [hal.state -> states.state]\n";
  REQUIRE(run(g, 1.0).exit_code == 0);
  const auto states = read_rows(dir / "states.txt");
  CHECK(state_at(states, 0.0)[1] == 0);
  CHECK(state_at(states, 0.1)[1] == 1);
  for (int i = 0; i < start.size(); ++i) CHECK(states.back()[2 + i] == Approx(start[i]).margin(0.02));
}

TEST_CASE("sea_hal: deterministic runs are identical") {
  const auto a = temp_dir("sea_hal_det_a"), b = temp_dir("sea_hal_det_b");
  Eigen::VectorXd target = domo().home();
  target[1] -= 0.15;
  REQUIRE(run(hal_graph(a, target, 0.4), 0.7).exit_code == 0);
  REQUIRE(run(hal_graph(b, target, 0.4), 0.7).exit_code == 0);
  CHECK(read_rows(a / "states.txt") == read_rows(b / "states.txt"));
}

TEST_CASE("sea_hal: bad parameters are refused with a clear message") {
  const auto dir = temp_dir("sea_hal_bad");
  const Eigen::VectorXd home = domo().home();
  SECTION("an unknown backend fails validation") {
    try {
      resolve(hal_graph(dir, home, 1.0, "backend: meka"));
      FAIL("the graph was accepted");
    } catch (const GraphError& e) {
      CHECK_THAT(e.what(), Catch::Contains("backend"));
      CHECK_THAT(e.what(), Catch::Contains("sim"));
    }
  }
  SECTION("initial angles of the wrong count") {
    const RunResult r = run(hal_graph(dir, home, 1.0, "initial: [0, 0]"), 0.1);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.reason, Catch::Contains("'initial' has 2 angles, the robot has 6 joints"));
  }
  SECTION("a missing robot file") {
    const RunResult r = run(hal_graph(dir, home, 1.0, "urdf: /nonexistent/robot.urdf"), 0.1);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.reason, Catch::Contains("/nonexistent/robot.urdf"));
  }
}

TEST_CASE("sea_hal: a command of the wrong size is dropped, the arm goes on") {
  const auto dir = temp_dir("sea_hal_badcmd");
  const std::string g = "components:\n  hal: {type: sea_hal}\n"
                        "  cmd: {type: probe_command_source, params: {position: [0.1, 0.2]}}\n"
                        "  states: {type: probe_state_log, params: {path: " + (dir / "states.txt").string() +
                        "}}\nconnections: [cmd.command -> hal.command, hal.state -> states.state]\n";
  const RunResult r = run(g, 0.3);
  CHECK(r.exit_code == 0);
  const auto states = read_rows(dir / "states.txt");
  CHECK(states.back()[1] == 1);  // dropped commands do not feed the watchdog
  CHECK(states.back()[2] == Approx(domo().home()[0]).margin(0.02));
}
