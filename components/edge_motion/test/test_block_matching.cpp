#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "synthetic_frames.hpp"
#include "tipflow/edge_motion/edge_motion.hpp"

namespace em = tipflow::edge_motion;

namespace {

struct Errors {
  double median;
  double fraction_within;  // of edges within `tolerance` px
};

Errors motion_errors(const em::Result& r, cv::Point2f truth, double tolerance) {
  std::vector<double> err;
  for (const auto& e : r.edges) err.push_back(cv::norm(e.d - truth));
  std::sort(err.begin(), err.end());
  const auto within = std::count_if(err.begin(), err.end(), [&](double x) { return x <= tolerance; });
  return {err[err.size() / 2], static_cast<double>(within) / static_cast<double>(err.size())};
}

cv::Mat shifted(const cv::Mat& img, cv::Point2f t) { return em::testing::warped(img, cv::Matx23d(1, 0, t.x, 0, 1, t.y)); }

}  // namespace

TEST_CASE("block matching recovers an integer translation exactly") {
  const cv::Mat prev = em::testing::textured_frame({320, 240}, 11);
  const cv::Point2f t(3, -2);
  em::Params params;
  params.patch_radius = GENERATE(2, 3, 5);  // 5 takes the scalar path, the others the SIMD one
  CAPTURE(params.patch_radius);
  const em::Result r = em::EdgeMotion(params).process(prev, shifted(prev, t));
  REQUIRE(r.edges.size() > 500);
  const Errors e = motion_errors(r, t, 0.05);
  REQUIRE(e.median < 0.01);
  REQUIRE(e.fraction_within > 0.95);
}

TEST_CASE("block matching recovers sub-pixel translations") {
  const cv::Mat prev = em::testing::textured_frame({320, 240}, 12);
  const cv::Point2f t = GENERATE(cv::Point2f(1.5f, -0.5f), cv::Point2f(-2.3f, 0.7f), cv::Point2f(0.25f, 4.6f));
  const em::Result r = em::EdgeMotion().process(prev, shifted(prev, t));
  REQUIRE(r.edges.size() > 500);
  const Errors e = motion_errors(r, t, 0.3);
  CAPTURE(t.x, t.y, e.median, e.fraction_within);
  REQUIRE(e.median < 0.15);
  REQUIRE(e.fraction_within > 0.9);
}

TEST_CASE("the covariance of a straight edge is long along the edge and thin across it") {
  // A straight boundary at angle alpha, anti-aliased by 4x supersampling, moved across itself by 2 px.
  const double alpha = GENERATE(0.0, 0.6, 1.2);
  const cv::Point2d along(std::cos(alpha), std::sin(alpha)), across(-along.y, along.x);
  cv::Mat fine(960, 1280, CV_8UC1), prev;
  for (int v = 0; v < fine.rows; ++v)
    for (int u = 0; u < fine.cols; ++u)
      fine.at<uchar>(v, u) = across.dot({(u + 0.5) / 4.0 - 160.5, (v + 0.5) / 4.0 - 120.5}) > 0.0 ? 190 : 60;
  cv::resize(fine, prev, {320, 240}, 0, 0, cv::INTER_AREA);
  const cv::Mat cur = em::testing::warped(prev, cv::Matx23d(1, 0, 2 * across.x, 0, 1, 2 * across.y));

  const em::Result r = em::EdgeMotion().process(prev, cur);
  REQUIRE(r.edges.size() > 50);
  for (const auto& e : r.edges) {
    const cv::Matx21d a(along.x, along.y), c(across.x, across.y);
    const cv::Matx22d cov(e.cov(0, 0), e.cov(0, 1), e.cov(1, 0), e.cov(1, 1));
    const double var_along = (a.t() * cov * a)(0), var_across = (c.t() * cov * c)(0);
    CAPTURE(alpha, var_along, var_across);
    REQUIRE(var_along > 10.0 * var_across);
    REQUIRE(var_along > 4.0);
    REQUIRE(std::abs(across.dot(cv::Point2d(e.d)) - 2.0) < 0.3);
  }
}

TEST_CASE("the coarse search follows motion beyond the full-resolution search radius") {
  const cv::Mat prev = em::testing::textured_frame({320, 240}, 13);
  const cv::Point2f t(10.4f, -6.6f);
  const cv::Mat cur = shifted(prev, t);
  em::Params params;
  params.search_radius = 6;
  REQUIRE(motion_errors(em::EdgeMotion(params).process(prev, cur), t, 0.3).fraction_within < 0.1);

  params.coarse_search_radius = 6;  // range +-12 px
  params.search_radius = 3;
  const em::Result r = em::EdgeMotion(params).process(prev, cur);
  REQUIRE(r.edges.size() > 500);
  const Errors e = motion_errors(r, t, 0.3);
  CAPTURE(e.median, e.fraction_within);
  REQUIRE(e.median < 0.15);
  REQUIRE(e.fraction_within > 0.9);
}
