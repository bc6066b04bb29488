#pragma once

// Small PNG charts for the paper's figures, drawn with OpenCV: grouped bar
// charts (Figures 8, 9, 11) and line charts (errors over time). Debian has
// no C++ plotting library, so these few drawing calls are written here.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tipflow::behaviour {

struct BarSeries {
  std::string name;
  std::vector<double> values;  // one per group; NaN = no bar
  cv::Scalar color;
};

cv::Mat bar_chart(const std::string& title, const std::string& y_label, const std::vector<std::string>& groups,
                  const std::vector<BarSeries>& series, cv::Size size = {720, 420});

struct LineSeries {
  std::string name;
  std::vector<double> x, y;
  cv::Scalar color;
};

cv::Mat line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                   const std::vector<LineSeries>& series, cv::Size size = {720, 420});

// Writes a PNG; throws std::runtime_error naming the path on failure.
void save_png(const std::string& path, const cv::Mat& image);

}  // namespace tipflow::behaviour
