#include <catch2/catch.hpp>

#include <bit>
#include <random>
#include <regex>

#include <Eigen/Geometry>

#include "test_support.hpp"
#include "tipflow/sequence_io/sequence.hpp"
#include "tipflow/sequence_io/sequence_writer.hpp"

using namespace tipflow::sequence_io;
using namespace tipflow::sequence_io::test;
using Catch::Matchers::Contains;

namespace {

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

template <typename A, typename B>
bool same_bits(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a.derived().data()[i], b.derived().data()[i])) return false;
  return true;
}

CameraInfo test_camera() {
  CameraInfo camera{.width = 24, .height = 18};
  camera.K << 31.123456789012344, 0.0, 11.7, 0.0, 30.98765432109876, 8.9, 0.0, 0.0, 1.0;
  return camera;
}

Frame random_frame(std::mt19937_64& rng, double t) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Frame f;
  f.t = t;
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  f.T_cam_hand.topLeftCorner<3, 3>() = Eigen::AngleAxisd(3.0 * u(rng), axis).toRotationMatrix();
  f.T_cam_hand.topRightCorner<3, 1>() = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.5 + 0.1 * u(rng));
  f.joints = {u(rng), u(rng) * 1e-7, -0.0, 1e300 * u(rng), 1e-5, 2e22};
  f.truth_tip_px = Eigen::Vector2d(100 * u(rng) + 100, 1.0 / 3.0);
  f.truth_tip_radius_px = 5.0 + u(rng);
  return f;
}

}  // namespace

TEST_CASE("write then read gives bit-exact numbers and identical images", "[roundtrip]") {
  TempDir dir;
  std::mt19937_64 rng(7);
  const CameraInfo camera = test_camera();
  std::vector<Frame> frames;
  std::vector<cv::Mat> images;
  SequenceWriter writer(dir.path(), camera);
  for (int i = 0; i < 6; ++i) {
    frames.push_back(random_frame(rng, 0.1 * i + 1e-9 * i));
    images.push_back(test_image(24, 18, i % 2 ? CV_8UC3 : CV_8UC1, i));
    writer.add(frames.back(), images.back());
  }
  Truth truth{.tip_hand = Eigen::Vector3d(0.1, -2.0 / 3.0, 0.29999999999999999), .tip_radius = 0.0125};
  CHECK_FALSE(std::filesystem::exists(dir.path() / "sequence.yaml"));
  writer.finish(truth);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "sequence.yaml.partial"));
  const std::string text = read_text(dir.path() / "sequence.yaml");
  CHECK_THAT(text, Contains("e-") && !Contains("'") && !Contains("\""));
  // YAML 1.1 readers need a '.' in "1.0e-05"; "1e-05" would be a string to them.
  CHECK_FALSE(std::regex_search(text, std::regex("[ \\[,]-?[0-9]+e[-+]")));

  const Sequence seq = read_sequence(dir.path(), {.load_truth = true});
  CHECK(seq.camera.width == 24);
  CHECK(seq.camera.height == 18);
  CHECK(same_bits(seq.camera.K, camera.K));
  REQUIRE(seq.frames.size() == frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& got = seq.frames[i];
    CHECK(got.image == "frames/00000" + std::to_string(i) + ".png");
    CHECK(same_bits(got.t, frames[i].t));
    CHECK(same_bits(got.T_cam_hand, frames[i].T_cam_hand));
    REQUIRE(got.joints.size() == frames[i].joints.size());
    for (std::size_t j = 0; j < got.joints.size(); ++j) CHECK(same_bits(got.joints[j], frames[i].joints[j]));
    REQUIRE(got.truth_tip_px.has_value());
    CHECK(same_bits(*got.truth_tip_px, *frames[i].truth_tip_px));
    CHECK(same_bits(*got.truth_tip_radius_px, *frames[i].truth_tip_radius_px));
    const cv::Mat image = seq.load_image(i);
    CHECK(image.type() == images[i].type());
    CHECK(cv::norm(image, images[i], cv::NORM_INF) == 0.0);
  }
  CHECK(same_bits(*seq.truth.tip_hand, *truth.tip_hand));
  CHECK(same_bits(*seq.truth.tip_radius, *truth.tip_radius));
}

