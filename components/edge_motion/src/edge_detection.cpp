#include "edge_detection.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#include <opencv2/core/hal/intrin.hpp>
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

int detect_edges(const cv::Mat& gray, const Params& params, int border, EdgeBuffers& buffers,
                 std::vector<EdgePoint>& edges) {
  // Canny from our own Sobel derivatives, so the gradient that gives theta is the one Canny used.
  cv::Mat &dx = buffers.dx, &dy = buffers.dy, &edge_map = buffers.map;
  cv::Sobel(gray, dx, CV_16S, 1, 0, params.canny_aperture, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(gray, dy, CV_16S, 0, 1, params.canny_aperture, 1, 0, cv::BORDER_REPLICATE);
  cv::Canny(dx, dy, edge_map, params.canny_low, params.canny_high, params.canny_l2_gradient);

  const int detected = cv::countNonZero(edge_map);
  edges.clear();
  const cv::Rect inner(border, border, gray.cols - 2 * border, gray.rows - 2 * border);
  if (inner.width <= 0 || inner.height <= 0) return detected;
  // Edges inside the border: all of them less the four strips along the sides.
  const int strips = cv::countNonZero(edge_map.rowRange(0, border)) +
                     cv::countNonZero(edge_map.rowRange(gray.rows - border, gray.rows)) +
                     cv::countNonZero(edge_map(cv::Rect(0, border, border, inner.height))) +
                     cv::countNonZero(edge_map(cv::Rect(gray.cols - border, border, border, inner.height)));
  const size_t n = static_cast<size_t>(detected - strips);
  const size_t keep = std::min(n, static_cast<size_t>(params.max_edges));
  edges.reserve(keep);
  if (keep == 0) return detected;
  // The k-th kept edge is the (k n / keep)-th inside one in raster order, found in one pass
  // over the map 16 pixels at a time: a block's edge count alone says whether it holds the
  // next wanted one (most blocks are empty or hold none).
  size_t index = 0, k = 0, wanted = 0;
  auto take = [&](int x, int y) {
    edges.push_back({x, y, edge_theta(dx.at<short>(y, x), dy.at<short>(y, x))});
    if (++k < keep) wanted = k * n / keep;
  };
  const int x_end = inner.x + inner.width;
  for (int y = inner.y; y < inner.y + inner.height && k < keep; ++y) {
    const uchar* row = edge_map.ptr<uchar>(y);
    int x = inner.x;
#if CV_SIMD128
    for (; x + 16 <= x_end && k < keep; x += 16) {
      auto bits = static_cast<unsigned>(cv::v_signmask(cv::v_load(row + x) != cv::v_setzero_u8()));
      // Without -mpopcnt, std::popcount is a library call: spare it for the empty blocks.
      if (bits == 0) continue;
      const auto count = static_cast<size_t>(std::popcount(bits));
      if (index + count <= wanted) {
        index += count;
        continue;
      }
      for (; bits != 0 && k < keep; bits &= bits - 1)
        if (index++ == wanted) take(x + std::countr_zero(bits), y);
    }
#endif
    for (; x < x_end && k < keep; ++x)
      if (row[x] && index++ == wanted) take(x, y);
  }
  return detected;
}

}  // namespace tipflow::edge_motion
