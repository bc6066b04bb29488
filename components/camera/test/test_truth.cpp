#include <catch2/catch.hpp>

#include <cmath>

#include "helpers.hpp"
#include "tipflow/camera/tools.hpp"

using namespace tipflow::camera;
using namespace tipflow::camera::test;

namespace {

struct DistalEnd {
  double along;   // farthest silhouette pixel along the projected tool axis, from the palm
  double across;  // mean offset across the axis of the silhouette pixels within 2 px of it
};

// The silhouette's end along the image direction from the palm to the tip.
DistalEnd distal_end(const cv::Mat& mask, const Eigen::Vector2d& palm, const Eigen::Vector2d& tip) {
  const Eigen::Vector2d a = (tip - palm).normalized(), n(-a.y(), a.x());
  DistalEnd end{-1e9, 0};
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<uchar>(y, x)) end.along = std::max(end.along, (Eigen::Vector2d(x, y) - palm).dot(a));
  double sum = 0;
  int count = 0;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<uchar>(y, x) && (Eigen::Vector2d(x, y) - palm).dot(a) > end.along - 2.0)
        sum += (Eigen::Vector2d(x, y) - palm).dot(n), ++count;
  end.across = count ? sum / count : 1e9;
  return end;
}

Eigen::Vector2d project(const RenderConfig& c, const Eigen::Vector3d& p) {
  return {c.K(0, 0) * p.x() / p.z() + c.K(0, 2), c.K(1, 1) * p.y() / p.z() + c.K(1, 2)};
}

}  // namespace

// Largest distance from a point of the projected tip circle to the nearest drawn pixel.
double rim_gap(const RenderConfig& c, const Eigen::Isometry3d& T, const ToolModel& t, const cv::Mat& mask) {
  cv::Mat empty = mask == 0, distance;
  cv::distanceTransform(empty, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double worst = 0;
  for (int k = 0; k < 360; ++k) {
    const double phi = 2 * M_PI * k / 360;
    const Eigen::Vector2d p = project(c, T * (t.tip_hand + t.tip_radius * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0)));
    const int x = int(std::lround(p.x())), y = int(std::lround(p.y()));
    if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows) worst = std::max(worst, double(distance.at<float>(y, x)));
  }
  return worst;
}

TEST_CASE("the drawn tool ends at the reported tip pixel", "[truth]") {
  const bool aa = GENERATE(true, false);
  for (const std::string& name : tool_names()) {
    const RenderConfig config = clean_config(name, aa);
    SimRenderer renderer(config);
    for (double t : {0.0, 2.0, 4.5, 7.0, 9.5, 12.0}) {
      INFO(name << " aa=" << aa << " t=" << t);
      const Eigen::Isometry3d T = hand_sweep_pose(t);
      const RenderOutput out = renderer.render(at(T, t));
      REQUIRE(out.tip_visible);
      const Eigen::Vector2d palm = project(config, T.translation());
      const Eigen::Vector2d a = (out.tip_px - palm).normalized(), n(-a.y(), a.x());
      const DistalEnd end = distal_end(silhouette(out.bgr), palm, out.tip_px);
      const double tip_along = (out.tip_px - palm).dot(a), tip_across = (out.tip_px - palm).dot(n);
      // The end lies within the tip disc's projection around the tip pixel.
      CHECK(end.along >= tip_along - 2.0);
      CHECK(end.along <= tip_along + out.tip_radius_px + 2.0);
      CHECK(std::abs(end.across - tip_across) <= out.tip_radius_px + 1.5);
      if (name == "bottle" || name == "cup") {
        // Rimmed tools end at their rim, the tip circle itself: all of it is drawn.
        CHECK(rim_gap(config, T, tool(name), silhouette(out.bgr)) <= 1.5);
      }
    }
  }
}

TEST_CASE("the screwdriver's farthest silhouette pixel is at the tip pixel", "[truth]") {
  const RenderConfig config = clean_config("screwdriver");
  SimRenderer renderer(config);
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(-1, -0.3, 0.1), Eigen::Vector3d(-0.2, -1, 0.3),
                                     Eigen::Vector3d(0.3, -1, -0.2), Eigen::Vector3d(-1, 0.4, 0.4)}) {
    INFO("axis " << axis.transpose());
    const Eigen::Isometry3d T = pose_with_axis(axis, {0.05, 0.08, 0.5});
    const RenderOutput out = renderer.render(at(T));
    REQUIRE(out.tip_visible);
    const Eigen::Vector2d palm = project(config, T.translation());
    const DistalEnd end = distal_end(silhouette(out.bgr), palm, out.tip_px);
    CHECK(end.along == Approx((out.tip_px - palm).norm()).margin(1.5));
    CHECK(std::abs(end.across) < 1.5);
  }
}

TEST_CASE("the bottle's mouth seen head-on is centred on the tip pixel", "[truth]") {
  // Tool pointing at the camera: the mouth (dark interior) is a disc around the tip,
  // inside the bottle's silhouette, which hides the fist within 20 px.
  const RenderConfig config = clean_config("bottle");
  SimRenderer renderer(config);
  const Eigen::Vector3d palm(0.02, -0.03, 0.6);
  const Eigen::Isometry3d T = pose_with_axis(-palm, palm);  // the axis passes through the camera centre
  const RenderOutput out = renderer.render(at(T));
  REQUIRE(out.tip_visible);
  cv::Mat grey, dark;
  cv::cvtColor(out.bgr, grey, cv::COLOR_BGR2GRAY);
  cv::inRange(grey, 1, 40, dark);  // the shaded interior of the mouth; background is 0
  const cv::Rect near_tip(int(out.tip_px.x()) - 20, int(out.tip_px.y()) - 20, 40, 40);
  const cv::Moments m = cv::moments(dark(near_tip), true);
  REQUIRE(m.m00 > 50);
  CHECK(near_tip.x + m.m10 / m.m00 == Approx(out.tip_px.x()).margin(1.5));
  CHECK(near_tip.y + m.m01 / m.m00 == Approx(out.tip_px.y()).margin(1.5));
  // The rim faces the camera: its projected radius is tip_radius * f / z.
  const double z = (T * tool("bottle").tip_hand).z();
  CHECK(out.tip_radius_px == Approx(tool("bottle").tip_radius * 525 / z).epsilon(0.03));
}

TEST_CASE("the tip is not visible behind the camera, outside the image, or behind the fist", "[truth]") {
  // The cup sits inside the fist, so pointing away from the camera nothing of
  // it hides its own tip.
  SimRenderer renderer(clean_config("cup"));
  const Eigen::Vector3d up(-0.2, -1, 0.1);

  const RenderOutput behind = renderer.render(at(pose_with_axis(up, {0.0, 0.0, -0.5})));
  CHECK_FALSE(behind.tip_visible);
  CHECK(std::isnan(behind.tip_px.x()));

  const RenderOutput aside = renderer.render(at(pose_with_axis(up, {0.6, 0.0, 0.5})));
  CHECK_FALSE(aside.tip_visible);
  CHECK(aside.tip_px.x() > 640);

  // Tool pointing straight away from the camera: the fist hides the tip.
  const RenderOutput hidden = renderer.render(at(pose_with_axis({0, 0, 1}, {0.0, 0.0, 0.45})));
  CHECK_FALSE(hidden.tip_visible);
  CHECK(hidden.tip_px.x() == Approx(319.5).margin(0.5));

  const RenderOutput seen = renderer.render(at(pose_with_axis(up, {0.0, 0.05, 0.5})));
  CHECK(seen.tip_visible);
}
