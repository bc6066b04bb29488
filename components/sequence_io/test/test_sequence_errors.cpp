#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"
#include "tipflow/sequence_io/sequence.hpp"

using namespace tipflow::sequence_io;
using namespace tipflow::sequence_io::test;
using Catch::Matchers::Contains;

namespace {

// Reads `dir` expecting a SequenceError whose message contains every part.
SequenceError read_error(const std::filesystem::path& dir,
                         const std::vector<std::string>& parts, ReadOptions options = {}) {
  try {
    read_sequence(dir, options);
  } catch (const SequenceError& e) {
    INFO(e.what());
    for (const std::string& part : parts) CHECK_THAT(e.what(), Contains(part));
    return e;
  }
  FAIL("read_sequence accepted a malformed sequence");
  throw std::logic_error("unreachable");
}

// A sequence whose YAML is the valid one with `from` replaced by `to`;
// expects an error naming sequence.yaml, `frame` (if any) and `key`, at the
// line of `line_needle` in the modified text.
void expect_yaml_error(const std::string& from, const std::string& to,
                       std::optional<int> frame, const std::string& key,
                       const std::string& line_needle) {
  TempDir dir;
  const std::string yaml = replace_once(kValidYaml, from, to);
  write_small_sequence(dir.path(), yaml);
  std::vector<std::string> parts{(dir.path() / "sequence.yaml").string(), "key '" + key};
  if (frame) parts.push_back("frame " + std::to_string(*frame) + ":");
  const SequenceError e = read_error(dir.path(), parts);
  CHECK(e.where().frame == (frame ? std::optional<std::size_t>(*frame) : std::nullopt));
  CHECK(e.where().line == line_of(yaml, line_needle));
  CHECK_THAT(e.what(), Contains("sequence.yaml:" + std::to_string(line_of(yaml, line_needle)) + ":"));
}

}  // namespace

TEST_CASE("the valid test sequence reads, ignoring unknown keys", "[errors]") {
  TempDir dir;
  write_small_sequence(dir.path());
  const Sequence seq = read_sequence(dir.path());
  CHECK(seq.frames.size() == 3);
  CHECK(seq.frames[2].t == 0.25);
  CHECK(seq.frames[0].joints == std::vector<double>{0.1, 0.2});
  CHECK(seq.frames[1].joints.empty());
}

TEST_CASE("format key: missing or wrong", "[errors]") {
  expect_yaml_error("format: tipflow-sequence/1\n", "", std::nullopt, "format", "camera:");
  expect_yaml_error("tipflow-sequence/1", "tipflow-sequence/2", std::nullopt, "format", "format:");
}

TEST_CASE("camera keys: missing, wrong count, non-numeric, not pinhole", "[errors]") {
  const std::string camera = "camera:\n  width: 16\n  height: 12\n  K: [20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]\n";
  expect_yaml_error(camera, "", std::nullopt, "camera", "format:");
  expect_yaml_error("  width: 16\n", "", std::nullopt, "camera.width", "height: 12");
  expect_yaml_error("  height: 12\n", "", std::nullopt, "camera.height", "width: 16");
  expect_yaml_error("  K: [20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]\n", "", std::nullopt, "camera.K",
                    "width: 16");
  expect_yaml_error("[20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]", "[20, 0, 7.5, 0, 20, 5.5, 0, 0]",
                    std::nullopt, "camera.K", "K: [");
  expect_yaml_error("[20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]", "[20, 0, 7.5, 0, 20, fy, 0, 0, 1]",
                    std::nullopt, "camera.K[5]", "K: [");
  expect_yaml_error("[20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]", "[20, 0, 7.5, 0, 20, 5.5, 0, 0, 2]",
                    std::nullopt, "camera.K", "K: [");
  expect_yaml_error("width: 16", "width: sixteen", std::nullopt, "camera.width", "width:");
  expect_yaml_error("width: 16", "width: -16", std::nullopt, "camera.width", "width:");
}

