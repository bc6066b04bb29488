#include <opencv2/imgcodecs.hpp>

#include "tipflow/sequence_io/sequence.hpp"

namespace tipflow::sequence_io {

std::filesystem::path Sequence::image_path(std::size_t i) const {
  if (i >= frames.size())
    throw SequenceError({.file = dir / "sequence.yaml", .frame = i, .key = "image"},
                        "frame index out of range (the sequence has " +
                            std::to_string(frames.size()) + " frames)");
  return dir / frames[i].image;
}

cv::Mat Sequence::load_image(std::size_t i) const {
  const std::filesystem::path path = image_path(i);
  const ErrorLocation where{.file = path, .frame = i, .key = "image"};
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw SequenceError(where, std::string("cannot decode the image: ") + e.what());
  }
  if (image.empty()) throw SequenceError(where, "cannot decode the image");
  if (image.type() != CV_8UC1 && image.type() != CV_8UC3)
    throw SequenceError(where, "decoded image is not 8-bit grey or 8-bit 3-channel colour");
  if (image.cols != camera.width || image.rows != camera.height)
    throw SequenceError(where, "image is " + std::to_string(image.cols) + "x" +
                                   std::to_string(image.rows) + " but camera says " +
                                   std::to_string(camera.width) + "x" +
                                   std::to_string(camera.height));
  return image;
}

}  // namespace tipflow::sequence_io
