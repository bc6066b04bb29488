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

// The factor s <= 1 by which a width x height BGR image must shrink (each side
// rounded down) to fit msg::Image's fixed capacity; 1 when it fits as it is.
// Sources of larger images (a 1080p sequence) publish them resized by s, with
// K resized alike (see resized_pixel).
double fit_scale(int width, int height);

// The size a width x height image is published at: each side times fit_scale
// (or smaller, when max_width > 0 asks for at most that width), rounded down;
// the exact factors per axis are then fitted.width / width and
// fitted.height / height. With `upscale` > 1 the image is first enlarged by
// that factor (each side rounded), then fitted the same way.
cv::Size fitted_size(int width, int height, int max_width = 0, double upscale = 1.0);

// Where pixel coordinate x (0 = centre of the first pixel) lands in an image
// resized by s, and back: x' = (x + 0.5) s - 0.5.
inline double resized_pixel(double x, double s) { return (x + 0.5) * s - 0.5; }
inline double original_pixel(double x_resized, double s) { return (x_resized + 0.5) / s - 0.5; }

}  // namespace tipflow
