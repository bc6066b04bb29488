#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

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

namespace {

bool same_result(const em::Result& a, const em::Result& b) {
  if (a.edges.size() != b.edges.size() || a.edges_detected != b.edges_detected || a.inliers != b.inliers) return false;
  for (int i = 0; i < 6; ++i)
    if (a.affine.val[i] != b.affine.val[i]) return false;
  for (size_t i = 0; i < a.edges.size(); ++i) {
    const em::MotionEdge &x = a.edges[i], &y = b.edges[i];
    if (x.p != y.p || x.theta != y.theta || x.d != y.d || x.cov != y.cov || x.weight != y.weight) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("frame after frame, reusing the previous frame's blur changes nothing") {
  // A camera that fills one buffer in place: the kept blur must follow the pixels, not the buffer.
  std::vector<cv::Mat> frames;
  const cv::Mat first = em::testing::textured_frame({320, 240}, 21);
  for (int i = 0; i < 4; ++i) frames.push_back(em::testing::warped(first, cv::Matx23d(1, 0, 1.5 * i, 0, 1, -0.5 * i)));
  const em::EdgeMotion streaming;
  cv::Mat prev = frames[0].clone(), cur(frames[0].size(), CV_8UC1);
  for (size_t i = 1; i < frames.size(); ++i) {
    frames[i].copyTo(cur);
    const em::Result kept = streaming.process(prev, cur);
    const em::Result fresh = em::EdgeMotion().process(frames[i - 1], frames[i]);
    REQUIRE(kept.edges.size() > 100);
    REQUIRE(same_result(kept, fresh));
    cur.copyTo(prev);
  }
  // Out of order: prev (frames[1]) is not the last call's cur (frames[3]).
  REQUIRE(same_result(streaming.process(frames[1], frames[2]), em::EdgeMotion().process(frames[1], frames[2])));
}
