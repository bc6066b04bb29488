#include <catch2/catch.hpp>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "tipflow/behaviour/plot.hpp"

using namespace tipflow::behaviour;

TEST_CASE("a bar chart draws bars with heights in proportion") {
  cv::Mat img = bar_chart("t", "px", {"a", "b"}, {{"s", {1.0, 2.0}, {0, 0, 255}}});
  REQUIRE(img.type() == CV_8UC3);
  // Count red pixels per half: the second bar is twice as tall.
  auto red_in = [&](int x0, int x1) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = x0; x < x1; ++x) {
        const auto p = img.at<cv::Vec3b>(y, x);
        n += p[2] == 255 && p[0] == 0 && p[1] == 0;
      }
    return n;
  };
  const int mid = 70 + (img.cols - 90) / 2;
  const int a = red_in(70, mid), b = red_in(mid, img.cols - 20);
  REQUIRE(a > 0);
  CHECK(double(b) / a == Approx(2.0).epsilon(0.08));
}

TEST_CASE("charts save as PNG, and a bad path is an error") {
  const auto p = std::filesystem::temp_directory_path() / "tipflow_plot_test.png";
  save_png(p.string(), line_chart("t", "x", "y", {{"s", {0, 1, 2}, {0, 1, 4}, {0, 0, 0}}}));
  CHECK(cv::imread(p.string()).cols == 720);
  CHECK_THROWS_WITH(save_png("/nonexistent/dir/x.png", cv::Mat(10, 10, CV_8UC3)),
                    Catch::Contains("/nonexistent/dir/x.png"));
}
