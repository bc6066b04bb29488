#include <catch2/catch.hpp>

#include "test_support.hpp"
#include "tipflow/sequence_io/estimate.hpp"

using namespace tipflow::sequence_io;
using namespace tipflow::sequence_io::test;
using Catch::Matchers::Contains;

TEST_CASE("estimate: write then read is exact, with and without covariance", "[estimate]") {
  TempDir dir;
  const auto file = dir.path() / "estimate.yaml";
  EstimateFile e;
  e.tip_hand = Eigen::Vector3d(0.01, -1.0 / 7.0, 0.2999999999999999);
  Eigen::Matrix3d cov;
  cov << 1e-6, 2e-7, 0, 2e-7, 3e-6, -1e-8, 0, -1e-8, 4.000000000000001e-6;
  e.covariance = cov;
  e.detections_used = 187;
  e.detections_total = 200;
  e.reprojection_rms_px = 3.1;
  e.notes = {"few distinct views: only 2", "quote \" and: colon", "- dash"};
  write_estimate(file, e);
  CHECK_THAT(read_text(file), Contains("detections_used: 187\n") && Contains("reprojection_rms_px: 3.1\n"));
  const EstimateFile got = read_estimate(file);
  CHECK(got.tip_hand == e.tip_hand);
  REQUIRE(got.covariance.has_value());
  CHECK(*got.covariance == cov);
  CHECK(got.detections_used == 187);
  CHECK(got.detections_total == 200);
  CHECK(got.reprojection_rms_px == 3.1);
  CHECK(got.notes == e.notes);

  e.covariance.reset();
  e.notes.clear();
  write_estimate(file, e);
  const EstimateFile bare = read_estimate(file);
  CHECK_FALSE(bare.covariance.has_value());
  CHECK(bare.notes.empty());
  CHECK_THAT(read_text(file), !Contains("covariance"));
}

TEST_CASE("estimate: the spec example reads, unknown keys ignored", "[estimate]") {
  TempDir dir;
  const auto file = dir.path() / "estimate.yaml";
  write_text(file, "tip_hand: [0.01, 0.02, 0.25]\ndetections_used: 187\ndetections_total: 200\n"
                   "reprojection_rms_px: 3.1\nwarnings: [too few views]\n");
  const EstimateFile e = read_estimate(file);
  CHECK(e.tip_hand == Eigen::Vector3d(0.01, 0.02, 0.25));
  CHECK(e.detections_total == 200);
}

TEST_CASE("estimate: malformed files name the key and line", "[estimate]") {
  TempDir dir;
  const auto file = dir.path() / "estimate.yaml";
  const std::string good = "tip_hand: [0.01, 0.02, 0.25]\ncovariance: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                           "detections_used: 187\ndetections_total: 200\nreprojection_rms_px: 3.1\n";
  auto expect = [&](const std::string& text, const std::string& key, int line) {
    write_text(file, text);
    try {
      read_estimate(file);
      FAIL("read_estimate accepted a malformed file");
    } catch (const SequenceError& e) {
      INFO(e.what());
      CHECK_THAT(e.what(), Contains(file.string() + ":" + std::to_string(line) + ":"));
      CHECK_THAT(e.what(), Contains("key '" + key));
    }
  };
  expect(replace_once(good, "tip_hand: [0.01, 0.02, 0.25]\n", ""), "tip_hand", 1);
  expect(replace_once(good, "0.02, 0.25]", "0.25]"), "tip_hand", 1);
  expect(replace_once(good, "0, 0, 0, 1]", "0, 0, 1]"), "covariance", 2);
  expect(replace_once(good, "200", "many"), "detections_total", 4);
  expect(replace_once(good, "187", "201"), "detections_used", 3);
  expect(replace_once(good, "3.1", "-3.1"), "reprojection_rms_px", 5);
  expect(replace_once(good, "reprojection_rms_px: 3.1\n", ""), "reprojection_rms_px", 1);
  EstimateFile bad;
  bad.detections_used = 3;
  CHECK_THROWS_WITH(write_estimate(file, bad), Contains("detections_used"));
}
