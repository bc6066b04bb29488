#pragma once

#include <vector>

#include <opencv2/core.hpp>

// Procedural textures, drawn once when a model is built. Rows follow v with
// row 0 at v = 1 (the distal end), columns follow u around the axis.
namespace tipflow::camera::detail {

cv::Mat plain(const cv::Scalar& bgr, double grain, int seed);
cv::Mat bottle_label();
cv::Mat cup_print();
cv::Mat wood_grain(const cv::Scalar& bgr, int seed);
cv::Mat bristles();
cv::Mat grip_flutes(const cv::Scalar& bgr, int flutes);
cv::Mat brushed_metal(const cv::Scalar& bgr);
cv::Mat marker_barrel();
// Skin of the fist with finger creases at the given v (0..1) on the finger
// side of the fist (u within finger_half_width of u = 0).
cv::Mat fist_skin(const std::vector<double>& crease_v, double finger_half_width);
cv::Mat sleeve_fabric();

}  // namespace tipflow::camera::detail
