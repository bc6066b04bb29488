#include <tipflow/edge_max/edge_max.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace tipflow::edge_max;

namespace {

std::vector<VotingEdge> sample_edges() {
  return {{10.0f, 10.0f, 0.0f, 1.0f},   {100.0f, 50.0f, 0.3f, 7.0f}, {104.0f, 52.0f, 0.3f, 6.5f},
          {300.0f, 200.0f, 1.0f, 5.0f}, {50.0f, 400.0f, -1.0f, 2.0f}};
}

}  // namespace

TEST_CASE("the edge with the most significant motion is the tip", "[edge_max]") {
  EdgeMaxDetector detector;
  const std::vector<Candidate>& c = detector.detect(sample_edges());
  REQUIRE(c.size() == 1);
  CHECK(c[0].u == 100.0);
  CHECK(c[0].v == 50.0);
  CHECK(c[0].score == 7.0);
  CHECK(c[0].scale < 0.0);
  CHECK(c[0].plane == -1);
}

TEST_CASE("top_k candidates with non-maximum suppression, best first", "[edge_max]") {
  Params p;
  p.top_k = 3;
  p.nms_radius = 10.0;
  EdgeMaxDetector detector(p);
  const std::vector<Candidate> c = detector.detect(sample_edges());
  REQUIRE(c.size() == 3);
  // (104, 52) is 4.5 px from the best edge and is suppressed.
  CHECK(c[0].score == 7.0);
  CHECK(c[1].score == 5.0);
  CHECK(c[2].score == 2.0);
  p.nms_radius = 0.0;
  EdgeMaxDetector dense(p);
  const std::vector<Candidate> d = dense.detect(sample_edges());
  REQUIRE(d.size() == 3);
  CHECK(d[1].score == 6.5);
}

TEST_CASE("equal scores keep the input order", "[edge_max]") {
  Params p;
  p.top_k = 2;
  EdgeMaxDetector detector(p);
  const std::vector<VotingEdge> ties{{1.0f, 1.0f, 0.0f, 3.0f}, {200.0f, 1.0f, 0.0f, 3.0f}, {400.0f, 1.0f, 0.0f, 3.0f}};
  const std::vector<Candidate> c = detector.detect(ties);
  REQUIRE(c.size() == 2);
  CHECK(c[0].u == 1.0);
  CHECK(c[1].u == 200.0);
}

TEST_CASE("no edges or only motionless edges give no candidate", "[edge_max]") {
  EdgeMaxDetector detector;
  CHECK(detector.detect({}).empty());
  const std::vector<VotingEdge> still{{5.0f, 5.0f, 0.0f, 0.0f}};
  CHECK(detector.detect(still).empty());
  Params p;
  p.min_score = 7.5;
  EdgeMaxDetector strict(p);
  CHECK(strict.detect(sample_edges()).empty());
}

TEST_CASE("a spatial prior restricts or reweights the search", "[edge_max]") {
  EdgeMaxDetector detector;
  SpatialPrior prior;
  prior.u = 290.0;
  prior.v = 210.0;
  prior.radius = 30.0;
  const std::vector<Candidate>& c = detector.detect(sample_edges(), &prior);
  REQUIRE(c.size() == 1);
  CHECK(c[0].u == 300.0);
  CHECK(c[0].score == 5.0);
  prior.radius = 0.0;
  prior.sigma = 50.0;
  const Candidate g = detector.detect(sample_edges(), &prior).at(0);
  CHECK(g.u == 300.0);
  CHECK(g.score == Approx(5.0 * std::exp(-200.0 / 5000.0)));
  prior.sigma = -1.0;
  CHECK_THROWS_AS(detector.detect(sample_edges(), &prior), EdgeMaxError);
}

TEST_CASE("bad params and bad edges throw EdgeMaxError", "[edge_max]") {
  Params p;
  p.top_k = 0;
  CHECK_THROWS_WITH(EdgeMaxDetector(p), Catch::Contains("top_k"));
  p = Params{};
  p.nms_radius = -2.0;
  CHECK_THROWS_WITH(EdgeMaxDetector(p), Catch::Contains("nms_radius"));
  EdgeMaxDetector detector;
  const std::vector<VotingEdge> bad{{1.0f, 1.0f, 0.0f, 1.0f}, {1.0f, INFINITY, 0.0f, 1.0f}};
  CHECK_THROWS_WITH(detector.detect(bad), Catch::Contains("edge 1"));
  const std::vector<VotingEdge> negative{{1.0f, 1.0f, 0.0f, -0.5f}};
  CHECK_THROWS_WITH(detector.detect(negative), Catch::Contains("negative weight"));
}
