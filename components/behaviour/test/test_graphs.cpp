// The repository's simulation graphs, run deterministically through the
// executor with the real components: the exploration writes a valid sequence
// for every simulated tool, and the demo goes through all its phases.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/graph.hpp"
#include "tipflow/sequence_io/estimate.hpp"
#include "tipflow/sequence_io/sequence.hpp"
#include "tipflow/testing/cli_run.hpp"
#include "tipflow/testing/graph_run.hpp"

namespace fs = std::filesystem;
using namespace tipflow;

namespace {

const Registry& components() {
  static Registry r = [] {
    Registry reg;
    reg.load_plugins({fs::path(TIPFLOW_BINARY_DIR) / "lib/tipflow"});
    return reg;
  }();
  return r;
}

RunResult run(const std::string& graph, LoadOptions opts) {
  auto g = resolve_graph(load_graph(fs::path(TIPFLOW_SOURCE_DIR) / "graphs" / graph, opts), components());
  RunOptions ro;
  ro.deterministic = true;
  return Executor(g, components(), ro).run();
}

}  // namespace

TEST_CASE("sim_explore writes a valid sequence with truth for every tool") {
  for (const char* tool : {"bottle", "cup", "brush", "screwdriver", "marker"}) {
    INFO("tool " << tool);
    const fs::path out = fs::temp_directory_path() / "tipflow_sim_explore" / tool;
    fs::remove_all(out);
    LoadOptions o;
    o.args = {std::string("tool=") + tool, "out=" + out.string(), "frames=25"};
    const RunResult r = run("sim_explore.yaml", o);
    REQUIRE(r.exit_code == 0);
    const auto seq = sequence_io::read_sequence(out, {.load_truth = true});
    CHECK(seq.frames.size() == 25);
    REQUIRE(seq.truth.tip_hand.has_value());
    CHECK(seq.truth.tip_hand->norm() > 0.05);  // the tool's tip, away from the palm
    int labelled = 0;
    for (const auto& f : seq.frames) labelled += f.truth_tip_px.has_value();
    CHECK(labelled >= 20);
  }
}

TEST_CASE("sim_demo runs through all its phases and reports") {
  const fs::path report = fs::temp_directory_path() / "tipflow_sim_demo_test";
  fs::remove_all(report);
  LoadOptions o;
  o.args = {"tool=bottle", "report=" + report.string()};
  o.sets = {"behaviour.servo_duration=6", "behaviour.target_hold=5", "behaviour.target_circle_px=0"};
  const RunResult r = run("sim_demo.yaml", o);
  INFO(r.reason);
  REQUIRE(r.exit_code == 0);
  CHECK(r.reason.find("experiment complete") != std::string::npos);
  const YAML::Node y = YAML::LoadFile((report / "report_bottle.yaml").string());
  // The estimate lands near the bottle's mouth and the servo brings the
  // predicted tip close to the target.
  CHECK(y["estimate_error_mm"].as<double>() < 30.0);
  CHECK(y["servo_predicted_px"].as<double>() < 10.0);
  CHECK(fs::exists(report / "fig11_bottle.png"));
  CHECK(fs::exists(report / "servo_error_bottle.png"));
}

TEST_CASE("sim_demo on the cup: the live estimator finds the rim and puts the tip within 5 mm") {
  // The live voter's first candidates on the cup sit at r_min, so the
  // estimator tries the rim from its ladder of radii (rim_radii); without the
  // rim the estimate is the voter's disc on the cup's body, 48 mm off.
  const fs::path report = fs::temp_directory_path() / "tipflow_sim_demo_cup";
  fs::remove_all(report);
  LoadOptions o;
  o.args = {"tool=cup", "report=" + report.string()};
  o.sets = {"behaviour.servo_duration=1", "behaviour.target_circle_px=0"};
  const RunResult r = run("sim_demo.yaml", o);
  INFO(r.reason);
  REQUIRE(r.exit_code == 0);
  const YAML::Node with = YAML::LoadFile((report / "report_cup.yaml").string());
  CHECK(with["estimate_error_mm"].as<double>() < 5.0);
  o.sets.push_back("estimator.end_rim=false");
  REQUIRE(run("sim_demo.yaml", o).exit_code == 0);
  const YAML::Node without = YAML::LoadFile((report / "report_cup.yaml").string());
  CHECK(without["estimate_error_mm"].as<double>() > 20.0);
}

TEST_CASE("sim_demo on the screwdriver: the second sweep, detecting near the first estimate, puts the tip within 3 mm") {
  // A sharp tip is a poor disc for the voter: from the first sweep's
  // detections alone the estimate is 9.6 mm off. The second sweep's
  // detectors, given that estimate, look near the tip it predicts.
  const fs::path report = fs::temp_directory_path() / "tipflow_sim_demo_sweeps";
  fs::remove_all(report);
  LoadOptions o;
  o.args = {"tool=screwdriver", "report=" + report.string()};
  o.sets = {"behaviour.servo_duration=1", "behaviour.target_circle_px=0"};
  REQUIRE(run("sim_demo.yaml", o).exit_code == 0);
  const double two = YAML::LoadFile((report / "report_screwdriver.yaml").string())["estimate_error_mm"].as<double>();
  o.sets.push_back("behaviour.sweeps=1");
  o.sets.push_back("estimator.passes=1");
  REQUIRE(run("sim_demo.yaml", o).exit_code == 0);
  const double one = YAML::LoadFile((report / "report_screwdriver.yaml").string())["estimate_error_mm"].as<double>();
  CHECK(two < 3.0);
  CHECK(one > 5.0);
}

TEST_CASE("a 320x240 exploration of the bottle: robust detect and estimate within 10 mm of the tip") {
  // Seed 91, with the eval's calibration bias and jitter. In the voter's
  // first pass a point 11 cm beside the bottle, where clutter candidates of
  // 79 frames line up, lay 3 mm farther from the hand than the mouth's
  // optimum (129 frames, over twice its posterior). While the most distal
  // well-supported optimum always won, re-detection followed it and the
  // estimate came out 114 mm off; with the distal tolerance it is 4.7 mm.
  const fs::path dir = testing::fresh_temp_dir("tipflow_graph_tests", "bottle_320");
  LoadOptions o;
  o.args = {"tool=bottle", "seed=91", "calib_deg=0.5", "jitter_deg=0.2", "out=" + (dir / "seq").string()};
  o.sets = {"camera.width=320", "camera.height=240"};
  REQUIRE(run("sim_explore.yaml", o).exit_code == 0);
  const std::string seq = (dir / "seq").string(), csv = (dir / "d.csv").string(), est = (dir / "e.yaml").string();
  const auto detect = testing::run_tipflow("detect " + seq + " --out " + csv + " --progress off");
  INFO(detect.output);
  REQUIRE(detect.exit_code == 0);
  const auto estimate = testing::run_tipflow("estimate " + seq + " --detections " + csv + " --out " + est);
  INFO(estimate.output);
  REQUIRE(estimate.exit_code == 0);
  const auto truth = sequence_io::read_sequence(dir / "seq", {.load_truth = true}).truth.tip_hand;
  REQUIRE(truth.has_value());
  const double error = (sequence_io::read_estimate(est).tip_hand - *truth).norm();
  CAPTURE(error);
  CHECK(error < 0.010);
}
