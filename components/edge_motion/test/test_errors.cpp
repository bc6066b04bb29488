#include <catch2/catch.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"
#include "tipflow/edge_motion/kinematic_gate.hpp"

namespace em = tipflow::edge_motion;
using Catch::Matchers::Contains;

TEST_CASE("bad images throw EdgeMotionError naming the problem") {
  const em::EdgeMotion motion;
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(100));
  REQUIRE_THROWS_WITH(motion.process(cv::Mat(), grey), Contains("prev_gray is empty"));
  REQUIRE_THROWS_WITH(motion.process(grey, cv::Mat()), Contains("cur_gray is empty"));
  REQUIRE_THROWS_WITH(motion.process(grey, cv::Mat(121, 160, CV_8UC1)), Contains("160x120") && Contains("160x121"));
  REQUIRE_THROWS_WITH(motion.process(grey, cv::Mat(120, 160, CV_8UC3)), Contains("cur_gray must be CV_8UC1"));
  REQUIRE_THROWS_WITH(motion.process(cv::Mat(120, 160, CV_32FC1), grey), Contains("prev_gray must be CV_8UC1"));
  REQUIRE_THROWS_AS(motion.process(grey, cv::Mat(120, 160, CV_16UC1)), em::EdgeMotionError);
}

TEST_CASE("bad parameters throw EdgeMotionError naming the parameter") {
  em::Params p;
  p.canny_aperture = 4;
  REQUIRE_THROWS_WITH(em::EdgeMotion(p), Contains("canny_aperture"));
  p = {};
  p.canny_high = p.canny_low - 1;
  REQUIRE_THROWS_WITH(em::EdgeMotion(p), Contains("canny_high"));
  p = {};
  p.search_radius = 0;
  REQUIRE_THROWS_WITH(em::EdgeMotion(p), Contains("search_radius"));
  p = {};
  p.max_edges = 0;
  REQUIRE_THROWS_WITH(em::EdgeMotion(p), Contains("max_edges"));
  p = {};
  p.cov_floor_sigma = 0.0;
  REQUIRE_THROWS_WITH(em::EdgeMotion(p), Contains("cov_floor_sigma"));
}

TEST_CASE("a bad gate throws EdgeMotionError") {
  const em::EdgeMotion motion;
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(100));
  em::Gate g;
  g.K << 0, 0, 80, 0, 100, 60, 0, 0, 1;
  REQUIRE_THROWS_WITH(motion.process(grey, grey, &g), Contains("gate K"));
  g.K << 100, 0, 80, 0, 100, 60, 0, 0, 1;
  g.T_cam_hand_cur.linear() *= 1.1;
  REQUIRE_THROWS_WITH(motion.process(grey, grey, &g), Contains("T_cam_hand_cur"));
  REQUIRE_THROWS_AS(em::fundamental_matrix(g), em::EdgeMotionError);
}

TEST_CASE("an image without edges gives an empty, well-formed result") {
  const cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(100));
  const em::Result r = em::EdgeMotion().process(flat, flat);
  REQUIRE(r.edges.empty());
  REQUIRE(r.inliers == 0);
  REQUIRE(r.affine == cv::Matx23d(1, 0, 0, 0, 1, 0));
}