TEST_CASE("written sequence.yaml follows the spec layout", "[roundtrip]") {
  TempDir dir;
  SequenceWriter writer(dir.path(), test_camera());
  Frame frame;
  frame.t = 0.5;
  writer.add(frame, test_image(24, 18, CV_8UC1, 0));
  writer.finish();
  const std::string yaml = read_text(dir.path() / "sequence.yaml");
  CHECK_THAT(yaml, Contains("format: tipflow-sequence/1\n"));
  CHECK_THAT(yaml, Contains("  width: 24\n  height: 18\n"));
  CHECK_THAT(yaml, Contains("K: [31.123456789012344, 0, 11.7, 0, 30.98765432109876, 8.9, 0, 0, 1]"));
  CHECK_THAT(yaml, Contains("- image: frames/000000.png\n"));
  CHECK_THAT(yaml, Contains("T_cam_hand: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]"));
  CHECK_THAT(yaml, !Contains("truth") && !Contains("joints"));
  CHECK_THAT(yaml, !Contains("'") && !Contains("\""));
  CHECK(std::filesystem::exists(dir.path() / "frames/000000.png"));
}

TEST_CASE("writer refuses what the reader would refuse", "[roundtrip]") {
  TempDir dir;
  SequenceWriter writer(dir.path(), test_camera());
  const cv::Mat grey = test_image(24, 18, CV_8UC1, 0);
  Frame frame;
  frame.t = 1.0;
  writer.add(frame, grey);
  auto refused = [&](const Frame& f, const cv::Mat& image, const std::string& key) {
    try {
      writer.add(f, image);
      FAIL("the writer accepted an invalid frame");
    } catch (const SequenceError& e) {
      CHECK_THAT(e.what(), Contains("frame 1:") && Contains("key '" + key + "'"));
    }
  };
  Frame bad = frame;
  bad.t = 2.0;
  bad.T_cam_hand(0, 0) = 1.1;
  refused(bad, grey, "T_cam_hand");
  bad = frame;
  refused(bad, grey, "t");
  bad.t = 2.0;
  bad.joints = {std::nan("")};
  refused(bad, grey, "joints");
  bad.joints.clear();
  refused(bad, test_image(24, 17, CV_8UC1, 0), "image");
  refused(bad, cv::Mat(18, 24, CV_16UC1, cv::Scalar(0)), "image");
  refused(bad, cv::Mat(), "image");
  CHECK(writer.size() == 1);
  CHECK_THROWS_AS(writer.finish(Truth{.tip_radius = -1.0}), SequenceError);
  writer.finish();
  CHECK_THROWS_AS(writer.add(bad, grey), SequenceError);
  CHECK_THROWS_AS(writer.finish(), SequenceError);
}

TEST_CASE("writer refuses a bad camera and an empty sequence", "[roundtrip]") {
  TempDir dir;
  CameraInfo camera = test_camera();
  camera.K(0, 0) = -1.0;
  CHECK_THROWS_WITH(SequenceWriter(dir.path(), camera), Contains("camera.K"));
  camera = test_camera();
  camera.height = 0;
  CHECK_THROWS_WITH(SequenceWriter(dir.path(), camera), Contains("camera.height"));
  SequenceWriter empty(dir.path(), test_camera());
  CHECK_THROWS_WITH(empty.finish(), Contains("key 'frames'"));
}

TEST_CASE("rewriting a directory removes its old sequence.yaml at once", "[roundtrip]") {
  TempDir dir;
  write_small_sequence(dir.path());
  SequenceWriter writer(dir.path(), test_camera());
  CHECK_FALSE(std::filesystem::exists(dir.path() / "sequence.yaml"));
}