TEST_CASE("frames key: missing, empty, not a list, entry not a mapping", "[errors]") {
  const auto frames_at = kValidYaml.find("frames:\n");
  const auto truth_at = kValidYaml.find("truth:\n");
  const std::string frames_block = kValidYaml.substr(frames_at, truth_at - frames_at);
  expect_yaml_error(frames_block, "", std::nullopt, "frames", "format:");
  expect_yaml_error(frames_block, "frames: []\n", std::nullopt, "frames", "frames:");
  expect_yaml_error(frames_block, "frames: 3\n", std::nullopt, "frames", "frames:");
  expect_yaml_error("  - image: frames/000002.png\n    t: 0.25\n", "  - 7\n  - image: frames/000002.png\n    t: 0.25\n",
                    2, "frames", "  - 7");
}

TEST_CASE("frame keys: missing image, t or T_cam_hand", "[errors]") {
  expect_yaml_error("  - image: frames/000002.png\n    t: 0.25\n", "  - t: 0.25\n", 2, "image",
                    "  - t: 0.25");
  expect_yaml_error("    t: 0.25\n", "", 2, "t", "image: frames/000002.png");
  expect_yaml_error("    T_cam_hand: [1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, 1]\n", "",
                    2, "T_cam_hand", "image: frames/000002.png");
}

TEST_CASE("T_cam_hand: wrong count, non-numeric, non-rigid, reflection, bad last row", "[errors]") {
  const std::string good = "[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, 1]";
  auto check = [&](const std::string& bad, const std::string& key) {
    expect_yaml_error(good, bad, 2, key, "0.03,");  // only frame 2's pose has 0.03
  };
  check("[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0]", "T_cam_hand");
  check("[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, 1, 1]", "T_cam_hand");
  check("[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, one]", "T_cam_hand[15]");
  check("[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, .nan]", "T_cam_hand[15]");
  check("[1.01, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, 1]", "T_cam_hand");
  check("[1, 0.01, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, 1]", "T_cam_hand");
  check("[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, -1, 0.6, 0, 0, 0, 1]", "T_cam_hand");
  check("[1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0.1, 1]", "T_cam_hand");
}

TEST_CASE("T_cam_hand within the 1e-3 orthonormality tolerance is accepted", "[errors]") {
  TempDir dir;
  write_small_sequence(dir.path(), replace_once(kValidYaml, "[1, 0, 0, 0.03, 0, 1, 0, 0.04",
                                                "[1.0004, 0, 0, 0.03, 0, 1, 0, 0.04"));
  CHECK(read_sequence(dir.path()).frames[2].T_cam_hand(0, 0) == 1.0004);
}

TEST_CASE("t: not strictly increasing, non-numeric", "[errors]") {
  expect_yaml_error("t: 0.25", "t: 0.1", 2, "t", "t: 0.1\n    T_cam_hand: [1, 0, 0, 0.03");
  expect_yaml_error("t: 0.25", "t: 0.05", 2, "t", "t: 0.05");
  expect_yaml_error("t: 0.25", "t: soon", 2, "t", "t: soon");
  expect_yaml_error("t: 0.25", "t:", 2, "t", "t:\n");
  expect_yaml_error("t: 0.25", "t: ~", 2, "t", "t: ~");
}

TEST_CASE("optional keys are checked when present", "[errors]") {
  expect_yaml_error("joints: [0.1, 0.2]", "joints: [0.1, x]", 0, "joints[1]", "joints:");
  expect_yaml_error("joints: [0.1, 0.2]", "joints: 0.1", 0, "joints", "joints:");
}

TEST_CASE("optional keys may be null", "[errors]") {
  TempDir dir;
  std::string yaml = replace_once(kValidYaml, "joints: [0.1, 0.2]", "joints: null");
  yaml = replace_once(yaml, "truth_tip_px: [3, 4]", "truth_tip_px: ~");
  write_small_sequence(dir.path(), yaml);
  const Sequence seq = read_sequence(dir.path(), {.load_truth = true});
  CHECK(seq.frames[0].joints.empty());
  CHECK_FALSE(seq.frames[2].truth_tip_px.has_value());
  CHECK(seq.frames[2].truth_tip_radius_px == 2.5);
}

