#include <tipflow/tip_voter/tip_voter.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

using namespace tipflow::tip_voter;

namespace {

struct Bin {
  int x, y;
  float value;
};

std::vector<Bin> nonzero_bins(const cv::Mat1f& plane) {
  std::vector<Bin> bins;
  for (int y = 0; y < plane.rows; ++y)
    for (int x = 0; x < plane.cols; ++x)
      if (plane(y, x) != 0.0f) bins.push_back({x, y, plane(y, x)});
  return bins;
}

Params unblurred() {
  Params p;
  p.blur_sigma = 0.0;
  return p;
}

}  // namespace

TEST_CASE("eq 6 and 7: an edge casts two votes at r_s orthogonal to it", "[voting]") {
  TipVoter voter(unblurred(), cv::Size(640, 480));
  for (const double theta : {0.0, 0.3, -1.1, std::numbers::pi / 2}) {
    const VotingEdge e{300.0f, 220.0f, static_cast<float>(theta), 2.5f};
    voter.accumulate(std::vector<VotingEdge>{e});
    for (int s = 0; s < voter.plane_count(); ++s) {
      const double r = voter.radius(s), l = voter.bin_length(s);
      const std::vector<Bin> bins = nonzero_bins(voter.plane(s));
      REQUIRE(bins.size() == 2);
      for (const Bin& b : bins) {
        CHECK(b.value == Approx(2.5f));
        const double dx = b.x * l - e.x, dy = b.y * l - e.y;
        // Rounding to a bin moves a vote by at most l / sqrt(2).
        CHECK(std::hypot(dx, dy) == Approx(r).margin(l * 0.71));
        CHECK(std::abs(dx * std::cos(theta) + dy * std::sin(theta)) <= l * 0.71);
      }
      // theta and theta + pi: the votes lie on opposite sides of the edge.
      const double side0 = (bins[0].x * l - e.x) * -std::sin(theta) + (bins[0].y * l - e.y) * std::cos(theta);
      const double side1 = (bins[1].x * l - e.x) * -std::sin(theta) + (bins[1].y * l - e.y) * std::cos(theta);
      CHECK(side0 * side1 < 0.0);
    }
  }
}

TEST_CASE("eq 6: the bins are round((x + r_s n) / l_s)", "[voting]") {
  TipVoter voter(unblurred(), cv::Size(640, 480));
  const VotingEdge e{123.0f, 321.0f, 0.7f, 1.0f};
  voter.accumulate(std::vector<VotingEdge>{e});
  const int s = 7;
  const double r = voter.radius(s), l = voter.bin_length(s);
  const double nx = std::cos(0.7 + std::numbers::pi / 2), ny = std::sin(0.7 + std::numbers::pi / 2);
  const cv::Mat1f plane = voter.plane(s);
  CHECK(plane(static_cast<int>(std::lround((e.y + r * ny) / l)), static_cast<int>(std::lround((e.x + r * nx) / l))) ==
        Approx(1.0f));
  CHECK(plane(static_cast<int>(std::lround((e.y - r * ny) / l)), static_cast<int>(std::lround((e.x - r * nx) / l))) ==
        Approx(1.0f));
}

TEST_CASE("votes falling outside the image are dropped, weights add up", "[voting]") {
  TipVoter voter(unblurred(), cv::Size(640, 480));
  const std::vector<VotingEdge> edges{{2.0f, 100.0f, static_cast<float>(std::numbers::pi / 2), 1.0f},
                                      {300.0f, 100.0f, 0.0f, 1.0f},
                                      {300.0f, 100.0f, 0.0f, 0.5f}};
  voter.accumulate(edges);
  // The first edge is vertical: its left vote leaves the image in every plane.
  const cv::Mat1f plane = voter.plane(0);
  CHECK(cv::sum(plane)[0] == Approx(1.0 + 2 * 1.5));
  CHECK(plane(103, 300) == Approx(1.5f));
}

