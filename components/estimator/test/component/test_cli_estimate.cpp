// `tipflow estimate` end to end: the built command on a synthetic sequence
// and on the shared sample, whose labelled tips (read here, by the test, never
// by the command) serve as hand-labelled detections; and its error cases.
#include <catch2/catch.hpp>

#include <fstream>
#include <random>

#include <Eigen/Geometry>

#include "tipflow/testing/cli_run.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"

namespace sio = tipflow::sequence_io;
namespace fs = std::filesystem;

namespace {

using Outcome = tipflow::testing::CliResult;
using tipflow::testing::run_tipflow;

fs::path fresh_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / "tipflow_cli_estimate" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A hand turning 0.55 m before a 320x240 camera, frame i of n.
Eigen::Matrix4d turning_pose(int i, int n) {
  const double s = 2.0 * M_PI * i / n;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.03 * std::sin(s), 0.02 * std::cos(s), 0.55);
  T.linear() = (Eigen::AngleAxisd(M_PI + 0.5 * std::sin(s), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.6 * std::sin(2 * s), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(-1.2 + 0.4 * std::cos(s), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T.matrix();
}

const Eigen::Vector3d kSynthTip(0.01, 0.0, 0.18);

// 60 frames written with the sequence_io writer, truth included (the command
// must ignore it), and detections: the tip with 1 px noise, an outlier ahead
// of it in every fifth frame.
fs::path synthetic_sequence(const fs::path& dir, fs::path& csv) {
  sio::CameraInfo cam{320, 240, (Eigen::Matrix3d() << 262.5, 0, 159.5, 0, 262.5, 119.5, 0, 0, 1).finished()};
  sio::SequenceWriter w(dir / "seq", cam);
  std::vector<sio::FrameDetections> dets;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = 60;
  for (int i = 0; i < n; ++i) {
    sio::Frame f;
    f.t = 0.1 * i;
    f.T_cam_hand = turning_pose(i, n);
    w.add(f, cv::Mat(240, 320, CV_8UC1, cv::Scalar(40)));
    const Eigen::Vector3d p = (f.T_cam_hand * kSynthTip.homogeneous()).head<3>();
    const Eigen::Vector3d uv = cam.K * (p / p.z());
    sio::FrameDetections fd{i, {}};
    if (i % 5 == 0) fd.candidates.push_back({i, 320 * unit(rng), 240 * unit(rng), std::nullopt, 9.0});
    fd.candidates.push_back({i, uv.x() + noise(rng), uv.y() + noise(rng), std::nullopt, 5.0});
    dets.push_back(fd);
  }
  w.finish(sio::Truth{Eigen::Vector3d(0.5, 0.5, 0.5), 0.01});  // deliberately wrong: must not be read
  csv = dir / "detections.csv";
  sio::write_detections(csv, dets);
  return dir / "seq";
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("tipflow estimate: a synthetic sequence gives back its tip") {
  const auto dir = fresh_dir("synthetic");
  fs::path csv;
  const fs::path seq = synthetic_sequence(dir, csv);
  const Outcome o = run_tipflow("estimate " + seq.string() + " --detections " + csv.string() + " --out " +
                            (dir / "estimate.yaml").string());
  INFO(o.output);
  REQUIRE(o.exit_code == 0);
  const sio::EstimateFile e = sio::read_estimate(dir / "estimate.yaml");
  CHECK((e.tip_hand - kSynthTip).norm() < 0.003);
  CHECK(e.detections_total == 60);
  CHECK(e.detections_used >= 58);
  CHECK(e.reprojection_rms_px < 2.0);
  REQUIRE(e.covariance);
  CHECK(e.covariance->determinant() > 0);
}

TEST_CASE("tipflow estimate: the shared brush sample's labelled tips give its truth tip within a few mm") {
  const fs::path sample = TIPFLOW_SAMPLE_DIR;
  sio::ReadOptions with_truth;
  with_truth.load_truth = true;
  const sio::Sequence truth = sio::read_sequence(sample, with_truth);
  REQUIRE(truth.truth.tip_hand);
  std::vector<sio::FrameDetections> labels;
  for (std::size_t i = 0; i < truth.frames.size(); ++i) {
    const auto& f = truth.frames[i];
    if (!f.truth_tip_px) continue;
    const int k = static_cast<int>(i);
    labels.push_back({k, {{k, f.truth_tip_px->x(), f.truth_tip_px->y(), f.truth_tip_radius_px, 1.0}}});
  }
  REQUIRE(labels.size() >= 50);
  const auto dir = fresh_dir("sample");
  sio::write_detections(dir / "labels.csv", labels);
  const Outcome o = run_tipflow("estimate " + sample.string() + " --detections " + (dir / "labels.csv").string() +
                            " --out " + (dir / "estimate.yaml").string());
  INFO(o.output);
  REQUIRE(o.exit_code == 0);
  const sio::EstimateFile e = sio::read_estimate(dir / "estimate.yaml");
  CHECK((e.tip_hand - *truth.truth.tip_hand).norm() < 0.004);
  CHECK(e.detections_used == static_cast<int>(labels.size()));
}

TEST_CASE("tipflow estimate: bad detections files are named by line, and nothing is written") {
  const auto dir = fresh_dir("bad_csv");
  fs::path csv;
  const fs::path seq = synthetic_sequence(dir, csv);
  const fs::path out = dir / "estimate.yaml";
  const auto run_with = [&](const std::string& text) {
    write_text(dir / "bad.csv", text);
    return run_tipflow("estimate " + seq.string() + " --detections " + (dir / "bad.csv").string() + " --out " + out.string());
  };
  SECTION("a value that is not a number") {
    const Outcome o = run_with("frame,u,v,scale_px,score\n0,10,20,,1\n1,abc,20,,1\n");
    CHECK(o.exit_code == 1);
    CHECK_THAT(o.output, Catch::Contains("bad.csv:3"));
    CHECK_THAT(o.output, Catch::Contains("'u'"));
  }
  SECTION("a frame the sequence lacks") {
    const Outcome o = run_with("frame,u,v,scale_px,score\n0,10,20,,1\n60,11,20,,1\n");
    CHECK(o.exit_code == 1);
    CHECK_THAT(o.output, Catch::Contains("bad.csv:3"));
    CHECK_THAT(o.output, Catch::Contains("frame"));
  }
  SECTION("too few detections for an estimate") {
    const Outcome o = run_with("frame,u,v,scale_px,score\n0,10,20,,1\n1,11,20,,1\n2,12,20,,1\n");
    CHECK(o.exit_code == 1);
    CHECK_THAT(o.output, Catch::Contains("no estimate written"));
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("tipflow estimate: an optimum on the prior's boundary is warned about, on stderr and in the file") {
  const auto dir = fresh_dir("boundary");
  fs::path csv;
  const fs::path seq = synthetic_sequence(dir, csv);
  // A body sphere swallowing the true tip: the best the prior allows is on its surface.
  write_text(dir / "robot.yaml", "body:\n  - {name: blob, frame: hand, shape: sphere, center: [0.01, 0, 0.18], radius: 0.02}\n");
  const Outcome o = run_tipflow("estimate " + seq.string() + " --detections " + csv.string() + " --out " +
                            (dir / "estimate.yaml").string() + " --robot-yaml " + (dir / "robot.yaml").string());
  INFO(o.output);
  REQUIRE(o.exit_code == 0);
  CHECK_THAT(o.output, Catch::Contains("boundary"));
  const sio::EstimateFile e = sio::read_estimate(dir / "estimate.yaml");
  REQUIRE_FALSE(e.notes.empty());
  CHECK_THAT(e.notes.front(), Catch::Contains("boundary"));
  CHECK((e.tip_hand - kSynthTip).norm() > 0.015);
}

TEST_CASE("tipflow estimate: missing inputs and --help") {
  const auto dir = fresh_dir("misc");
  const Outcome missing = run_tipflow("estimate " + (dir / "nothing").string() + " --detections x.csv --out " +
                                  (dir / "e.yaml").string());
  CHECK(missing.exit_code == 1);
  CHECK_THAT(missing.output, Catch::Contains("sequence.yaml"));
  const Outcome help = run_tipflow("estimate --help");
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.output, Catch::Contains("--robot-yaml"));
  CHECK_THAT(help.output, Catch::Contains("--detections"));
  CHECK(run_tipflow("estimate " + (dir / "nothing").string()).exit_code == 1);  // --detections is required
}
