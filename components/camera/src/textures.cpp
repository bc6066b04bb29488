#include "textures.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <opencv2/imgproc.hpp>

namespace tipflow::camera::detail {
namespace {

// Smooth noise in [-1, 1]: coarse random values enlarged bilinearly.
cv::Mat smooth_noise(cv::Size size, cv::Size coarse, int seed) {
  cv::Mat small(coarse, CV_32F);
  cv::RNG rng(seed);
  rng.fill(small, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::Mat big;
  cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
  return big;
}

// Colour modulated by a float field: bgr * (1 + amount * field).
cv::Mat modulate(const cv::Scalar& bgr, const cv::Mat& field, double amount) {
  cv::Mat gain = 1.0 + amount * field;
  cv::Mat out(field.size(), CV_8UC3);
  for (int r = 0; r < field.rows; ++r)
    for (int c = 0; c < field.cols; ++c) {
      const float g = gain.at<float>(r, c);
      out.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uchar>(bgr[0] * g),
                                          cv::saturate_cast<uchar>(bgr[1] * g),
                                          cv::saturate_cast<uchar>(bgr[2] * g));
    }
  return out;
}

void centred_text(cv::Mat& img, const std::string& text, cv::Point centre, double scale,
                  const cv::Scalar& colour, int thickness, int font = cv::FONT_HERSHEY_DUPLEX) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, font, scale, thickness, &base);
  cv::putText(img, text, centre + cv::Point(-sz.width / 2, sz.height / 2), font, scale, colour,
              thickness, cv::LINE_AA);
}

}  // namespace

cv::Mat plain(const cv::Scalar& bgr, double grain, int seed) {
  return modulate(bgr, smooth_noise({64, 64}, {16, 16}, seed), grain);
}

cv::Mat bottle_label() {
  // Two copies of the brand around the bottle, so it reads from any side.
  cv::Mat img(200, 600, CV_8UC3, cv::Scalar(245, 240, 235));
  for (int k = 0; k < 2; ++k) {
    const int x0 = k * 300;
    cv::rectangle(img, {x0, 0}, {x0 + 300, 36}, cv::Scalar(160, 90, 20), cv::FILLED);
    cv::rectangle(img, {x0, 164}, {x0 + 300, 200}, cv::Scalar(160, 90, 20), cv::FILLED);
    cv::ellipse(img, {x0 + 150, 100}, {120, 50}, 0, 0, 360, cv::Scalar(40, 40, 200), cv::FILLED,
                cv::LINE_AA);
    centred_text(img, "SPRING", {x0 + 150, 96}, 1.5, cv::Scalar(255, 255, 255), 3);
    centred_text(img, "mineral water 0.5 L", {x0 + 150, 182}, 0.6, cv::Scalar(255, 255, 255), 1,
                 cv::FONT_HERSHEY_SIMPLEX);
    centred_text(img, "NATURAL", {x0 + 150, 18}, 0.7, cv::Scalar(255, 255, 255), 2);
  }
  return img;
}

cv::Mat cup_print() {
  cv::Mat img(340, 512, CV_8UC3, cv::Scalar(250, 250, 250));
  cv::rectangle(img, {0, 0}, {512, 40}, cv::Scalar(30, 60, 170), cv::FILLED);
  cv::rectangle(img, {0, 300}, {512, 340}, cv::Scalar(30, 60, 170), cv::FILLED);
  for (int x = 0; x < 512; x += 32) cv::circle(img, {x + 16, 60}, 7, cv::Scalar(20, 140, 230), cv::FILLED, cv::LINE_AA);
  for (int k = 0; k < 2; ++k) {
    centred_text(img, "COFFEE", {128 + 256 * k, 150}, 1.4, cv::Scalar(30, 40, 90), 3);
    centred_text(img, "to go", {128 + 256 * k, 210}, 1.0, cv::Scalar(30, 60, 170), 2,
                 cv::FONT_HERSHEY_SCRIPT_SIMPLEX);
  }
  for (int x = 0; x < 512; x += 32) cv::circle(img, {x, 270}, 6, cv::Scalar(20, 140, 230), cv::FILLED, cv::LINE_AA);
  return img;
}

