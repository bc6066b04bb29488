#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace tipflow::camera::detail {

// Gaussian sensor noise. Drawing 0.9 M normal numbers costs ~2.5 ms, over the
// frame budget, so a table of several frames' worth is drawn once and each
// frame adds two reads of it at offsets picked by hashing (seed, t): this is
// deterministic, and two frames share a (shifted) noise pattern only if both
// offsets differ by the same amount, which is as rare as a repeated offset.
class SensorNoise {
public:
  SensorNoise(double sigma, std::uint64_t seed, int width, int height);
  void apply(cv::Mat& bgr, double t) const;

private:
  std::uint64_t seed_;
  size_t frame_bytes_;
  std::vector<std::int8_t> table_;  // empty when sigma is 0
};

}  // namespace tipflow::camera::detail
