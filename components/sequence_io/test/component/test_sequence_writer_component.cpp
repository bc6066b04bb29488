// sequence_writer in deterministic graphs: what it writes is a valid sequence
// with the frames, poses, joints and truth that flowed through the graph.
#include <catch2/catch.hpp>

#include "graph_run.hpp"
#include "tipflow/sequence_io/sequence.hpp"

using namespace tipflow;
using namespace tipflow::component_test;

namespace {

std::string writer_graph(const std::filesystem::path& dir, int count, const std::string& writer_params) {
  return "components:\n"
         "  frames: {type: probe_frame_source, params: {count: " + std::to_string(count) + "}}\n"
         "  writer: {type: sequence_writer, params: {out: " + (dir / "seq").string() +
         (writer_params.empty() ? "" : ", " + writer_params) + "}}\n"
         "  poses: {type: probe_pose_log, params: {path: " + (dir / "poses.txt").string() + "}}\n"
         "connections: [frames.image -> writer.image, frames.hand_pose -> writer.hand_pose, "
         "frames.hand_pose -> poses.pose]\n";
}

Eigen::Matrix4d logged_pose(const std::vector<double>& row) {
  Eigen::Matrix4d T;
  for (int e = 0; e < 16; ++e) T(e / 4, e % 4) = row[2 + e];
  return T;
}

}  // namespace

TEST_CASE("sequence_writer: the graph's frames become a sequence read_sequence accepts") {
  const auto dir = temp_dir("writer_basic");
  const RunResult r = run(writer_graph(dir, 9, ""));
  REQUIRE(r.exit_code == 0);
  const sequence_io::Sequence seq = sequence_io::read_sequence(dir / "seq");
  REQUIRE(seq.frames.size() == 9);
  CHECK(seq.camera.width == 640);
  CHECK(seq.camera.K(0, 0) == 525.0);
  CHECK(seq.camera.K(1, 2) == 239.5);
  const auto poses = read_rows(dir / "poses.txt");
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    CHECK(seq.frames[i].t == Approx(i / 15.0).margin(1e-9));
    CHECK(seq.frames[i].T_cam_hand.isApprox(logged_pose(poses[i]), 1e-15));
    CHECK(seq.frames[i].joints.empty());
    CHECK(seq.load_image(i).at<std::uint8_t>(100, 100) == i);  // the probe's frame index
  }
}

TEST_CASE("sequence_writer: truth parameters give the truth block and per-frame projections") {
  const auto dir = temp_dir("writer_truth");
  REQUIRE(run(writer_graph(dir, 5, "truth_tip_hand: [0.01, -0.02, 0.2], truth_tip_radius: 0.015")).exit_code == 0);
  sequence_io::ReadOptions with_truth;
  with_truth.load_truth = true;
  const auto seq = sequence_io::read_sequence(dir / "seq", with_truth);
  REQUIRE(seq.truth.tip_hand);
  CHECK(seq.truth.tip_hand->isApprox(Eigen::Vector3d(0.01, -0.02, 0.2)));
  CHECK(*seq.truth.tip_radius == 0.015);
  for (const auto& f : seq.frames) {
    const Eigen::Vector3d p = (f.T_cam_hand * Eigen::Vector4d(0.01, -0.02, 0.2, 1)).head<3>();
    REQUIRE(f.truth_tip_px);
    CHECK((*f.truth_tip_px - (seq.camera.K * p / p.z()).head<2>()).norm() < 1e-9);
    CHECK(*f.truth_tip_radius_px == Approx(525 * 0.015 / p.z()));
  }
  // Without load_truth the reader hides it.
  CHECK_FALSE(sequence_io::read_sequence(dir / "seq").frames[0].truth_tip_px);
}

TEST_CASE("sequence_writer: a connected truth stream gives each frame's truth pixel and the sequence truth") {
  const auto dir = temp_dir("writer_truth_stream");
  std::string g = writer_graph(dir, 8, "");
  g.replace(g.find("connections: ["), 14, "connections: [frames.truth -> writer.truth, ");
  REQUIRE(run(g).exit_code == 0);
  sequence_io::ReadOptions with_truth;
  with_truth.load_truth = true;
  const auto seq = sequence_io::read_sequence(dir / "seq", with_truth);
  REQUIRE(seq.truth.tip_hand);
  CHECK(seq.truth.tip_hand->isApprox(Eigen::Vector3d(0.01, -0.02, 0.2)));
  CHECK(*seq.truth.tip_radius == 0.015);
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const auto& f = seq.frames[i];
    CHECK(static_cast<bool>(f.truth_tip_px) == (i % 4 != 3));  // the probe hides every 4th tip
    if (!f.truth_tip_px) continue;
    const Eigen::Vector3d p = (f.T_cam_hand * Eigen::Vector4d(0.01, -0.02, 0.2, 1)).head<3>();
    CHECK((*f.truth_tip_px - (seq.camera.K * p / p.z()).head<2>()).norm() < 1e-9);
  }
}

TEST_CASE("sequence_writer: max_frames finishes the sequence and stops the graph, and joints come from the HAL") {
  const auto dir = temp_dir("writer_max");
  std::string g = writer_graph(dir, 30, "max_frames: 6");
  g.replace(g.find("connections: ["), 14,
            "  hal: {type: sea_hal}\nconnections: [hal.state -> writer.joints, ");
  const RunResult r = run(g);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.reason, Catch::Contains("wrote 6 frames"));
  const auto seq = sequence_io::read_sequence(dir / "seq");
  REQUIRE(seq.frames.size() == 6);
  // The frame at t = 0 may run before the HAL's first state; every later one has it.
  for (std::size_t i = 1; i < seq.frames.size(); ++i) {
    REQUIRE(seq.frames[i].joints.size() == 6);
    CHECK(seq.frames[i].joints[3] == Approx(-1.54).margin(0.01));  // the HAL holds Domo's home elbow
  }
}

TEST_CASE("sequence_writer: bad parameters are refused by name") {
  const auto dir = temp_dir("writer_bad");
  SECTION("no output directory") {
    const std::string g = "components:\n  frames: {type: probe_frame_source}\n  writer: {type: sequence_writer}\n"
        "connections: [frames.image -> writer.image, frames.hand_pose -> writer.hand_pose]\n";
    const RunResult r = run(g);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.reason, Catch::Contains("parameter 'out'"));
  }
  SECTION("a truth tip of two numbers") {
    const RunResult r = run(writer_graph(dir, 2, "truth_tip_hand: [0.1, 0.2]"));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.reason, Catch::Contains("'truth_tip_hand' needs 3 numbers"));
    CHECK_FALSE(std::filesystem::exists(dir / "seq" / "sequence.yaml"));
  }
}
