// The components as a user meets them: `tipflow run` on a graph file, and
// `tipflow plugins` describing each type.
#include <catch2/catch.hpp>

#include <fstream>

#include "tipflow/sequence_io/sequence.hpp"
#include "tipflow/testing/cli_run.hpp"

namespace fs = std::filesystem;

using tipflow::testing::run_tipflow;  // a CliResult: [exit code, output]

TEST_CASE("tipflow run: the simulated camera recorded by sequence_writer gives a valid sequence") {
  const fs::path dir = fs::temp_directory_path() / "tipflow_run_cli" / "record";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "record.yaml") << "name: record\n"
                                        "components:\n"
                                        "  camera: {type: camera, params: {backend: sim, max_frames: 4, width: 320, height: 240}}\n"
                                        "  writer: {type: sequence_writer, params: {out: " + (dir / "seq").string() +
                                            ", truth_tip_hand: [0, 0, 0.2]}}\n"
                                        "connections: [camera.image -> writer.image, camera.pose -> writer.hand_pose]\n";
  const auto [code, out] = run_tipflow("run " + (dir / "record.yaml").string() + " --deterministic");
  INFO(out);
  REQUIRE(code == 0);
  CHECK_THAT(out, Catch::Contains("wrote 4 frames"));
  tipflow::sequence_io::ReadOptions with_truth;
  with_truth.load_truth = true;
  const auto seq = tipflow::sequence_io::read_sequence(dir / "seq", with_truth);
  CHECK(seq.frames.size() == 4);
  CHECK(seq.camera.width == 320);
  REQUIRE(seq.truth.tip_hand);
  CHECK(seq.frames[1].truth_tip_px);
}

TEST_CASE("tipflow plugins describes each component type of this work") {
  for (const std::string type : {"sea_hal", "sequence_writer", "estimator", "controller", "image_target"}) {
    const auto [code, out] = run_tipflow("plugins " + type);
    INFO(out);
    CHECK(code == 0);
    CHECK_THAT(out, Catch::StartsWith(type));
    CHECK_THAT(out, Catch::Contains("parameters:"));
  }
}
