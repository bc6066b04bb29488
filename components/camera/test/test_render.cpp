#include <catch2/catch.hpp>

#include <filesystem>

#include "helpers.hpp"
#include "tipflow/camera/errors.hpp"
#include "tipflow/camera/tools.hpp"

using namespace tipflow::camera;
using namespace tipflow::camera::test;

namespace {

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

}  // namespace

TEST_CASE("the same config and input give bit-identical images", "[render]") {
  RenderConfig config = video_config("bottle");
  config.noise_sigma = 3;
  SimRenderer a(config), b(config);
  const RenderInput in = at(hand_sweep_pose(1.3), 1.3);
  const cv::Mat first = a.render(in).bgr;
  a.render(at(hand_sweep_pose(2.0), 2.0));
  CHECK(cv::norm(first, a.render(in).bgr, cv::NORM_INF) == 0);
  CHECK(cv::norm(first, b.render(in).bgr, cv::NORM_INF) == 0);

  config.seed = 2;
  SimRenderer c(config);
  CHECK(cv::norm(first, c.render(in).bgr, cv::NORM_INF) > 0);
}

TEST_CASE("every tool draws a sizeable region of its own beyond the fist", "[render]") {
  const Eigen::Isometry3d T = hand_sweep_pose(0.0);
  const Eigen::Vector3d palm = T.translation();
  const Eigen::Vector2d palm_px(525 * palm.x() / palm.z() + 319.5, 525 * palm.y() / palm.z() + 239.5);
  for (const std::string& name : tool_names()) {
    INFO(name);
    SimRenderer r(clean_config(name));
    const RenderOutput out = r.render(at(T));
    const cv::Mat mask = silhouette(out.bgr);
    // Pixels farther along the tool than the fist reaches (0.05 m, about 55 px here).
    const Eigen::Vector2d a = (out.tip_px - palm_px).normalized();
    int beyond = 0;
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<uchar>(y, x) && (Eigen::Vector2d(x, y) - palm_px).dot(a) > 70) ++beyond;
    CHECK(beyond > 400);
    const cv::Rect around(int(out.tip_px.x()) - 10, int(out.tip_px.y()) - 10, 21, 21);
    CHECK(cv::countNonZero(mask(around)) > 20);
  }
}

TEST_CASE("sensor noise has the configured spread and zero mean", "[render]") {
  RenderConfig config = video_config("cup");
  config.noise_sigma = 0;
  SimRenderer clean(config);
  config.noise_sigma = 4;
  SimRenderer noisy(config);
  const RenderInput in = at(hand_sweep_pose(0.5), 0.5);
  cv::Mat a, b, diff;
  clean.render(in).bgr.convertTo(a, CV_32F);
  noisy.render(in).bgr.convertTo(b, CV_32F);
  // Ignore pixels where clipping at 0 or 255 would bias the noise.
  cv::Mat valid = (a > 20) & (a < 235);
  diff = b - a;
  cv::Scalar mean, sd;
  cv::meanStdDev(diff.reshape(1), mean, sd, valid.reshape(1));
  CHECK(mean[0] == Approx(0).margin(0.1));
  CHECK(sd[0] == Approx(4).epsilon(0.05));
  // Another instant gets other noise.
  const RenderInput later = at(hand_sweep_pose(0.5), 0.51);
  cv::Mat c;
  noisy.render(later).bgr.convertTo(c, CV_32F);
  cv::Mat d2 = c - a;
  cv::Mat prod = diff.reshape(1).mul(d2.reshape(1));
  CHECK(std::abs(cv::mean(prod, valid.reshape(1))[0]) < 0.5);  // correlation near zero (var is 16)
}

TEST_CASE("the video background plays at the configured rate", "[render]") {
  RenderConfig config = video_config("brush");
  config.noise_sigma = 0;
  SimRenderer r(config);
  const Eigen::Isometry3d T = hand_sweep_pose(0.0);
  const cv::Mat f0 = r.render(at(T, 0.0)).bgr;
  CHECK(cv::norm(f0, r.render(at(T, 0.05)).bgr, cv::NORM_INF) == 0);  // same 10 fps video frame
  CHECK(mean_abs_diff(f0, r.render(at(T, 0.1)).bgr) > 0.05);       // next frame: people moved
  CHECK(mean_abs_diff(f0, r.render(at(T, 2.0)).bgr) > 0.5);
  CHECK(cv::norm(f0, r.render(at(T, 3.0)).bgr, cv::NORM_INF) == 0);  // 30 frames decoded: looped

  config.background_rate = 2.0;
  SimRenderer fast(config);
  CHECK(mean_abs_diff(f0, fast.render(at(T, 0.05)).bgr) > 0.05);
}

