// The end found again in each frame's pixels: a bar rendered with sub-pixel
// coverage, and the model's end put beside it.
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/core.hpp>

#include "synthetic.hpp"
#include "tipflow/estimator/end_profile.hpp"
#include "tipflow/estimator/estimator.hpp"

using namespace tipflow::estimator;

namespace {

// The hand's z axis (the tool's) points 25 degrees toward the camera and,
// in the image, 30 degrees below the u axis; the end of the tool, (0, 0,
// 0.2) in {H}, lies 0.5 m in front of the camera.
constexpr double kTilt = 25.0 * M_PI / 180.0;
Eigen::Isometry3d pose() {
  Eigen::Matrix3d R;
  R = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(M_PI / 2 + kTilt, Eigen::Vector3d::UnitY());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.02, -0.01, 0.5) - R * Eigen::Vector3d(0, 0, 0.2);
  return T;
}

// A dark bar `width_px` wide on a light background, ending square at pixel
// `end` and running 80 px back along -d; each pixel's grey level is its
// coverage, from 8 x 8 samples. With `stripe`, a light band 2 px wide runs
// along the bar's middle (a label inside the outline).
cv::Mat bar_image(const Camera& cam, const Eigen::Vector2d& end, const Eigen::Vector2d& d, double width_px,
                  bool stripe = false) {
  const Eigen::Vector2d n(-d.y(), d.x());
  cv::Mat img(cam.height, cam.width, CV_8UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      double dark = 0;
      for (int sy = 0; sy < 8; ++sy)
        for (int sx = 0; sx < 8; ++sx) {
          const Eigen::Vector2d q(x + (sx + 0.5) / 8 - 0.5, y + (sy + 0.5) / 8 - 0.5);
          const double along = d.dot(q - end), across = std::abs(n.dot(q - end));
          const bool in = along <= 0 && along >= -80 && across <= width_px / 2 && !(stripe && across <= 1.0);
          dark += in ? 1.0 / 64 : 0.0;
        }
      img.at<uchar>(y, x) = cv::saturate_cast<uchar>(200 - 140 * dark);
    }
  return img;
}

// The camera, the pose, the tool's axis and end in {H}, and the end's pixel
// with the axis's image direction and normal there.
struct Scene {
  Camera cam = synthetic::camera();
  Eigen::Isometry3d T = pose();
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ(), end{0, 0, 0.2};
  Eigen::Vector2d e = predict(cam, T, end);
  Eigen::Vector2d d = (predict(cam, T, end + 0.005 * a) - e).normalized();
  Eigen::Vector2d n{-d.y(), d.x()};
};

}  // namespace

TEST_CASE("end_profile finds a bar's square end and its sides to a quarter pixel", "[end_profile]") {
  const auto [cam, T, a, end, e, d, n] = Scene{};
  const double width_px = 8.0;
  const cv::Mat img = bar_image(cam, e, d, width_px);

  // The model puts the end 3 mm short, along the tool, and 1 mm to one side.
  EndModel model;
  model.end = end - 0.003 * a + Eigen::Vector3d(0, 0.001, 0);
  model.axis = a;
  model.width = width_px * (T * end).z() / cam.K(0, 0);
  const Eigen::Vector2d p = predict(cam, T, model.end);
  const auto f = profile_end(img, cam, T, model);
  REQUIRE(f);
  CHECK(f->d.dot(d) > 0.999);
  CHECK(f->along == Approx(d.dot(e - p)).margin(0.25));
  REQUIRE(f->sides);
  CHECK(f->mid == Approx(n.dot(e - p)).margin(0.25));
  CHECK(f->width == Approx(1.0).margin(0.1));
  // The move of that frame puts the model's pixel on the bar's end.
  const auto moves = profile_moves({{7, *f}});
  REQUIRE(moves.count(7) == 1);
  CHECK((p + moves.at(7) - e).norm() < 0.35);

  SECTION("a flat face's reach is taken off the outline's end") {
    // Told that the end is a face of 2 mm radius, tilted 25 degrees toward
    // the camera, the profile puts the face's centre R sin(tilt) f / z
    // (0.89 px) short of the outline's end.
    EndModel faced = model;
    faced.face_radius = 0.002;
    const auto g = profile_end(img, cam, T, faced);
    REQUIRE(g);
    const double reach = 0.002 * std::sin(kTilt) * cam.K(0, 0) / (T * faced.end).z();
    CHECK(g->along == Approx(f->along - reach).margin(0.2));
  }
  SECTION("a rounded end's reach is taken off the outline's end") {
    // Told that the end is a cap of 6 mm radius, its apex the model's end,
    // tilted 25 degrees toward the camera, the profile puts the apex about
    // D (1 - cos tilt) f / z (0.59 px) short of the outline's end: the cap's
    // centre lies D back along the tool, its outline D f / z beyond that.
    EndModel domed = model;
    domed.dome_radius = 0.006;
    const auto g = profile_end(img, cam, T, domed);
    REQUIRE(g);
    const double reach = 0.006 * (1.0 - std::cos(kTilt)) * cam.K(0, 0) / (T * domed.end).z();
    CHECK(reach > 0.5);  // more than the margin below: the term is seen
    CHECK(g->along == Approx(f->along - reach).margin(0.2));
  }
}

