#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "synthetic_frames.hpp"
#include "tipflow/edge_motion/edge_motion.hpp"

namespace em = tipflow::edge_motion;

namespace {

// Rotation, scale and shear about the image centre, then a translation.
cv::Matx23d warp(double angle, double scale, double shear, cv::Point2d t, cv::Point2d centre) {
  const cv::Matx22d R(std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle));
  const cv::Matx22d A = R * cv::Matx22d(scale, shear, 0, scale);
  const cv::Vec2d c(centre.x, centre.y), b = c - A * c + cv::Vec2d(t.x, t.y);
  return {A(0, 0), A(0, 1), b[0], A(1, 0), A(1, 1), b[1]};
}

double rms_difference(const cv::Matx23d& a, const cv::Matx23d& b, cv::Size size) {
  double sum = 0.0;
  int n = 0;
  for (int y = 20; y < size.height - 20; y += 20)
    for (int x = 20; x < size.width - 20; x += 20) {
      const cv::Vec3d q(x, y, 1);
      sum += cv::norm(a * q - b * q, cv::NORM_L2SQR);
      ++n;
    }
  return std::sqrt(sum / n);
}

std::vector<float> sorted_weights(const std::vector<em::MotionEdge>& edges) {
  std::vector<float> w;
  for (const auto& e : edges) w.push_back(e.weight);
  std::sort(w.begin(), w.end());
  return w;
}

}  // namespace

TEST_CASE("the robust affine fit recovers known warps to 0.1 px RMS") {
  const cv::Size size(640, 480);
  const cv::Mat prev = em::testing::textured_frame(size, 21);
  const cv::Point2d centre(319.5, 239.5);
  const cv::Matx23d W = GENERATE_COPY(warp(0.008, 1.006, 0.004, {1.5, -1.0}, centre),
                                      warp(-0.006, 0.994, -0.003, {-2.2, 0.8}, centre),
                                      warp(0.0, 1.0, 0.0, {0.4, 2.7}, centre));
  const em::Result r = em::EdgeMotion().process(prev, em::testing::warped(prev, W));
  const double rms = rms_difference(r.affine, W, size);
  CAPTURE(W, r.affine, rms);
  REQUIRE(rms <= 0.1);
  REQUIRE(r.inliers > 0.9 * r.edges.size());
}

TEST_CASE("weights are near zero under global motion and large on an independently moving patch") {
  const cv::Mat prev = em::testing::textured_frame({320, 240}, 22);
  cv::Mat cur = em::testing::warped(prev, cv::Matx23d(1, 0, 1.7, 0, 1, -0.6));

  const em::Result global = em::EdgeMotion().process(prev, cur);
  const std::vector<float> w_global = sorted_weights(global.edges);
  REQUIRE(w_global[w_global.size() / 2] < 1.0);
  REQUIRE(w_global[w_global.size() * 9 / 10] < 2.0);

  // The patch at (140, 90) appears 5 px right and 3 px up of where the global motion puts it.
  const cv::Rect patch(140, 90, 60, 60);
  prev(patch).copyTo(cur(patch + cv::Point(5, -3)));
  const em::Result mixed = em::EdgeMotion().process(prev, cur);
  std::vector<em::MotionEdge> inside, outside;
  const cv::Rect core(patch.x + 5 + 4, patch.y - 3 + 4, patch.width - 8, patch.height - 8);
  const cv::Rect halo(patch.x - 12, patch.y - 16, patch.width + 30, patch.height + 30);
  for (const auto& e : mixed.edges) {
    if (core.contains(e.p)) inside.push_back(e);
    else if (!halo.contains(e.p)) outside.push_back(e);
  }
  REQUIRE(inside.size() > 30);
  const std::vector<float> w_in = sorted_weights(inside), w_out = sorted_weights(outside);
  const float median_in = w_in[w_in.size() / 2], median_out = w_out[w_out.size() / 2];
  CAPTURE(median_in, median_out);
  REQUIRE(median_in > 5.0f);
  REQUIRE(median_in > 8.0f * median_out);
  REQUIRE(mixed.inliers < static_cast<int>(mixed.edges.size()) - static_cast<int>(inside.size()) / 2);
}