TEST_CASE("eq 8: the blur spreads each vote with unit gain and a peak at its bin", "[voting]") {
  TipVoter voter(Params{}, cv::Size(640, 480));
  voter.accumulate(std::vector<VotingEdge>{{320.0f, 240.0f, 0.0f, 1.0f}});
  for (int s = 0; s < voter.plane_count(); ++s) {
    const cv::Mat1f plane = voter.plane(s);
    CHECK(cv::sum(plane)[0] == Approx(2.0).epsilon(1e-4));
    double max_value = 0.0;
    cv::Point at;
    cv::minMaxLoc(plane, nullptr, &max_value, nullptr, &at);
    const double l = voter.bin_length(s);
    CHECK(std::abs(at.x * l - 320.0) <= l / 2);
    CHECK(std::abs(std::abs(at.y * l - 240.0) - voter.radius(s)) <= l);
    CHECK(max_value < 1.0);
  }
}

TEST_CASE("n_theta and n_s of eq 9 scale the votes", "[voting]") {
  Params p = unblurred();
  Calibration cal{p, {}, std::vector<double>(8, 1.0), std::vector<double>(plane_count(p), 1.0)};
  cal.n_theta[4] = 3.0;  // centre of bin 4 of 8: theta = -pi/2 + 4.5 pi / 8
  cal.n_s[2] = 0.5;
  TipVoter voter(p, cv::Size(640, 480), cal);
  const float theta = static_cast<float>(-std::numbers::pi / 2 + 4.5 * std::numbers::pi / 8);
  voter.accumulate(std::vector<VotingEdge>{{320.0f, 240.0f, theta, 2.0f}});
  double max_value = 0.0;
  cv::minMaxLoc(voter.plane(2), nullptr, &max_value);
  CHECK(max_value == Approx(2.0 * 3.0 * 0.5));
  cv::minMaxLoc(voter.plane(3), nullptr, &max_value);
  CHECK(max_value == Approx(2.0 * 3.0));
  CHECK(interpolate_n_theta(cal.n_theta, theta + std::numbers::pi / 16) == Approx(2.0));
  CHECK(interpolate_n_theta(cal.n_theta, theta + std::numbers::pi) == Approx(3.0));
}

TEST_CASE("bad edges throw TipVoterError naming the edge", "[voting]") {
  TipVoter voter(Params{}, cv::Size(640, 480));
  const std::vector<VotingEdge> nan_edge{{1.0f, 2.0f, 0.0f, 1.0f}, {std::nanf(""), 2.0f, 0.0f, 1.0f}};
  CHECK_THROWS_WITH(voter.detect(nan_edge), Catch::Contains("edge 1") && Catch::Contains("non-finite"));
  const std::vector<VotingEdge> negative{{1.0f, 2.0f, 0.0f, -1.0f}};
  CHECK_THROWS_WITH(voter.detect(negative), Catch::Contains("negative weight"));
}

TEST_CASE("angles outside [-pi/2, pi/2] are the same line modulo pi", "[voting]") {
  TipVoter a(unblurred(), cv::Size(640, 480)), b(unblurred(), cv::Size(640, 480));
  a.accumulate(std::vector<VotingEdge>{{200.0f, 200.0f, 0.4f, 1.0f}});
  b.accumulate(std::vector<VotingEdge>{{200.0f, 200.0f, 0.4f + static_cast<float>(3 * std::numbers::pi), 1.0f}});
  for (int s = 0; s < a.plane_count(); ++s) CHECK(cv::norm(a.plane(s), b.plane(s), cv::NORM_INF) == 0.0);
}

TEST_CASE("a new frame replaces the previous frame's votes", "[voting]") {
  TipVoter voter(Params{}, cv::Size(640, 480));
  voter.accumulate(std::vector<VotingEdge>{{100.0f, 100.0f, 0.0f, 5.0f}});
  voter.accumulate(std::vector<VotingEdge>{{500.0f, 400.0f, 0.0f, 1.0f}});
  for (int s = 0; s < voter.plane_count(); ++s) CHECK(cv::sum(voter.plane(s))[0] == Approx(2.0).epsilon(1e-4));
  voter.accumulate({});
  for (int s = 0; s < voter.plane_count(); ++s) CHECK(cv::countNonZero(voter.plane(s)) == 0);
}
