#include <tipflow/tip_voter/tip_voter.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

using namespace tipflow::tip_voter;

namespace {

std::string temp_file(const std::string& name) { return std::string(TIPFLOW_BINARY_DIR) + "/tip_voter_test_" + name; }

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST_CASE("after calibration a rotating half-plane responds alike at every angle and scale", "[calibration]") {
  const Params p;
  const Calibration cal = load_calibration(default_calibration_file(), p);
  TipVoter voter(p, cv::Size(cal.settings.canvas_width, cal.settings.canvas_height), cal);
  double lowest = 1e9, highest = 0.0;
  for (int k = 0; k < 36; ++k) {
    const double theta = -std::numbers::pi / 2 + k * std::numbers::pi / 36;
    std::vector<double> mean(voter.plane_count(), 0.0);
    // Offsets the calibration did not use.
    for (const double offset : {0.1, 0.35, 0.6, 0.85}) {
      const std::vector<double> r = half_plane_response(voter, cal.settings, theta, offset);
      for (int s = 0; s < voter.plane_count(); ++s) mean[s] += r[s] / 4.0;
    }
    for (int s = 0; s < voter.plane_count(); ++s) {
      INFO("theta " << theta << " plane " << s);
      CHECK(mean[s] == Approx(1.0).epsilon(0.05));
      lowest = std::min(lowest, mean[s]);
      highest = std::max(highest, mean[s]);
    }
  }
  WARN("calibrated half-plane response range " << lowest << " .. " << highest);
  SECTION("uncalibrated, the same pattern varies far more") {
    TipVoter raw(p, voter.image_size());
    const std::vector<double> flat = half_plane_response(raw, cal.settings, 0.0, 0.1);
    const std::vector<double> diagonal = half_plane_response(raw, cal.settings, std::numbers::pi / 4, 0.1);
    CHECK(diagonal[0] / flat[0] < 0.8);
    CHECK(flat.back() / flat.front() > 5.0);
  }
}

TEST_CASE("calibration settings grow the canvas for a large r_max, and calibrate with it", "[calibration]") {
  Params p;
  CHECK(calibration_settings_for(p).canvas_width == CalibrationSettings{}.canvas_width);
  p.r_max = 128.0;  // re-detection on a 1280-wide image
  CHECK_THROWS_WITH(calibrate(p), Catch::Contains("too small"));
  const CalibrationSettings st = calibration_settings_for(p);
  CHECK(st.canvas_width >= 631);  // what validate() asked for, each way
  CHECK(st.canvas_height > 480);
  const Calibration cal = calibrate(p, st);
  CHECK(cal.n_s.size() == static_cast<std::size_t>(plane_count(p)));
}

TEST_CASE("re-running the calibration reproduces the default file", "[calibration]") {
  const Calibration stored = load_calibration(default_calibration_file(), Params{});
  const Calibration fresh = calibrate(Params{});
  REQUIRE(fresh.n_theta.size() == stored.n_theta.size());
  REQUIRE(fresh.n_s.size() == stored.n_s.size());
  for (std::size_t k = 0; k < fresh.n_theta.size(); ++k) CHECK(fresh.n_theta[k] == Approx(stored.n_theta[k]).epsilon(1e-6));
  for (std::size_t s = 0; s < fresh.n_s.size(); ++s) CHECK(fresh.n_s[s] == Approx(stored.n_s[s]).epsilon(1e-6));
}

TEST_CASE("calibration files round trip and refuse other params", "[calibration]") {
  Params p;
  p.r_min = 4.0;
  p.r_max = 24.0;
  p.ratio = 1.5;
  CalibrationSettings st;
  st.orientations = 24;
  st.offsets = 2;
  const Calibration cal = calibrate(p, st);
  const std::string path = temp_file("round_trip.yaml");
  write_calibration(path, cal);
  const Calibration back = load_calibration(path, p);
  CHECK(back.params.c == plane_count(p));
  CHECK(back.settings.orientations == 24);
  CHECK(back.settings.offsets == 2);
  REQUIRE(back.n_theta.size() == cal.n_theta.size());
  for (std::size_t k = 0; k < cal.n_theta.size(); ++k) CHECK(back.n_theta[k] == Approx(cal.n_theta[k]).epsilon(1e-10));
  REQUIRE(back.n_s.size() == cal.n_s.size());
  for (std::size_t s = 0; s < cal.n_s.size(); ++s) CHECK(back.n_s[s] == Approx(cal.n_s[s]).epsilon(1e-10));

  Params other = p;
  other.r_max = 30.0;
  CHECK_THROWS_WITH(load_calibration(path, other), Catch::Contains("other Params") && Catch::Contains(path));
  CHECK_THROWS_WITH(TipVoter(other, cv::Size(640, 480), cal), Catch::Contains("other Params"));
  Params cosmetic = p;
  cosmetic.top_k = 9;
  cosmetic.refine = true;
  CHECK_NOTHROW(TipVoter(cosmetic, cv::Size(640, 480), back));
  std::remove(path.c_str());
}

TEST_CASE("broken calibration files give clear errors", "[calibration]") {
  CHECK_THROWS_WITH(load_calibration(temp_file("does_not_exist.yaml")), Catch::Contains("cannot open"));
  const std::string path = temp_file("broken.yaml");
  write_text(path, "format: something-else\n");
  CHECK_THROWS_WITH(load_calibration(path), Catch::Contains("'format'"));
  const std::string good_params =
      "format: tipflow-tip-voter-calibration/1\n"
      "params: {r_min: 3, r_max: 40, c: 3, beta: 1, blur_sigma: 1, blur_truncation: 2}\n"
      "settings: {orientations: 4, offsets: 1, canvas_width: 640, canvas_height: 480, half_length: 120}\n";
  write_text(path, good_params + "n_theta: [1, 1, 1, 1]\nn_s: [1, 1]\n");
  CHECK_THROWS_WITH(load_calibration(path), Catch::Contains("'n_s' has 2 values, expected 3"));
  write_text(path, good_params + "n_theta: [1, 1, 1, -1]\nn_s: [1, 1, 1]\n");
  CHECK_THROWS_WITH(load_calibration(path), Catch::Contains("positive"));
  write_text(path, good_params + "n_theta: [1, 1, 1, 1]\n");
  CHECK_THROWS_WITH(load_calibration(path), Catch::Contains("missing key 'n_s'"));
  write_text(path, good_params + "n_theta: [1, x, 1, 1]\nn_s: [1, 1, 1]\n");
  CHECK_THROWS_WITH(load_calibration(path), Catch::Contains("malformed"));
  write_text(path, good_params + "n_theta: [1, 1, 1, 1]\nn_s: [1, 1, 1]\n");
  CHECK(load_calibration(path).n_s.size() == 3);
  std::remove(path.c_str());
}

TEST_CASE("calibration settings are checked", "[calibration]") {
  CalibrationSettings st;
  st.canvas_width = 200;
  CHECK_THROWS_WITH(calibrate(Params{}, st), Catch::Contains("too small"));
  st = CalibrationSettings{};
  st.orientations = 2;
  CHECK_THROWS_WITH(calibrate(Params{}, st), Catch::Contains("orientations"));
}

TEST_CASE("a half-plane boundary is rasterised one edge pixel per column or row", "[calibration]") {
  const cv::Size size(640, 480);
  const std::vector<VotingEdge> flat = half_plane_edges(size, 0.0, 0.0);
  CHECK(flat.size() == 640);
  for (const VotingEdge& e : flat) CHECK(e.y == 240.0f);  // floor(239.5 + 0.5)
  const std::vector<VotingEdge> steep = half_plane_edges(size, 1.3, 0.0);
  CHECK(steep.size() == 480);
  for (const VotingEdge& e : steep) {
    // Distance from the line through the centre along (cos 1.3, sin 1.3).
    const double d = -(e.x - 319.5) * std::sin(1.3) + (e.y - 239.5) * std::cos(1.3);
    CHECK(std::abs(d) <= 0.5);
    CHECK(e.theta == Approx(1.3f));
  }
}