TEST_CASE("malformed YAML reports line and column", "[errors]") {
  TempDir dir;
  const std::string yaml = replace_once(kValidYaml, "  K: [20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]\n",
                                        "  K: [20, 0, 7.5, 0, 20, 5.5, 0, 0, 1\n");
  write_small_sequence(dir.path(), yaml);
  const SequenceError e = read_error(dir.path(), {"sequence.yaml:", "malformed YAML"});
  CHECK(e.where().line.has_value());
  CHECK(e.where().column.has_value());
}

TEST_CASE("a file that is not YAML mapping or is missing", "[errors]") {
  TempDir dir;
  read_error(dir.path(), {"sequence.yaml", "no such file"});
  write_small_sequence(dir.path(), "");
  read_error(dir.path(), {"sequence.yaml", "key 'format'"});
  write_small_sequence(dir.path(), "- just\n- a list\n");
  read_error(dir.path(), {"sequence.yaml:1:1", "mapping"});
}

TEST_CASE("images: missing, wrong size, not PNG, truncated, wrong depth", "[errors]") {
  TempDir dir;
  write_small_sequence(dir.path());
  const auto image = dir.path() / "frames/000002.png";
  const int line = line_of(kValidYaml, "image: frames/000002.png");
  auto expect = [&](const std::string& what) {
    const SequenceError e = read_error(
        dir.path(), {image.string(), "frame 2:", "key 'image'", what,
                     (dir.path() / "sequence.yaml").string() + ":" + std::to_string(line) + ":"});
    CHECK(e.where().file == image);
  };
  const std::string png = read_text(image);

  std::filesystem::remove(image);
  expect("missing");
  CHECK(read_sequence(dir.path(), {.check_images = false}).frames.size() == 3);

  REQUIRE(cv::imwrite(image.string(), test_image(16, 11, CV_8UC1, 2)));
  expect("16x11 but camera says 16x12");
  REQUIRE(cv::imwrite(image.string(), test_image(17, 12, CV_8UC3, 2)));
  expect("17x12 but camera says 16x12");

  write_text(image, "P5\n16 12\n255\n" + std::string(16 * 12, 'x'));
  expect("not a PNG file (bad signature)");
  write_text(image, png.substr(0, 20));
  expect("truncated");
  write_text(image, png.substr(0, png.size() - 30));
  expect("truncated");

  REQUIRE(cv::imwrite(image.string(), test_image(16, 12, CV_16UC1, 2)));
  expect("16-bit");
  REQUIRE(cv::imwrite(image.string(), test_image(16, 12, CV_8UC4, 2)));
  expect("RGBA");
}

TEST_CASE("load_image names the file when decoding fails", "[errors]") {
  TempDir dir;
  write_small_sequence(dir.path());
  const Sequence seq = read_sequence(dir.path());
  const auto image = dir.path() / "frames/000001.png";
  const std::string png = read_text(image);
  write_text(image, png.substr(0, 40));
  try {
    seq.load_image(1);
    FAIL("load_image decoded a truncated file");
  } catch (const SequenceError& e) {
    CHECK_THAT(e.what(), Contains(image.string()) && Contains("frame 1"));
  }
}

TEST_CASE("truth keys are ignored unless load_truth, then checked", "[errors]") {
  TempDir dir;
  const std::string yaml = replace_once(kValidYaml, "truth_tip_px: [3, 4]", "truth_tip_px: [3]");
  write_small_sequence(dir.path(), yaml);
  CHECK_FALSE(read_sequence(dir.path()).frames[2].truth_tip_px.has_value());
  read_error(dir.path(), {"frame 2:", "key 'truth_tip_px'"}, {.load_truth = true});

  write_small_sequence(dir.path(), replace_once(kValidYaml, "tip_radius: 0.01", "tip_radius: big"));
  CHECK_NOTHROW(read_sequence(dir.path()));
  read_error(dir.path(), {"key 'truth.tip_radius'", "not a number"}, {.load_truth = true});

  write_small_sequence(dir.path(), replace_once(kValidYaml, "truth_tip_radius_px: 2.5",
                                                "truth_tip_radius_px: -2.5"));
  read_error(dir.path(), {"frame 2:", "key 'truth_tip_radius_px'"}, {.load_truth = true});
}
