#include <catch2/catch.hpp>

#include "tipflow/sequence_io/sequence.hpp"

using namespace tipflow::sequence_io;

namespace {
const std::filesystem::path kSample = TIPFLOW_SAMPLE_DIR;
}

TEST_CASE("shared sample reads with the right camera, frames and poses", "[sample]") {
  const Sequence seq = read_sequence(kSample);
  CHECK(seq.dir == kSample);
  CHECK(seq.camera.width == 320);
  CHECK(seq.camera.height == 240);
  Eigen::Matrix3d K;
  K << 319.353251, 0, 157.700589, 0, 320.262786, 120.376271, 0, 0, 1;
  CHECK(seq.camera.K == K);
  REQUIRE(seq.frames.size() == 60);
  CHECK(seq.frames.front().image == "frames/000000.png");
  CHECK(seq.frames.back().image == "frames/000059.png");
  CHECK(seq.frames.front().t == 0.0);
  CHECK(seq.frames[1].t == 0.06453);
  CHECK(seq.frames.back().t == 3.930982);
  Eigen::Matrix4d first;
  first << -0.846773905, 0.399428079, 0.351327716, -0.0383039171,  //
      -0.530487921, -0.585084153, -0.613399624, 0.150537286,        //
      -0.0394527546, -0.705785904, 0.707325765, 0.449016242,        //
      0, 0, 0, 1;
  CHECK(seq.frames.front().T_cam_hand == first);
  Eigen::Matrix4d last;
  last << -0.118936027, 0.89592305, 0.427990782, -0.0338011208,  //
      -0.520459538, -0.423340354, 0.741555672, 0.172580082,      //
      0.845562588, -0.134554199, 0.516642116, 0.461856581,       //
      0, 0, 0, 1;
  CHECK(seq.frames.back().T_cam_hand == last);
  CHECK(seq.frames.front().joints == std::vector<double>{-0.562259, 0.226681, 0.448936});
  CHECK(seq.image_path(59) == kSample / "frames/000059.png");
}

TEST_CASE("shared sample hides truth unless asked for", "[sample]") {
  const Sequence blind = read_sequence(kSample);
  CHECK_FALSE(blind.truth.tip_hand.has_value());
  CHECK_FALSE(blind.truth.tip_radius.has_value());
  for (const Frame& f : blind.frames) {
    CHECK_FALSE(f.truth_tip_px.has_value());
    CHECK_FALSE(f.truth_tip_radius_px.has_value());
  }
  const Sequence seeing = read_sequence(kSample, {.load_truth = true});
  REQUIRE(seeing.truth.tip_hand.has_value());
  CHECK(*seeing.truth.tip_hand == Eigen::Vector3d(0.103201844, 0.174946471, 0.0031535887));
  CHECK(seeing.truth.tip_radius == 0.012523);
  REQUIRE(seeing.frames.front().truth_tip_px.has_value());
  CHECK(*seeing.frames.front().truth_tip_px == Eigen::Vector2d(103.36, 110.5659));
  CHECK(seeing.frames.front().truth_tip_radius_px == 12.2028);
  CHECK(seeing.frames.back().truth_tip_radius_px == 7.5277);
}

TEST_CASE("shared sample images load as stored", "[sample]") {
  const Sequence seq = read_sequence(kSample);
  for (std::size_t i : {std::size_t{0}, std::size_t{59}}) {
    const cv::Mat image = seq.load_image(i);
    CHECK(image.type() == CV_8UC3);
    CHECK(image.cols == 320);
    CHECK(image.rows == 240);
  }
  CHECK_THROWS_AS(seq.load_image(60), SequenceError);
}
