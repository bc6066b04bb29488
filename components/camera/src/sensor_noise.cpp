#include "sensor_noise.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace tipflow::camera::detail {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

constexpr size_t kTableFrames = 4;

}  // namespace

SensorNoise::SensorNoise(double sigma, std::uint64_t seed, int width, int height)
    : seed_(seed), frame_bytes_(size_t(width) * height * 3) {
  if (sigma <= 0) return;
  cv::Mat normal(1, int(frame_bytes_ * kTableFrames), CV_32F);
  cv::RNG rng(splitmix64(seed));
  rng.fill(normal, cv::RNG::NORMAL, 0.0, sigma / std::sqrt(2.0));  // two reads add up to sigma
  cv::Mat bytes;
  normal.convertTo(bytes, CV_8S);  // rounds and saturates to [-128, 127]
  table_.assign(bytes.ptr<std::int8_t>(), bytes.ptr<std::int8_t>() + bytes.total());
}

void SensorNoise::apply(cv::Mat& bgr, double t) const {
  if (table_.empty()) return;
  const size_t span = table_.size() - frame_bytes_;
  const std::uint64_t h = splitmix64(seed_ ^ std::bit_cast<std::uint64_t>(t));
  const std::int8_t* n = table_.data() + h % span;
  const std::int8_t* m = table_.data() + splitmix64(h) % span;
  // Hand loop: cv::add of 8U and 8S images goes through a slower mixed-depth path.
  for (int r = 0; r < bgr.rows; ++r) {
    uchar* p = bgr.ptr<uchar>(r);
    const int len = bgr.cols * 3;
    for (int i = 0; i < len; ++i) p[i] = uchar(std::clamp(int(p[i]) + int(n[i]) + int(m[i]), 0, 255));
    n += len;
    m += len;
  }
}

}  // namespace tipflow::camera::detail
