#pragma once

// Bridges between msg::Image and cv::Mat. A source fills an Image once; every
// consumer then views its pixels in place.
#include <opencv2/core.hpp>

#include "tipflow/framework/messages.hpp"

namespace tipflow {

// A read-only cv::Mat header over the image's pixels: no copy is made, so the
// view must not outlive the message it looks into.
cv::Mat image_view(const msg::Image& image);

// Copies `pixels` (CV_8UC1 or CV_8UC3) into `image`, with its size and
// encoding; throws std::invalid_argument if the pixels do not fit.
void fill_image(msg::Image& image, const cv::Mat& pixels);

}  // namespace tipflow
