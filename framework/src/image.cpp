#include "tipflow/framework/image.hpp"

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

}  // namespace tipflow
