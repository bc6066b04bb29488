#include <tipflow/tip_voter/params.hpp>
#include <tipflow/tip_voter/tip_voter.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace tipflow::tip_voter;

TEST_CASE("eq 3 and eq 4: radii are log-spaced from r_min to r_max", "[params]") {
  Params p;
  p.r_min = 2.0;
  p.r_max = 32.0;
  p.c = 5;
  const std::vector<double> r = scale_radii(p);
  REQUIRE(r.size() == 5);
  CHECK(r[0] == Approx(2.0));
  CHECK(r[1] == Approx(4.0));
  CHECK(r[2] == Approx(8.0));
  CHECK(r[3] == Approx(16.0));
  CHECK(r[4] == Approx(32.0));
  CHECK(scale_ratio(p) == Approx(2.0));
  CHECK(scale_radius(p, 2.5) == Approx(4.0 * std::sqrt(2.0)));
}

TEST_CASE("eq 5: the plane count follows from the desired ratio", "[params]") {
  Params p;
  p.r_min = 2.0;
  p.r_max = 32.0;
  p.ratio = 2.0;
  CHECK(plane_count(p) == 5);
  p.ratio = 1.9;  // log_1.9(16) + 1 = 5.32
  CHECK(plane_count(p) == 5);
  p.ratio = 1.7;  // log_1.7(16) + 1 = 6.23
  CHECK(plane_count(p) == 6);
  const Params defaults;
  CHECK(plane_count(defaults) == 11);  // round(log_1.3(40 / 3) + 1) = round(10.87)
  CHECK(scale_ratio(defaults) == Approx(std::pow(40.0 / 3.0, 0.1)));
}

TEST_CASE("l_s = ceil(beta (r_{s+0.5} - r_{s-0.5}))", "[params]") {
  Params p;
  p.r_min = 2.0;
  p.r_max = 32.0;
  p.c = 5;
  // r_{s+-0.5} = r_s 2^{+-1/2}, so the width is r_s / sqrt(2).
  CHECK(bin_lengths(p) == std::vector<int>{2, 3, 6, 12, 23});
  p.beta = 0.5;
  CHECK(bin_lengths(p) == std::vector<int>{1, 2, 3, 6, 12});
  CHECK(bin_lengths(Params{}) == std::vector<int>{1, 2, 2, 2, 3, 3, 4, 5, 7, 9, 11});
}

TEST_CASE("bad params throw TipVoterError naming the field", "[params]") {
  auto rejects = [](auto change, const char* field) {
    Params p;
    change(p);
    CHECK_THROWS_WITH(validate(p), Catch::Contains(field));
    CHECK_THROWS_AS(TipVoter(p, cv::Size(64, 48)), TipVoterError);
  };
  rejects([](Params& p) { p.r_min = 0.0; }, "r_min");
  rejects([](Params& p) { p.r_max = 2.0; }, "r_max");
  rejects([](Params& p) { p.c = 1; }, "c must");
  rejects([](Params& p) { p.ratio = 1.0; }, "ratio");
  rejects([](Params& p) { p.ratio = 1e6; }, "ratio");
  rejects([](Params& p) { p.beta = -1.0; }, "beta");
  rejects([](Params& p) { p.blur_sigma = std::nan(""); }, "blur_sigma");
  rejects([](Params& p) { p.blur_truncation = 0.0; }, "blur_truncation");
  rejects([](Params& p) { p.top_k = 0; }, "top_k");
  rejects([](Params& p) { p.nms_radius = -1.0; }, "nms_radius");
  CHECK_NOTHROW(validate(Params{}));
  CHECK_THROWS_AS(TipVoter(Params{}, cv::Size(0, 48)), TipVoterError);
}
