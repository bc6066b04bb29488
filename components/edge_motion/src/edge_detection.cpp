#include "edge_detection.hpp"

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace tipflow::edge_motion {

namespace {

// The gradient points across the edge; the edge runs a quarter turn from it. Angles are in the
// image's (u, v) axes, the convention of the voter's eq 6, folded to [-pi/2, pi/2] since an edge
// has no sign.
float edge_theta(short gx, short gy) {
  constexpr float pi = std::numbers::pi_v<float>;
  float theta = std::atan2(static_cast<float>(gy), static_cast<float>(gx)) + pi / 2.0f;
  if (theta > pi / 2.0f) theta -= pi;
  return theta;
}

}  // namespace

int detect_edges(const cv::Mat& gray, const Params& params, int border, std::vector<EdgePoint>& edges) {
  // Canny from our own Sobel derivatives, so the gradient that gives theta is the one Canny used.
  cv::Mat dx, dy, edge_map;
  cv::Sobel(gray, dx, CV_16S, 1, 0, params.canny_aperture, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(gray, dy, CV_16S, 0, 1, params.canny_aperture, 1, 0, cv::BORDER_REPLICATE);
  cv::Canny(dx, dy, edge_map, params.canny_low, params.canny_high, params.canny_l2_gradient);

  const int detected = cv::countNonZero(edge_map);
  std::vector<cv::Point> inside;
  inside.reserve(static_cast<size_t>(detected));
  for (int y = border; y < gray.rows - border; ++y) {
    const uchar* row = edge_map.ptr<uchar>(y);
    for (int x = border; x < gray.cols - border; ++x)
      if (row[x]) inside.emplace_back(x, y);
  }

  const size_t n = inside.size();
  const size_t keep = std::min(n, static_cast<size_t>(params.max_edges));
  edges.clear();
  edges.reserve(keep);
  for (size_t k = 0; k < keep; ++k) {
    const cv::Point& q = inside[k * n / keep];
    edges.push_back({q.x, q.y, edge_theta(dx.at<short>(q), dy.at<short>(q))});
  }
  return detected;
}

}  // namespace tipflow::edge_motion
