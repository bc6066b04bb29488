#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "synthetic_frames.hpp"
#include "tipflow/edge_motion/edge_motion.hpp"

namespace em = tipflow::edge_motion;

namespace {

constexpr double pi = std::numbers::pi;

// A bright half-plane {(u, v) : n . ((u, v) - centre) > 0}; its boundary runs perpendicular to n.
cv::Mat half_plane(cv::Point2d n) {
  cv::Mat img(240, 320, CV_8UC1);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u)
      img.at<uchar>(v, u) = n.x * (u - 160.0) + n.y * (v - 120.0) > 0.0 ? 200 : 50;
  return img;
}

// Angle difference modulo pi, since an edge has no sign.
double line_angle_error(double a, double b) {
  const double diff = std::remainder(a - b, pi);
  return std::abs(diff);
}

void require_all_edges_along(const cv::Mat& img, double expected_theta) {
  const em::Result r = em::EdgeMotion().process(img, img);
  REQUIRE(r.edges.size() > 50);
  for (const auto& e : r.edges) {
    REQUIRE(e.theta >= -std::numbers::pi_v<float> / 2);
    REQUIRE(e.theta <= std::numbers::pi_v<float> / 2);
    REQUIRE(line_angle_error(e.theta, expected_theta) < 0.08);
  }
}

}  // namespace

TEST_CASE("theta runs along the edge, in the image's (u, v) axes") {
  SECTION("vertical boundary: theta is +-pi/2") { require_all_edges_along(half_plane({1, 0}), pi / 2); }
  SECTION("horizontal boundary: theta is 0") { require_all_edges_along(half_plane({0, 1}), 0.0); }
  SECTION("boundary along direction (1, 1): theta is +pi/4") { require_all_edges_along(half_plane({-1, 1}), pi / 4); }
  SECTION("boundary along direction (1, -1): theta is -pi/4") { require_all_edges_along(half_plane({1, 1}), -pi / 4); }
}

TEST_CASE("edges lie on the boundary and are subsampled evenly and deterministically") {
  const cv::Mat img = em::testing::textured_frame({320, 240}, 3);
  em::Params params;
  params.max_edges = 200;
  const em::EdgeMotion motion(params);
  const em::Result a = motion.process(img, img), b = motion.process(img, img);
  REQUIRE(a.edges_detected > 1000);
  REQUIRE(a.edges.size() == 200);
  REQUIRE(b.edges.size() == a.edges.size());
  for (size_t i = 0; i < a.edges.size(); ++i) REQUIRE(a.edges[i].p == b.edges[i].p);
  // Even subsampling covers the whole image, not just its first rows.
  float top = 1e9f, bottom = -1e9f;
  for (const auto& e : a.edges) {
    top = std::min(top, e.p.y);
    bottom = std::max(bottom, e.p.y);
  }
  REQUIRE(top < 40);
  REQUIRE(bottom > 200);

  const em::Result vertical = em::EdgeMotion().process(half_plane({1, 0}), half_plane({1, 0}));
  for (const auto& e : vertical.edges) REQUIRE(std::abs(e.p.x - 160.0f) <= 1.0f);
}