TEST_CASE("the procedural background moves its walkers over time", "[render]") {
  RenderConfig config = clean_config("cup");
  config.background = BackgroundMode::procedural;
  SimRenderer r(config);
  const Eigen::Isometry3d T = hand_sweep_pose(0.0);
  const cv::Mat f0 = r.render(at(T, 0.0)).bgr;
  CHECK(cv::countNonZero(silhouette(f0)) == 640 * 480);
  CHECK(mean_abs_diff(f0, r.render(at(T, 1.0)).bgr) > 0.2);
}

TEST_CASE("a separate forearm pose moves only the forearm", "[render]") {
  SimRenderer r(clean_config("screwdriver"));
  const Eigen::Isometry3d T = hand_sweep_pose(0.0);
  const RenderOutput rigid = r.render(at(T));
  const Eigen::Isometry3d default_forearm = T * Eigen::Translation3d(kWristOffsetX, 0, 0);
  CHECK(cv::norm(rigid.bgr, r.render({T, default_forearm, 0.0}).bgr, cv::NORM_INF) == 0);
  const Eigen::Isometry3d bent = default_forearm * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  const RenderOutput moved = r.render({T, bent, 0.0});
  CHECK(mean_abs_diff(rigid.bgr, moved.bgr) > 0.5);
  CHECK(moved.tip_px == rigid.tip_px);
}

TEST_CASE("the gripper hand is dark where the fist is skin, and draws the same tool and tip", "[render]") {
  const Eigen::Isometry3d T = hand_sweep_pose(0.0);
  const Eigen::Vector3d palm = T.translation();
  const cv::Point palm_px(int(525 * palm.x() / palm.z() + 319.5), int(525 * palm.y() / palm.z() + 239.5));
  RenderConfig config = clean_config("screwdriver");
  SimRenderer fist(config);
  config.hand = HandStyle::gripper;
  SimRenderer gripper(config);
  const RenderOutput a = fist.render(at(T)), b = gripper.render(at(T));
  // Beside the palm, off the tool's axis: the hand's own surface.
  const cv::Rect patch(palm_px.x - 25, palm_px.y - 4, 9, 9);
  const cv::Scalar skin = cv::mean(a.bgr(patch)), dark = cv::mean(b.bgr(patch));
  CHECK(skin[2] > 120);             // the fist's skin is bright red-brown
  CHECK(dark[0] + dark[1] + dark[2] < 3 * 70);
  CHECK(cv::countNonZero(silhouette(b.bgr)(patch)) == patch.area());  // drawn, not background
  CHECK(b.tip_px == a.tip_px);
  CHECK(b.tip_visible == a.tip_visible);
  // Near the tip only the tool is drawn: the two hands leave it alike.
  const cv::Rect tip(int(a.tip_px.x()) - 6, int(a.tip_px.y()) - 6, 13, 13);
  CHECK(mean_abs_diff(a.bgr(tip), b.bgr(tip)) < 1.0);

  CHECK(parse_hand_style("gripper") == HandStyle::gripper);
  CHECK_THROWS_WITH(parse_hand_style("claw"), Catch::Contains("claw"));
}

TEST_CASE("bad configuration and input give RenderError naming the problem", "[render]") {
  RenderConfig config = clean_config("spoon");
  CHECK_THROWS_WITH(SimRenderer(config), Catch::Contains("spoon"));

  config = video_config("cup");
  config.background_video = "/nonexistent/walkers.avi";
  CHECK_THROWS_AS(SimRenderer(config), RenderError);
  CHECK_THROWS_WITH(SimRenderer(config), Catch::Contains("/nonexistent/walkers.avi"));

  config = clean_config("cup");
  config.noise_sigma = -1;
  CHECK_THROWS_WITH(SimRenderer(config), Catch::Contains("noise_sigma"));
  config = clean_config("cup");
  config.K(0, 0) = 0;
  CHECK_THROWS_WITH(SimRenderer(config), Catch::Contains("fx"));

  CHECK_THROWS_WITH(parse_background_mode("movie"), Catch::Contains("movie"));
  CHECK(parse_background_mode("procedural") == BackgroundMode::procedural);

  SimRenderer r(clean_config("cup"));
  Eigen::Isometry3d sheared = hand_sweep_pose(0.0);
  sheared.linear()(0, 1) += 0.1;
  CHECK_THROWS_WITH(r.render(at(sheared)), Catch::Contains("T_cam_hand"));
  CHECK_THROWS_AS(r.render(at(hand_sweep_pose(0.0), std::nan(""))), RenderError);
}

TEST_CASE("the default background video is the one from opencv-doc", "[render]") {
  REQUIRE(std::filesystem::exists(kDefaultBackgroundVideo));
  RenderConfig config;
  config.background_max_frames = 2;
  SimRenderer r(config);
  const RenderOutput out = r.render(at(hand_sweep_pose(0.0)));
  CHECK(out.bgr.size() == cv::Size(640, 480));
  CHECK(out.bgr.type() == CV_8UC3);
}
