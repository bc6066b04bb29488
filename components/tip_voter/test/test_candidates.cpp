#include <tipflow/tip_voter/tip_voter.hpp>

#include "synthetic_edges.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace tipflow::tip_voter;
using tipflow::tip_voter::testing::disc_edges;

namespace {

TipVoter calibrated_voter(Params p = Params{}) {
  return TipVoter(p, cv::Size(640, 480), load_calibration(default_calibration_file(), p));
}

std::vector<VotingEdge> three_discs() {
  std::vector<VotingEdge> edges = disc_edges(150.0, 150.0, 12.0, 3.0f);
  for (const VotingEdge& e : disc_edges(450.0, 300.0, 12.0, 2.0f)) edges.push_back(e);
  for (const VotingEdge& e : disc_edges(300.0, 400.0, 12.0, 1.0f)) edges.push_back(e);
  return edges;
}

}  // namespace

TEST_CASE("candidates are distinct scale-space maxima, best first", "[candidates]") {
  Params p;
  p.top_k = 3;
  p.nms_radius = 40.0;
  TipVoter voter = calibrated_voter(p);
  const std::vector<Candidate> c = voter.detect(three_discs());
  REQUIRE(c.size() == 3);
  CHECK(std::hypot(c[0].u - 150.0, c[0].v - 150.0) < 5.0);
  CHECK(std::hypot(c[1].u - 450.0, c[1].v - 300.0) < 5.0);
  CHECK(std::hypot(c[2].u - 300.0, c[2].v - 400.0) < 5.0);
  CHECK(c[0].score > c[1].score);
  CHECK(c[1].score > c[2].score);
  for (const Candidate& k : c) CHECK(k.scale == Approx(voter.radius(k.plane)));

  SECTION("the best candidate is the strongest bin of all planes") {
    double best = 0.0;
    for (int s = 0; s < voter.plane_count(); ++s) {
      double m = 0.0;
      cv::minMaxLoc(voter.plane(s), nullptr, &m);
      best = std::max(best, m);
    }
    CHECK(c[0].score == Approx(best));
  }
}

TEST_CASE("non-maximum suppression keeps candidates nms_radius apart", "[candidates]") {
  Params p;
  p.top_k = 20;
  p.nms_radius = 25.0;
  TipVoter voter = calibrated_voter(p);
  std::mt19937 rng(3);
  const std::vector<Candidate> c = voter.detect(tipflow::tip_voter::testing::random_edges(rng, 3000, 640, 480));
  REQUIRE(c.size() == 20);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i > 0) CHECK(c[i - 1].score >= c[i].score);
    for (std::size_t j = 0; j < i; ++j) CHECK(std::hypot(c[i].u - c[j].u, c[i].v - c[j].v) >= 25.0);
  }
  p.nms_radius = 0.0;
  TipVoter dense = calibrated_voter(p);
  const std::vector<Candidate> d = dense.detect(tipflow::tip_voter::testing::random_edges(rng, 3000, 640, 480));
  REQUIRE(d.size() == 20);
}

TEST_CASE("no edges, no candidates, and min_score filters weak ones", "[candidates]") {
  TipVoter voter = calibrated_voter();
  CHECK(voter.detect({}).empty());
  const double best = voter.detect(three_discs()).at(0).score;
  Params p;
  p.min_score = best * 0.8;
  TipVoter strict = calibrated_voter(p);
  CHECK(strict.detect(three_discs()).size() == 1);
}

TEST_CASE("a spatial prior re-detects the tip near a prediction", "[candidates]") {
  TipVoter voter = calibrated_voter();
  SpatialPrior prior;
  prior.u = 300.0;
  prior.v = 390.0;
  SECTION("hard region of interest") {
    prior.radius = 40.0;
    const std::vector<Candidate>& c = voter.detect(three_discs(), &prior);
    REQUIRE_FALSE(c.empty());
    CHECK(std::hypot(c[0].u - 300.0, c[0].v - 400.0) < 5.0);
    for (const Candidate& k : c) CHECK(std::hypot(k.u - prior.u, k.v - prior.v) <= 40.0);
  }
  SECTION("Gaussian weight") {
    prior.sigma = 60.0;
    const std::vector<Candidate>& c = voter.detect(three_discs(), &prior);
    REQUIRE_FALSE(c.empty());
    CHECK(std::hypot(c[0].u - 300.0, c[0].v - 400.0) < 5.0);
    CHECK(prior_weight(prior, 300.0, 450.0) == Approx(std::exp(-60.0 * 60.0 / (2 * 60.0 * 60.0))));
  }
  SECTION("per-pixel weight map") {
    prior.weight = cv::Mat1f(480, 640, 1.0f);
    prior.weight(cv::Rect(0, 0, 640, 240)) = 0.1f;
    const std::vector<Candidate>& c = voter.detect(three_discs(), &prior);
    REQUIRE_FALSE(c.empty());
    CHECK(std::hypot(c[0].u - 450.0, c[0].v - 300.0) < 5.0);
  }
  SECTION("a bad prior throws") {
    prior.weight = cv::Mat1f(10, 10, 1.0f);
    CHECK_THROWS_WITH(voter.detect(three_discs(), &prior), Catch::Contains("weight map"));
    prior.weight.release();
    prior.radius = -1.0;
    CHECK_THROWS_AS(voter.detect(three_discs(), &prior), TipVoterError);
  }
}

TEST_CASE("sub-bin refinement locates discs more precisely", "[candidates]") {
  Params refined_params;
  refined_params.refine = true;
  TipVoter paper = calibrated_voter(), refined = calibrated_voter(refined_params);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> centre(150.0, 350.0), radius(6.0, 30.0);
  double paper_error = 0.0, refined_error = 0.0, paper_scale = 0.0, refined_scale = 0.0;
  const int trials = 40;
  for (int i = 0; i < trials; ++i) {
    const double cx = centre(rng), cy = centre(rng), r = radius(rng);
    const std::vector<VotingEdge> edges = disc_edges(cx, cy, r);
    const Candidate a = paper.detect(edges).at(0), b = refined.detect(edges).at(0);
    CHECK(a.plane == b.plane);
    paper_error += std::hypot(a.u - cx, a.v - cy) / trials;
    refined_error += std::hypot(b.u - cx, b.v - cy) / trials;
    paper_scale += std::abs(std::log(a.scale / r)) / trials;
    refined_scale += std::abs(std::log(b.scale / r)) / trials;
  }
  INFO("mean centre error paper " << paper_error << " px, refined " << refined_error << " px; mean |log scale "
                                  "error| paper " << paper_scale << ", refined " << refined_scale);
  CHECK(refined_error < paper_error);
  CHECK(refined_scale < paper_scale);
}

TEST_CASE("detect with another image size re-allocates the planes", "[candidates]") {
  TipVoter voter = calibrated_voter();
  const std::vector<VotingEdge> edges = disc_edges(100.0, 80.0, 10.0);
  const Candidate a = voter.detect(edges).at(0);
  const Candidate b = voter.detect(edges, cv::Size(320, 240)).at(0);
  CHECK(voter.image_size() == cv::Size(320, 240));
  CHECK(b.u == Approx(a.u));
  CHECK(b.v == Approx(a.v));
  CHECK(voter.plane(0).cols == 320);
}
