// Figure 4: the scale-space planes side by side.
#include <tipflow/tip_voter/tip_voter.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace tipflow::tip_voter {

cv::Mat TipVoter::render_planes(bool per_plane_normalisation) const {
  const int c = plane_count();
  const int grid_cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(c))));
  const int grid_rows = (c + grid_cols - 1) / grid_cols;
  const cv::Size tile(std::max(1, image_size_.width / 2), std::max(1, image_size_.height / 2));
  cv::Mat mosaic = cv::Mat::zeros(grid_rows * tile.height, grid_cols * tile.width, CV_8U);
  double global_max = 0.0;
  for (int s = 0; s < c; ++s) {
    double m = 0.0;
    cv::minMaxLoc(plane(s), nullptr, &m);
    global_max = std::max(global_max, m);
  }
  cv::Mat scaled, resized;
  for (int s = 0; s < c; ++s) {
    double m = global_max;
    if (per_plane_normalisation) cv::minMaxLoc(plane(s), nullptr, &m);
    plane(s).convertTo(scaled, CV_8U, m > 0.0 ? 255.0 / m : 0.0);
    cv::resize(scaled, resized, tile, 0, 0, cv::INTER_AREA);
    resized.copyTo(mosaic(cv::Rect((s % grid_cols) * tile.width, (s / grid_cols) * tile.height, tile.width,
                                   tile.height)));
  }
  return mosaic;
}

}  // namespace tipflow::tip_voter
