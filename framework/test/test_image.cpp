// msg::Image and cv::Mat: filling, viewing, and fitting larger frames.
#include <catch2/catch.hpp>

#include "tipflow/framework/image.hpp"

using namespace tipflow;

TEST_CASE("fit_scale: frames that fit stay, larger ones shrink to just within the capacity") {
  const double capacity = static_cast<double>(msg::Image().data().size());
  CHECK(fit_scale(640, 480) == 1.0);
  CHECK(fit_scale(1280, 960) == 1.0);
  CHECK(fitted_size(1280, 960) == cv::Size(1280, 960));
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1600, 1200}, {1920, 1080}, {4000, 3000}, {1281, 960}}) {
    const cv::Size f = fitted_size(w, h);
    CAPTURE(w, h, f.width, f.height);
    CHECK(fit_scale(w, h) < 1.0);
    CHECK(3.0 * f.width * f.height <= capacity);
    CHECK(3.0 * f.width * f.height > 0.98 * capacity);
    CHECK(std::abs(static_cast<double>(f.width) / f.height - static_cast<double>(w) / h) < 0.01);
    msg::Image m;
    CHECK_NOTHROW(fill_image(m, cv::Mat(f, CV_8UC3, cv::Scalar(7, 8, 9))));
  }
  // max_width asks for smaller frames still; it never enlarges.
  CHECK(fitted_size(1600, 1200, 640) == cv::Size(640, 480));
  CHECK(fitted_size(320, 240, 640) == cv::Size(320, 240));
  // upscale enlarges first (tipflow detect's second look at small frames),
  // and the result is still fitted to the capacity and to max_width.
  CHECK(fitted_size(320, 240, 0, 1.5) == cv::Size(480, 360));
  CHECK(fitted_size(321, 241, 0, 1.5) == cv::Size(482, 362));
  CHECK(fitted_size(320, 240, 400, 1.5) == cv::Size(400, 300));
  CHECK(fitted_size(1280, 960, 0, 1.5) == fitted_size(1920, 1440));
  CHECK(fitted_size(320, 240, 0, 1.0) == cv::Size(320, 240));
}

TEST_CASE("resized_pixel and original_pixel keep pixel centres and invert each other") {
  // The centre of the first pixel of a 2x-reduced image covers the first two pixels.
  CHECK(resized_pixel(0.5, 0.5) == Approx(0.0));
  CHECK(original_pixel(0.0, 0.5) == Approx(0.5));
  for (const double x : {-0.5, 0.0, 3.25, 639.5})
    for (const double s : {0.2, 0.5, 0.8})
      CHECK(original_pixel(resized_pixel(x, s), s) == Approx(x).margin(1e-9));
}

TEST_CASE("fill_image refuses a frame beyond the capacity, naming its size") {
  msg::Image m;
  try {
    fill_image(m, cv::Mat(1200, 1600, CV_8UC3, cv::Scalar(0)));
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("1600x1200"));
  }
}
