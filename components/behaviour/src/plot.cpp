#include "tipflow/behaviour/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace tipflow::behaviour {
namespace {

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kWhite(255, 255, 255);
constexpr int kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;

double nice_ceiling(double v) {
  if (!(v > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= v) return m * p;
  return 10 * p;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, std::abs(v) >= 100 || v == std::floor(v) ? "%.0f" : "%.2g", v);
  return b;
}

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.45, int align = 0) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (align == 1) p.x -= sz.width / 2;
  if (align == 2) p.x -= sz.width;
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1, cv::LINE_AA);
}

// Axes with a y scale from 0 (or y_min) to y_max; returns the plot rectangle.
cv::Rect axes(cv::Mat& img, const std::string& title, const std::string& y_label, double y_min, double y_max) {
  const cv::Rect r(kLeft, kTop, img.cols - kLeft - kRight, img.rows - kTop - kBottom);
  text(img, title, {img.cols / 2, 24}, 0.6, 1);
  for (int i = 0; i <= 5; ++i) {
    const int y = r.y + r.height - i * r.height / 5;
    cv::line(img, {r.x, y}, {r.x + r.width, y}, kGrid, 1);
    text(img, fmt(y_min + (y_max - y_min) * i / 5), {r.x - 6, y + 4}, 0.4, 2);
  }
  cv::rectangle(img, r, kInk, 1);
  cv::Mat label(24, r.height, CV_8UC3, kWhite);
  text(label, y_label, {r.height / 2, 17}, 0.45, 1);
  cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
  label.copyTo(img(cv::Rect(4, r.y, 24, r.height)));
  return r;
}

void legend(cv::Mat& img, const std::vector<std::pair<std::string, cv::Scalar>>& items) {
  int x = kLeft;
  for (const auto& [name, color] : items) {
    cv::rectangle(img, {x, img.rows - 20}, {x + 12, img.rows - 8}, color, cv::FILLED);
    text(img, name, {x + 16, img.rows - 9}, 0.42);
    x += 30 + static_cast<int>(name.size()) * 8;
  }
}

}  // namespace

cv::Mat bar_chart(const std::string& title, const std::string& y_label, const std::vector<std::string>& groups,
                  const std::vector<BarSeries>& series, cv::Size size) {
  cv::Mat img(size, CV_8UC3, kWhite);
  double top = 0;
  for (const auto& s : series)
    for (double v : s.values)
      if (std::isfinite(v)) top = std::max(top, v);
  const double y_max = nice_ceiling(top * 1.1);
  const cv::Rect r = axes(img, title, y_label, 0, y_max);
  const int n = static_cast<int>(groups.size()), k = static_cast<int>(series.size());
  if (n == 0 || k == 0) return img;
  const double group_w = static_cast<double>(r.width) / n, bar_w = group_w * 0.8 / k;
  for (int g = 0; g < n; ++g) {
    text(img, groups[g], {r.x + static_cast<int>((g + 0.5) * group_w), r.y + r.height + 18}, 0.45, 1);
    for (int s = 0; s < k; ++s) {
      if (g >= static_cast<int>(series[s].values.size())) continue;
      const double v = series[s].values[g];
      if (!std::isfinite(v)) continue;
      const int x0 = r.x + static_cast<int>(g * group_w + group_w * 0.1 + s * bar_w);
      const int h = static_cast<int>(std::round(r.height * v / y_max));
      cv::rectangle(img, {x0, r.y + r.height - h}, {x0 + static_cast<int>(bar_w) - 2, r.y + r.height}, series[s].color,
                    cv::FILLED);
      text(img, fmt(v), {x0 + static_cast<int>(bar_w / 2), r.y + r.height - h - 4}, 0.35, 1);
    }
  }
  std::vector<std::pair<std::string, cv::Scalar>> items;
  for (const auto& s : series) items.emplace_back(s.name, s.color);
  legend(img, items);
  return img;
}

cv::Mat line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                   const std::vector<LineSeries>& series, cv::Size size) {
  cv::Mat img(size, CV_8UC3, kWhite);
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min, top = 0;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x_min = std::min(x_min, s.x[i]);
      x_max = std::max(x_max, s.x[i]);
      top = std::max(top, s.y[i]);
    }
  if (!(x_max > x_min)) {
    x_min = 0;
    x_max = 1;
  }
  const double y_max = nice_ceiling(top * 1.05);
  const cv::Rect r = axes(img, title, y_label, 0, y_max);
  text(img, x_label, {r.x + r.width / 2, r.y + r.height + 36}, 0.45, 1);
  text(img, fmt(x_min), {r.x, r.y + r.height + 18}, 0.4, 1);
  text(img, fmt(x_max), {r.x + r.width, r.y + r.height + 18}, 0.4, 1);
  auto to_px = [&](double x, double y) {
    return cv::Point(r.x + static_cast<int>((x - x_min) / (x_max - x_min) * r.width),
                     r.y + r.height - static_cast<int>(std::min(y, y_max) / y_max * r.height));
  };
  for (const auto& s : series)
    for (std::size_t i = 1; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.y[i - 1]) && std::isfinite(s.y[i]))
        cv::line(img, to_px(s.x[i - 1], s.y[i - 1]), to_px(s.x[i], s.y[i]), s.color, 2, cv::LINE_AA);
  std::vector<std::pair<std::string, cv::Scalar>> items;
  for (const auto& s : series) items.emplace_back(s.name, s.color);
  legend(img, items);
  return img;
}

void save_png(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
  }
  if (!ok) throw std::runtime_error("cannot write the plot '" + path + "'");
}

}  // namespace tipflow::behaviour