cv::Mat wood_grain(const cv::Scalar& bgr, int seed) {
  // Grain lines run along the handle: a phase that varies slowly along v.
  const cv::Mat warp = smooth_noise({128, 512}, {8, 6}, seed);
  const cv::Mat fine = smooth_noise({128, 512}, {64, 16}, seed + 1);
  cv::Mat field(512, 128, CV_32F);
  for (int r = 0; r < 512; ++r)
    for (int c = 0; c < 128; ++c)
      field.at<float>(r, c) = 0.7f * std::sin(0.6f * c + 6.0f * warp.at<float>(r, c)) + 0.3f * fine.at<float>(r, c);
  return modulate(bgr, field, 0.18);
}

cv::Mat bristles() {
  // Each column is a bundle of hairs: its own shade, a little change along v,
  // and paint-soaked darker ends.
  cv::Mat shade(1, 256, CV_32F);
  cv::RNG rng(31);
  rng.fill(shade, cv::RNG::UNIFORM, -1.0, 1.0);
  const cv::Mat along = smooth_noise({256, 256}, {128, 8}, 32);
  cv::Mat field(256, 256, CV_32F);
  for (int r = 0; r < 256; ++r)
    for (int c = 0; c < 256; ++c) {
      const float tip_dark = r < 40 ? -0.5f * (40 - r) / 40.0f : 0.0f;
      field.at<float>(r, c) = 0.6f * shade.at<float>(0, c) + 0.3f * along.at<float>(r, c) + tip_dark;
    }
  return modulate(cv::Scalar(110, 170, 205), field, 0.45);
}

cv::Mat grip_flutes(const cv::Scalar& bgr, int flutes) {
  cv::Mat field(64, 256, CV_32F);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 256; ++c) {
      const float s = std::sin(2.0f * std::numbers::pi_v<float> * flutes * c / 256.0f);
      field.at<float>(r, c) = s > 0.3f ? 0.25f : -0.6f;
    }
  return modulate(bgr, field, 0.6);
}

cv::Mat brushed_metal(const cv::Scalar& bgr) {
  return modulate(bgr, smooth_noise({256, 32}, {256, 4}, 41), 0.08);
}

cv::Mat marker_barrel() {
  cv::Mat img(120, 400, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::rectangle(img, {0, 30}, {400, 90}, cv::Scalar(235, 235, 235), cv::FILLED);
  for (int k = 0; k < 2; ++k)
    centred_text(img, "PERMANENT", {100 + 200 * k, 60}, 0.8, cv::Scalar(20, 20, 20), 2);
  return img;
}

cv::Mat fist_skin(const std::vector<double>& crease_v, double finger_half_width) {
  const cv::Size size(256, 256);
  cv::Mat field = 0.3 * smooth_noise(size, {24, 24}, 51);
  for (int r = 0; r < size.height; ++r) {
    const double v = 1.0 - (r + 0.5) / size.height;
    for (int c = 0; c < size.width; ++c) {
      const double u = (c + 0.5) / size.width;
      const double from_front = std::min(u, 1.0 - u);
      if (from_front > finger_half_width) continue;
      for (double cv_ : crease_v) {
        const double d = std::abs(v - cv_) * size.height;
        if (d < 3.0) field.at<float>(r, c) -= float(1.2 * (1.0 - d / 3.0));
      }
    }
  }
  return modulate(cv::Scalar(125, 160, 215), field, 0.45);
}

cv::Mat sleeve_fabric() {
  // Fine weave plus a few soft folds across the sleeve.
  cv::Mat weave(256, 256, CV_32F);
  cv::RNG rng(61);
  rng.fill(weave, cv::RNG::NORMAL, 0.0, 0.25);
  const cv::Mat folds = smooth_noise({256, 256}, {4, 10}, 62);
  cv::Mat field = weave + 0.7 * folds;
  return modulate(cv::Scalar(120, 80, 45), field, 0.35);
}

}  // namespace tipflow::camera::detail
