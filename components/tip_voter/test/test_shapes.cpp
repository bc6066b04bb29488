#include <tipflow/tip_voter/tip_voter.hpp>

#include "synthetic_edges.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace tipflow::tip_voter;
using tipflow::tip_voter::testing::disc_edges;
using tipflow::tip_voter::testing::rectangle_edges;

namespace {

TipVoter calibrated_voter(Params p = Params{}) {
  return TipVoter(p, cv::Size(640, 480), load_calibration(default_calibration_file(), p));
}

int nearest_plane(const TipVoter& voter, double r) {
  int best = 0;
  for (int s = 1; s < voter.plane_count(); ++s)
    if (std::abs(std::log(voter.radius(s) / r)) < std::abs(std::log(voter.radius(best) / r))) best = s;
  return best;
}

bool is_plane_maximum_near(const TipVoter& voter, int s, double u, double v, double tolerance) {
  const cv::Mat1f plane = voter.plane(s);
  const double l = voter.bin_length(s);
  for (int y = 1; y + 1 < plane.rows; ++y)
    for (int x = 1; x + 1 < plane.cols; ++x) {
      if (std::hypot(x * l - u, y * l - v) > tolerance || plane(y, x) <= 0.0f) continue;
      double neighbours = 0.0;
      cv::minMaxLoc(plane(cv::Rect(x - 1, y - 1, 3, 3)), nullptr, &neighbours);
      if (plane(y, x) >= neighbours) return true;
    }
  return false;
}

}  // namespace

TEST_CASE("a disc of radius R peaks at its centre at scale R", "[shapes]") {
  TipVoter voter = calibrated_voter();
  for (const double R : {4.0, 6.0, 9.0, 14.0, 20.0, 28.0, 36.0}) {
    const double cx = 301.3, cy = 217.8;
    const std::vector<Candidate>& c = voter.detect(disc_edges(cx, cy, R));
    REQUIRE_FALSE(c.empty());
    INFO("R = " << R << " detected at (" << c[0].u << ", " << c[0].v << ") scale " << c[0].scale);
    CHECK(std::hypot(c[0].u - cx, c[0].v - cy) <= voter.bin_length(c[0].plane) + 1.0);
    CHECK(std::abs(c[0].plane - nearest_plane(voter, R)) <= 1);
  }
}

TEST_CASE("Figure 4: a rectangle responds at its corners, between its sides and at its ends", "[shapes]") {
  TipVoter voter = calibrated_voter();
  const int x0 = 200, y0 = 200, x1 = 440, y1 = 260;  // 60 px wide: half-width 30
  const std::vector<Candidate>& c = voter.detect(rectangle_edges(x0, y0, x1, y1));
  REQUIRE_FALSE(c.empty());

  SECTION("the best point is an end, at the half-width scale") {
    const double end_distance = std::min(std::hypot(c[0].u - (x0 + 30), c[0].v - 230),
                                         std::hypot(c[0].u - (x1 - 30), c[0].v - 230));
    CHECK(end_distance <= voter.bin_length(c[0].plane) + 1.0);
    CHECK(std::abs(c[0].plane - nearest_plane(voter, 30.0)) <= 1);
  }
  SECTION("the small scales peak diagonally inside each corner") {
    const double r = voter.radius(0);
    for (const auto& [u, v] : {std::pair{x0 + r, y0 + r}, {x1 - r, y0 + r}, {x0 + r, y1 - r}, {x1 - r, y1 - r}})
      CHECK(is_plane_maximum_near(voter, 0, u, v, 1.5));
  }
  SECTION("at the half-width scale the ridge runs midway between the long sides") {
    const int s = nearest_plane(voter, 30.0);
    const double l = voter.bin_length(s);
    const cv::Mat1f plane = voter.plane(s);
    for (const double u : {280.0, 320.0, 360.0}) {
      const int bx = static_cast<int>(std::lround(u / l));
      int best_y = 0;
      for (int y = 0; y < plane.rows; ++y)
        if (plane(y, bx) > plane(best_y, bx)) best_y = y;
      CHECK(std::abs(best_y * l - 230.0) <= l);
      // Twice a single edge's calibrated value of 1, as two sides vote there.
      CHECK(plane(best_y, bx) > 1.5);
    }
  }
}

TEST_CASE("render_planes tiles every plane into one 8-bit image", "[shapes]") {
  TipVoter voter = calibrated_voter();
  voter.detect(rectangle_edges(200, 200, 440, 260));
  const cv::Mat mosaic = voter.render_planes();
  CHECK(mosaic.type() == CV_8U);
  CHECK(mosaic.cols == 4 * 320);
  CHECK(mosaic.rows == 3 * 240);
  for (int s = 0; s < 12; ++s) {
    double max_value = 0.0;
    cv::minMaxLoc(mosaic(cv::Rect((s % 4) * 320, (s / 4) * 240, 320, 240)), nullptr, &max_value);
    INFO("tile " << s);
    if (s < voter.plane_count())
      CHECK(max_value > 100.0);  // each plane scaled to its own maximum, then shrunk
    else
      CHECK(max_value == 0.0);  // the 12th tile is unused: 11 planes
  }
}
