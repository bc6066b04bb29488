#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tipflow::edge_motion::testing {

// A smooth multi-scale random texture: blobs of several sizes give edges at many angles.
inline cv::Mat textured_frame(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat acc(size, CV_32F, cv::Scalar(0));
  for (int cell : {32, 12, 4}) {
    cv::Mat coarse(size.height / cell + 2, size.width / cell + 2, CV_32F), up;
    rng.fill(coarse, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::resize(coarse, up, cv::Size(), cell, cell, cv::INTER_CUBIC);
    acc += up(cv::Rect(cv::Point(0, 0), size)) * (cell / 32.0 + 0.4);
  }
  cv::Mat out;
  cv::normalize(acc, acc, 20, 235, cv::NORM_MINMAX);
  acc.convertTo(out, CV_8U);
  return out;
}

// prev warped by W (x_cur = W [x_prev; 1]), as a camera would see a globally moving scene.
inline cv::Mat warped(const cv::Mat& prev, const cv::Matx23d& W) {
  cv::Mat cur;
  cv::warpAffine(prev, cur, W, prev.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return cur;
}

}  // namespace tipflow::edge_motion::testing
