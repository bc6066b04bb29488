#include "background.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tipflow/camera/errors.hpp"

namespace tipflow::camera::detail {
namespace {

// Scale to cover the image, then cut the centre, so the scene is not stretched.
cv::Mat fit_to(const cv::Mat& src, cv::Size size) {
  const double scale = std::max(double(size.width) / src.cols, double(size.height) / src.rows);
  const cv::Size scaled(std::max(size.width, int(std::lround(src.cols * scale))),
                        std::max(size.height, int(std::lround(src.rows * scale))));
  cv::Mat resized;
  cv::resize(src, resized, scaled, 0, 0, cv::INTER_AREA);
  const cv::Rect centre((scaled.width - size.width) / 2, (scaled.height - size.height) / 2, size.width, size.height);
  return resized(centre).clone();
}

// A street-like backdrop: a wall with windows over grey ground.
cv::Mat procedural_scene(cv::Size size) {
  cv::Mat scene(size, CV_8UC3);
  const int horizon = size.height * 2 / 5;
  scene(cv::Rect(0, 0, size.width, horizon)).setTo(cv::Scalar(70, 90, 140));
  scene(cv::Rect(0, horizon, size.width, size.height - horizon)).setTo(cv::Scalar(120, 125, 125));
  for (int x = size.width / 16; x < size.width; x += size.width / 6)
    cv::rectangle(scene, cv::Rect(x, size.height / 12, size.width / 10, size.height / 6), cv::Scalar(60, 45, 40), cv::FILLED);
  cv::Mat grain(size, CV_8UC3);
  cv::RNG rng(71);
  rng.fill(grain, cv::RNG::NORMAL, 0, 6);
  cv::Mat blurred;
  cv::GaussianBlur(grain, blurred, {5, 5}, 1.5);
  scene += blurred;
  return scene;
}

}  // namespace

Background::Background(const RenderConfig& config)
    : mode_(config.background), size_(config.width, config.height), rate_(config.background_rate) {
  if (mode_ == BackgroundMode::video) load_video(config);
  if (mode_ == BackgroundMode::procedural) frames_.push_back(procedural_scene(size_));
}

void Background::load_video(const RenderConfig& config) {
  const std::string& path = config.background_video;
  if (!std::filesystem::is_regular_file(path))
    throw RenderError("background video '" + path + "' does not exist (install Debian package opencv-doc, "
                      "set background_video, or choose background: procedural)");
  cv::VideoCapture capture(path);
  if (!capture.isOpened()) throw RenderError("background video '" + path + "' cannot be opened by OpenCV");
  const double fps = capture.get(cv::CAP_PROP_FPS);
  if (std::isfinite(fps) && fps > 0) fps_ = fps;
  cv::Mat raw;
  while (int(frames_.size()) < config.background_max_frames && capture.read(raw) && !raw.empty())
    frames_.push_back(fit_to(raw, size_));
  if (frames_.empty()) throw RenderError("background video '" + path + "' has no readable frames");
}

void Background::frame(double t, cv::Mat& out) const {
  if (mode_ == BackgroundMode::none) {
    out.create(size_, CV_8UC3);
    out.setTo(cv::Scalar::all(0));
    return;
  }
  if (mode_ == BackgroundMode::procedural) {
    frames_.front().copyTo(out);
    draw_walkers(t, out);
    return;
  }
  // Loops at the end of the decoded frames.
  const long n = long(frames_.size());
  const long index = ((long(std::floor(t * rate_ * fps_)) % n) + n) % n;
  frames_[size_t(index)].copyTo(out);
}

void Background::draw_walkers(double t, cv::Mat& out) const {
  struct Walker { double x0, speed, ground, height; cv::Scalar coat; };
  static const Walker walkers[] = {{0.1, 0.09, 0.62, 0.30, {40, 40, 160}},
                                   {0.7, -0.06, 0.55, 0.22, {150, 90, 40}},
                                   {0.4, 0.05, 0.75, 0.40, {50, 50, 50}},
                                   {0.9, -0.11, 0.68, 0.34, {60, 140, 60}}};
  const double w = size_.width, h = size_.height;
  const double tt = t * rate_;
  for (const Walker& k : walkers) {
    const double span = 1.2;  // walkers leave one side and come back at the other
    const double x = (std::fmod(std::fmod(k.x0 + k.speed * tt, span) + span, span) - 0.1) * w;
    const double foot = k.ground * h, tall = k.height * h, swing = std::sin(tt * 7.0 * std::abs(k.speed) / 0.07);
    const cv::Point hip(int(x), int(foot - 0.5 * tall));
    const int leg = std::max(2, int(tall * 0.07));
    cv::line(out, hip, {int(x + 0.18 * tall * swing), int(foot)}, cv::Scalar(60, 40, 30), leg, cv::LINE_AA);
    cv::line(out, hip, {int(x - 0.18 * tall * swing), int(foot)}, cv::Scalar(60, 40, 30), leg, cv::LINE_AA);
    cv::ellipse(out, {int(x), int(foot - 0.68 * tall)}, {int(0.11 * tall), int(0.2 * tall)}, 0, 0, 360, k.coat,
                cv::FILLED, cv::LINE_AA);
    cv::circle(out, {int(x), int(foot - 0.93 * tall)}, int(0.07 * tall), cv::Scalar(130, 160, 210), cv::FILLED,
               cv::LINE_AA);
  }
}

}  // namespace tipflow::camera::detail
