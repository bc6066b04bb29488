#include "tipflow/framework/image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace tipflow {

cv::Mat image_view(const msg::Image& image) {
  const int type = image.encoding() == msg::ENCODING_MONO8 ? CV_8UC1 : CV_8UC3;
  // cv::Mat has no const-data constructor; the header is returned by value
  // and callers treat it as read-only, as the message is immutable.
  auto* data = const_cast<std::uint8_t*>(image.data().data());
  return cv::Mat(static_cast<int>(image.height()), static_cast<int>(image.width()), type, data,
                 image.step());
}

void fill_image(msg::Image& image, const cv::Mat& pixels) {
  if (pixels.depth() != CV_8U || (pixels.channels() != 1 && pixels.channels() != 3))
    throw std::invalid_argument("fill_image: pixels must be 8-bit grey or BGR");
  const std::size_t row = pixels.cols * pixels.elemSize();
  const std::size_t bytes = row * pixels.rows;
  if (bytes > image.data().size())
    throw std::invalid_argument("fill_image: a " + std::to_string(pixels.cols) + "x" +
                                std::to_string(pixels.rows) + " image exceeds the " +
                                std::to_string(image.data().size()) + "-byte capacity of msg::Image");
  for (int r = 0; r < pixels.rows; ++r) std::memcpy(image.data().data() + r * row, pixels.ptr(r), row);
  image.width(pixels.cols);
  image.height(pixels.rows);
  image.step(static_cast<std::uint32_t>(row));
  image.encoding(pixels.channels() == 1 ? msg::ENCODING_MONO8 : msg::ENCODING_BGR8);
  image.data_size(static_cast<std::uint32_t>(bytes));
}

double fit_scale(int width, int height) {
  // The IDL's bound, not msg::Image().data().size(): a temporary Image is a
  // 3.6 MB object on the stack, zeroed, for one number.
  const double capacity = static_cast<double>(TIPFLOW_IMAGE_MAX_BYTES);
  const double bytes = 3.0 * width * height;
  if (width <= 0 || height <= 0 || bytes <= capacity) return 1.0;
  double s = std::sqrt(capacity / bytes);
  // Rounding each side down keeps the resized image within the capacity.
  while (3.0 * std::floor(width * s) * std::floor(height * s) > capacity) s *= 0.999;
  return s;
}

cv::Size fitted_size(int width, int height, int max_width, double upscale) {
  if (upscale > 1.0 && width > 0 && height > 0)
    return fitted_size(static_cast<int>(std::lround(width * upscale)), static_cast<int>(std::lround(height * upscale)),
                       max_width);
  double s = fit_scale(width, height);
  if (max_width > 0 && width > max_width) s = std::min(s, static_cast<double>(max_width) / width);
  if (s >= 1.0) return {width, height};
  return {static_cast<int>(std::floor(width * s)), static_cast<int>(std::floor(height * s))};
}

}  // namespace tipflow
