// The perception components in deterministic graphs: the camera source, the
// edge_motion -> detector chain, swapping the detector in one line, and
// estimate-guided re-detection through the shared detector ports.
#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Geometry>

#include "perception_run.hpp"

using namespace tipflow;
using namespace tipflow::perception_test;

namespace {

std::string chain_graph(const std::filesystem::path& dir, int frames, const std::string& extra_tip = "") {
  return "components:\n"
         "  camera: {type: camera, params: {backend: sim, tool: bottle, background: none, noise: 1.0, max_frames: " +
         std::to_string(frames) + "}}\n"
         "  edges: {type: edge_motion}\n"
         "  tip: {type: tip_voter, params: {top_k: 3" + extra_tip + "}}\n"
         "  dets: {type: probe_detection_log, params: {path: " + (dir / "dets.txt").string() + "}}\n"
         "  poses: {type: probe_pose_log, params: {path: " + (dir / "poses.txt").string() + "}}\n"
         "connections: [camera.image -> edges.image, camera.pose -> edges.hand_pose, edges.edges -> tip.edges,\n"
         "              camera.pose -> tip.pose, tip.detection -> dets.detection, camera.pose -> poses.pose]\n";
}

Eigen::Vector2d project(const std::vector<double>& pose_row, const Eigen::Vector3d& p_hand) {
  Eigen::Matrix4d T;
  for (int e = 0; e < 16; ++e) T(e / 4, e % 4) = pose_row[2 + e];
  const Eigen::Vector3d p = (T * p_hand.homogeneous()).head<3>();
  return {525.0 * p.x() / p.z() + 319.5, 525.0 * p.y() / p.z() + 239.5};
}

}  // namespace

TEST_CASE("camera sim: one image and one pose per tick, same stamp, the sweep moves the hand") {
  const auto dir = temp_dir("camera_sim");
  const std::string g = "components:\n"
                        "  camera: {type: camera, params: {backend: sim, background: none, max_frames: 4, rate_hz: 10}}\n"
                        "  poses: {type: probe_pose_log, params: {path: " + (dir / "poses.txt").string() + "}}\n"
                        "connections: [camera.pose -> poses.pose]\n";
  const RunResult r = run(g);
  REQUIRE(r.exit_code == 0);
  const auto rows = read_rows(dir / "poses.txt");
  REQUIRE(rows.size() == 4);
  CHECK(rows[1][0] == Approx(1e8));  // stamp [ns]: 10 Hz on the simulated clock
  CHECK(std::abs(rows[3][2 + 3] - rows[0][2 + 3]) + std::abs(rows[3][2 + 7] - rows[0][2 + 7]) > 1e-4);
}

TEST_CASE("camera: clear errors for a missing sequence, a missing video file and a bad tool") {
  const RunResult s = run("components:\n  c: {type: camera, params: {backend: sequence, path: /nonexistent/seq}}\n");
  CHECK(s.exit_code != 0);
  CHECK_THAT(s.reason, Catch::Contains("/nonexistent/seq"));
  const RunResult v = run("components:\n  c: {type: camera, params: {backend: video, path: /nonexistent/v.avi}}\n");
  CHECK(v.exit_code != 0);
  CHECK_THAT(v.reason, Catch::Contains("/nonexistent/v.avi"));
  const RunResult t = run("components:\n  c: {type: camera, params: {backend: sim, tool: spoon, background: none}}\n");
  CHECK(t.exit_code != 0);
  CHECK_THAT(t.reason, Catch::Contains("spoon"));
}

TEST_CASE("detector chain: one detection per frame, and swapping the detector is one --set") {
  const auto dir = temp_dir("swap");
  REQUIRE(run(chain_graph(dir, 6)).exit_code == 0);
  const auto voter = read_rows(dir / "dets.txt");
  REQUIRE(voter.size() == 6);
  CHECK(voter[0][2] == 0);  // the first frame has no motion yet: an empty detection, still published
  for (std::size_t i = 1; i < voter.size(); ++i) {
    REQUIRE(voter[i][2] >= 1);
    CHECK(voter[i][5] > 0);  // the voter's scale
  }
  LoadOptions lo;
  lo.sets = {"tip.type=edge_max_detector"};
  REQUIRE(run(chain_graph(dir, 6), lo).exit_code == 0);
  const auto edge_max = read_rows(dir / "dets.txt");
  REQUIRE(edge_max.size() == 6);
  for (std::size_t i = 1; i < edge_max.size(); ++i) {
    REQUIRE(edge_max[i][2] >= 1);
    CHECK(edge_max[i][5] < 0);  // no notion of scale
  }
}

TEST_CASE("re-detection: a valid estimate confines both detectors' candidates near its projection") {
  const Eigen::Vector3d tip(0.0, 0.0, 0.21);  // the bottle's tip in {H}
  for (const std::string type : {"tip_voter", "edge_max_detector"}) {
    const auto dir = temp_dir("prior_" + type);
    std::string g = chain_graph(dir, 8, ", prior_radius: 12");
    g.replace(g.find("  camera:"), 0,
              "  est: {type: probe_estimate_source, params: {tip_hand: [0, 0, 0.21], rate_hz: 100}}\n");
    g.replace(g.find("connections: ["), 14, "connections: [est.estimate -> tip.estimate, ");
    LoadOptions lo;
    lo.sets = {"tip.type=" + type};
    REQUIRE(run(g, lo).exit_code == 0);
    const auto dets = read_rows(dir / "dets.txt");
    const auto poses = read_rows(dir / "poses.txt");
    REQUIRE(dets.size() == 8);
    int with_candidates = 0;
    for (std::size_t i = 1; i < dets.size(); ++i) {
      const Eigen::Vector2d predicted = project(poses[i], tip);
      for (int k = 0; k < dets[i][2]; ++k) {
        CAPTURE(type, i, k);
        CHECK((Eigen::Vector2d(dets[i][3 + 4 * k], dets[i][4 + 4 * k]) - predicted).norm() <= 12.0 + 0.05);  // the pose log has 6 digits
      }
      with_candidates += dets[i][2] > 0;
    }
    CHECK(with_candidates >= 5);
  }
}

TEST_CASE("tip_voter: a calibration made for other radii is refused with the reason") {
  const auto dir = temp_dir("bad_cal");
  const std::string cal = std::string(TIPFLOW_SOURCE_DIR) + "/components/tip_voter/data/default_calibration.yaml";
  const RunResult r = run(chain_graph(dir, 2, ", r_min: 5, calibration: " + cal));
  CHECK(r.exit_code != 0);
  CHECK_THAT(r.reason, Catch::Contains("tip_voter"));
}