TEST_CASE("end_profile finds a thin tool's sides first when no width is known, the axis passing beside it", "[end_profile]") {
  // A blade 3 px wide; the model's end lies 5 px to one side of it and 2 mm
  // short, and no frame measured the tool's width.
  const auto [cam, T, a, end, e, d, n] = Scene{};
  const cv::Mat img = bar_image(cam, e, d, 3.0);
  EndModel model;
  model.end = end - 0.002 * a + Eigen::Vector3d(0, 0.005, 0);
  model.axis = a;
  const Eigen::Vector2d p = predict(cam, T, model.end);
  REQUIRE(std::abs(n.dot(e - p)) > 4.0);  // the model's axis misses the blade
  const auto f = profile_end(img, cam, T, model);
  REQUIRE(f);
  REQUIRE(f->sides);
  CHECK(f->mid == Approx(n.dot(e - p)).margin(0.3));
  CHECK(f->width == Approx(3.0).margin(0.5));  // in pixels: no width to compare with
  CHECK(f->along == Approx(d.dot(e - p)).margin(0.3));
  // Read the wide tool's way (a width of 8 px known), the line along the
  // model's axis passes beside the blade and finds no end there.
  model.width = 8.0 * (T * end).z() / cam.K(0, 0);
  const auto wide = profile_end(img, cam, T, model);
  CHECK((!wide || !wide->sides));
}

TEST_CASE("end_profile declines what it cannot read", "[end_profile]") {
  const Camera cam = synthetic::camera();
  const Eigen::Isometry3d T = pose();
  EndModel model;
  model.end = Eigen::Vector3d(0, 0, 0.2);
  const cv::Mat blank(cam.height, cam.width, CV_8UC1, cv::Scalar(128));
  CHECK_FALSE(profile_end(blank, cam, T, model));         // no step near the end
  CHECK_FALSE(profile_end(cv::Mat(), cam, T, model));     // no image
  model.axis = T.linear().transpose() * Eigen::Vector3d::UnitZ();  // along the line of sight
  const Eigen::Vector2d e = predict(cam, T, model.end);
  CHECK_FALSE(profile_end(bar_image(cam, e, Eigen::Vector2d(1, 0), 8.0), cam, T, model));
  model.axis = Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d behind = T;
  behind.translation().z() -= 1.0;  // the end 0.5 m behind the camera
  CHECK_FALSE(profile_end(bar_image(cam, e, Eigen::Vector2d(1, 0), 8.0), cam, behind, model));
}

TEST_CASE("profile_moves moves across only where the sides are as far apart as in most frames", "[end_profile]") {
  std::map<std::uint64_t, FrameProfile> frames;
  for (std::uint64_t k = 0; k < 6; ++k) {
    FrameProfile f;
    f.along = 0.5;
    f.sides = true;
    f.mid = 1.0;
    f.width = k < 4 ? 1.0 : 0.55;  // two frames read a label's edges inside the outline
    frames[k] = f;
  }
  FrameProfile no_sides;
  no_sides.along = -1.0;
  frames[9] = no_sides;
  int sided = -1;
  const auto moves = profile_moves(frames, {}, &sided);
  REQUIRE(moves.size() == 7);
  CHECK(sided == 4);
  for (std::uint64_t k = 0; k < 4; ++k) CHECK((moves.at(k) - Eigen::Vector2d(0.5, 1.0)).norm() < 1e-12);
  for (std::uint64_t k = 4; k < 6; ++k) CHECK((moves.at(k) - Eigen::Vector2d(0.5, 0.0)).norm() < 1e-12);
  CHECK((moves.at(9) - Eigen::Vector2d(-1.0, 0.0)).norm() < 1e-12);
}
