// The estimator component in deterministic graphs: synthetic detections of a
// known tip, paired with their hand poses, give back that tip.
#include <catch2/catch.hpp>

#include "graph_run.hpp"
#include "tipflow/sequence_io/estimate.hpp"

using namespace tipflow;
using namespace tipflow::component_test;

namespace {

std::string estimator_graph(const std::filesystem::path& dir, int count, const std::string& views,
                            const std::string& est) {
  return "components:\n"
         "  views: {type: probe_view_source, params: {count: " + std::to_string(count) +
         (views.empty() ? "" : ", " + views) + "}}\n"
         "  est: {type: estimator, params: {out: " + (dir / "estimate.yaml").string() +
         (est.empty() ? "" : ", " + est) + "}}\n"
         "  log: {type: probe_estimate_log, params: {path: " + (dir / "log.txt").string() + "}}\n"
         "connections: [views.detection -> est.detection, views.hand_pose -> est.hand_pose, est.estimate -> log.estimate]\n";
}

Eigen::Vector3d tip_of(const std::vector<double>& row) { return {row[5], row[6], row[7]}; }

}  // namespace

TEST_CASE("estimator (batch): recovers the tip after `samples` frames, once") {
  const auto dir = temp_dir("estimator_batch");
  const Eigen::Vector3d truth(0.02, -0.01, 0.22);
  const RunResult r = run(estimator_graph(dir, 150, "tip_hand: [0.02, -0.01, 0.22], outlier_fraction: 0.2",
                                          "samples: 120"));
  REQUIRE(r.exit_code == 0);
  const auto log = read_rows(dir / "log.txt");
  REQUIRE(log.size() == 1);
  CHECK(log[0][0] == Approx(119 / 15.0 * 1e9).margin(1));  // stamped with the 120th frame
  CHECK(log[0][1] == 1);
  CHECK(log[0][3] == 120);
  CHECK(log[0][2] >= 85);  // about 20 % of the frames lead with an outlier
  CHECK((tip_of(log[0]) - truth).norm() < 0.005);
  const auto file = sequence_io::read_estimate(dir / "estimate.yaml");
  CHECK((file.tip_hand - tip_of(log[0])).norm() < 1e-12);
}

TEST_CASE("estimator (batch, passes: 2): a second estimate from the next `samples` frames alone, then no more") {
  const auto dir = temp_dir("estimator_passes");
  const Eigen::Vector3d truth(0.02, -0.01, 0.22);
  const RunResult r = run(estimator_graph(dir, 300, "tip_hand: [0.02, -0.01, 0.22], outlier_fraction: 0.2",
                                          "samples: 120, passes: 2"));
  REQUIRE(r.exit_code == 0);
  const auto log = read_rows(dir / "log.txt");
  REQUIRE(log.size() == 2);
  CHECK(log[0][0] == Approx(119 / 15.0 * 1e9).margin(1));
  CHECK(log[1][0] == Approx(239 / 15.0 * 1e9).margin(1));  // the 240th frame: none after it
  for (const auto& row : log) {
    CHECK(row[1] == 1);
    CHECK(row[3] == 120);  // its own batch only
    CHECK((tip_of(row) - truth).norm() < 0.005);
  }
}

TEST_CASE("estimator (batch): a second detector's clearly more distal estimate wins, a nearer one does not") {
  const auto dir = temp_dir("estimator_alt");
  // Same poses in both sources (same count); the main detector sees a handle,
  // the second the blade's end 13 cm farther out (or, second case, 1 cm).
  for (const double alt_z : {0.20, 0.08}) {
    const std::string g =
        "components:\n"
        "  views: {type: probe_view_source, params: {count: 100, tip_hand: [0, 0, 0.07]}}\n"
        "  alt: {type: probe_view_source, params: {count: 100, seed: 9, tip_hand: [0, 0, " + std::to_string(alt_z) + "]}}\n"
        "  est: {type: estimator, params: {samples: 100}}\n"
        "  log: {type: probe_estimate_log, params: {path: " + (dir / "log.txt").string() + "}}\n"
        "connections: [views.detection -> est.detection, views.hand_pose -> est.hand_pose,\n"
        "              alt.detection -> est.detection_alt, est.estimate -> log.estimate]\n";
    REQUIRE(run(g).exit_code == 0);
    const auto log = read_rows(dir / "log.txt");
    REQUIRE(log.size() == 1);
    CAPTURE(alt_z);
    CHECK(log[0][1] == 1);
    const double expect = alt_z > 0.07 + 0.03 ? alt_z : 0.07;
    CHECK((tip_of(log[0]) - Eigen::Vector3d(0, 0, expect)).norm() < 0.005);
  }
}

TEST_CASE("estimator (batch): a stream that ends early is estimated on stop, into the file") {
  const auto dir = temp_dir("estimator_stop");
  REQUIRE(run(estimator_graph(dir, 40, "", "samples: 200")).exit_code == 0);
  CHECK(read_rows(dir / "log.txt").empty());
  const auto file = sequence_io::read_estimate(dir / "estimate.yaml");
  CHECK(file.detections_total == 40);
  CHECK((file.tip_hand - Eigen::Vector3d(0, 0, 0.2)).norm() < 0.005);
}

TEST_CASE("estimator (batch): too few usable frames publish an invalid estimate naming why") {
  const auto dir = temp_dir("estimator_few");
  REQUIRE(run(estimator_graph(dir, 6, "outlier_fraction: 1.0, noise_px: 200", "samples: 6, min_detections: 6")).exit_code == 0);
  const auto log = read_rows(dir / "log.txt");
  REQUIRE(log.size() == 1);
  CHECK(log[0][1] == 0);
  CHECK_FALSE(std::filesystem::exists(dir / "estimate.yaml"));
}

TEST_CASE("estimator (online): publishes every publish_every frames and converges") {
  const auto dir = temp_dir("estimator_online");
  REQUIRE(run(estimator_graph(dir, 100, "noise_px: 1.5", "mode: online, publish_every: 25")).exit_code == 0);
  const auto log = read_rows(dir / "log.txt");
  REQUIRE(log.size() == 4);
  for (std::size_t k = 0; k < log.size(); ++k) {
    CHECK(log[k][1] == 1);
    CHECK(log[k][3] == 25 * (k + 1));
  }
  CHECK((tip_of(log.back()) - Eigen::Vector3d(0, 0, 0.2)).norm() < 0.004);
}

TEST_CASE("estimator: bad parameters are refused by name") {
  const auto dir = temp_dir("estimator_bad");
  SECTION("K of the wrong size") {
    const RunResult r = run(estimator_graph(dir, 5, "", "K: [1, 2, 3]"));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.reason, Catch::Contains("'K' needs 9 numbers"));
  }
  SECTION("a robot file that does not exist") {
    const RunResult r = run(estimator_graph(dir, 5, "", "robot_yaml: /nonexistent/robot.yaml"));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.reason, Catch::Contains("/nonexistent/robot.yaml"));
  }
  SECTION("an unknown mode fails validation") {
    CHECK_THROWS_AS(resolve(estimator_graph(dir, 5, "", "mode: sometimes")), GraphError);
  }
}
