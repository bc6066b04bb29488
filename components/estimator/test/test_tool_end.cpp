// The tool-end correction: the axis from synthetic silhouettes of a cylinder,
// and the move from the disc centre to the end.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "synthetic.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/estimator/tool_end.hpp"

using namespace tipflow::estimator;

namespace {

// The edges of a cylinder of radius R ending at `end` along unit `axis`, seen
// from T: its two sides (3 R long) and its end, as points every 2 px, with
// `clutter` random edges nearby.
EdgeFrame cylinder_frame(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& end,
                         const Eigen::Vector3d& axis, double R, int clutter, std::mt19937& rng,
                         float strong_side = 1.0f) {
  EdgeFrame f;
  f.T_cam_hand = T;
  const Eigen::Vector2d e = predict(cam, T, end), b = predict(cam, T, end - 3 * R * axis);
  const Eigen::Vector2d d = (e - b).normalized(), n(-d.y(), d.x());
  const double r_px = R * cam.K(0, 0) / (T * end).z();
  const auto add_line = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q, float weight = 1.0f) {
    const Eigen::Vector2d dir = (q - p).normalized();
    const float theta = static_cast<float>(std::atan(dir.y() / (std::abs(dir.x()) > 1e-9 ? dir.x() : 1e-9)));
    for (double t = 0; t <= (q - p).norm(); t += 2.0) {
      const Eigen::Vector2d x = p + t * dir;
      f.edges.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()), theta, weight});
    }
  };
  add_line(b + r_px * n, e + r_px * n, strong_side);
  add_line(b - r_px * n, e - r_px * n);
  add_line(e - r_px * n, e + r_px * n);
  std::uniform_real_distribution<double> u(-3 * r_px, 3 * r_px), ang(-M_PI / 2, M_PI / 2);
  for (int k = 0; k < clutter; ++k)
    f.edges.push_back({static_cast<float>(e.x() + u(rng)), static_cast<float>(e.y() + u(rng)),
                       static_cast<float>(ang(rng)), 1.0f});
  return f;
}

// cylinder_frame in every pose, the clutter from one random stream.
std::vector<EdgeFrame> cylinder_frames(const Camera& cam, const std::vector<Eigen::Isometry3d>& poses,
                                       const Eigen::Vector3d& end, const Eigen::Vector3d& axis, double R, int clutter,
                                       unsigned seed, float strong_side = 1.0f) {
  std::mt19937 rng(seed);
  std::vector<EdgeFrame> frames;
  for (const auto& T : poses) frames.push_back(cylinder_frame(cam, T, end, axis, R, clutter, rng, strong_side));
  return frames;
}

using synthetic::disc;

}  // namespace

TEST_CASE("tool_axis recovers a cylinder's axis from its silhouettes, and tool_end moves the disc centre to its end") {
  const Camera cam = synthetic::camera();
  const double R = 0.012;
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, 0.9, 0.1).normalized()}) {
    const Eigen::Vector3d end = 0.2 * axis + Eigen::Vector3d(0.01, 0.0, 0.0);
    const Eigen::Vector3d centre = end - R * axis;  // where the voter's disc sits
    const auto frames = cylinder_frames(cam, synthetic::turning_hand_poses(120, 5, end), end, axis, R, 10, 3);
    std::string why;
    const auto a = tool_axis(cam, frames, centre, R, &why);
    INFO(why);
    REQUIRE(a.has_value());
    CAPTURE(axis.transpose(), a->transpose());
    CHECK(std::acos(std::min(1.0, a->dot(axis))) < 12.0 * M_PI / 180.0);
    const auto t = tool_end(cam, frames, disc(centre, R), 1.0, &why);
    REQUIRE(t.has_value());
    CHECK((t->end - end).norm() < 0.003);
    CHECK(t->frames > 60);
  }
}

TEST_CASE("tool_end declines without a radius, without agreeing frames, and for an axis across the tool") {
  const Camera cam = synthetic::camera();
  const auto poses = synthetic::turning_hand_poses(60, 5, Eigen::Vector3d(0, 0, 0.2));
  Estimate e;
  e.tip_hand = Eigen::Vector3d(0, 0, 0.19);
  std::string why;
  CHECK_FALSE(tool_end(cam, {}, e, 1.0, &why).has_value());
  CHECK_THAT(why, Catch::Contains("radius"));
  e.tip_radius = 0.01;
  // Edges in random directions: no direction near the tip.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-40, 40), ang(-M_PI / 2, M_PI / 2);
  std::vector<EdgeFrame> noise;
  for (const auto& T : poses) {
    EdgeFrame f;
    f.T_cam_hand = T;
    const Eigen::Vector2d p = predict(cam, T, e.tip_hand);
    for (int k = 0; k < 200; ++k)
      f.edges.push_back({static_cast<float>(p.x() + u(rng)), static_cast<float>(p.y() + u(rng)),
                         static_cast<float>(ang(rng)), 1.0f});
    noise.push_back(std::move(f));
  }
  CHECK_FALSE(tool_end(cam, noise, e, 1.0, &why).has_value());
  // A tool lying across the ray from the hand (the axis 90 degrees from it),
  // seen side-on (across the mean line of sight too).
  std::vector<EdgeFrame> across;
  Eigen::Vector3d ray = Eigen::Vector3d::Zero();
  for (const auto& T : poses) ray -= (T.linear().transpose() * (T * e.tip_hand)).normalized();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(ray).normalized();
  for (const auto& T : poses) across.push_back(cylinder_frame(cam, T, e.tip_hand + 0.01 * axis, axis, 0.01, 0, rng));
  CHECK_FALSE(tool_end(cam, across, e, 1.0, &why).has_value());
  CHECK_THAT(why, Catch::Contains("across"));
}

TEST_CASE("centre_across puts a disc centre that leans across the tool back on its axis line") {
  const Camera cam = synthetic::camera();
  const double R = 0.012;
  const Eigen::Vector3d axis(0, 0, 1), end(0.0, 0.0, 0.2);
  const auto poses = synthetic::turning_hand_poses(120, 7, end);
  // One side of the outline has four times the other's edge weight (a lit
  // side), as on the bottle's neck, and the voter's centre sits 6 mm off the
  // axis, across it.
  const auto frames = cylinder_frames(cam, poses, end, axis, R, 10, 5, 4.0f);
  for (const Eigen::Vector3d& lean : {Eigen::Vector3d(0.006, 0, 0), Eigen::Vector3d(0, -0.006, 0)}) {
    const Eigen::Vector3d c = end - R * axis + lean;
    std::string why;
    int used = 0;
    const auto d = centre_across(cam, frames, c, axis, R, &used, &why);
    INFO(why);
    REQUIRE(d.has_value());
    CHECK(used > 60);
    CAPTURE(lean.transpose(), d->transpose());
    CHECK(std::abs(d->dot(axis)) < 1e-9);  // across the axis only
    // The lean is corrected except along the mean line of sight, which the
    // frames' spread of views fixes only weakly (the ridge keeps it small).
    CHECK((c + *d - (end - R * axis)).norm() < 0.6 * lean.norm());
    const auto t = tool_end(cam, frames, disc(c, R), 1.0, &why, true);
    REQUIRE(t.has_value());
    const auto plain = tool_end(cam, frames, disc(c, R), 1.0, &why, false);
    REQUIRE(plain.has_value());
    CHECK(plain->across.norm() == 0.0);
    CHECK((t->end - end).norm() < (plain->end - end).norm());
  }
  // Edges on one side only: no midline, and no move.
  std::vector<EdgeFrame> one_side;
  for (auto f : frames) {
    const Eigen::Vector2d p = predict(cam, f.T_cam_hand, end);
    std::erase_if(f.edges, [&](const ImageEdge& m) { return m.x < p.x() - 2; });
    one_side.push_back(std::move(f));
  }
  std::string why;
  CHECK_FALSE(centre_across(cam, one_side, end - R * axis, axis, R, nullptr, &why).has_value());
  CHECK_THAT(why, Catch::Contains("both sides"));
}

TEST_CASE("tool_end moves to where the outline ends, whatever the voter's radius says") {
  const Camera cam = synthetic::camera();
  const double R = 0.008;
  const Eigen::Vector3d axis(0, 0, 1), end(0.0, 0.0, 0.2);
  const auto poses = synthetic::turning_hand_poses(120, 9, end);
  const auto frames = cylinder_frames(cam, poses, end, axis, R, 0, 2);
  const Eigen::Vector3d centre = end - R * axis;
  int used = 0;
  const auto x = outline_extent(cam, frames, centre, axis, R, &used);
  REQUIRE(x.has_value());
  CHECK(used > 60);
  CHECK(*x == Approx(R).margin(0.0015));
  // A radius 1.8x too large (a sharp tip detected at r_min): the move along
  // the axis follows the outline, not the radius.
  std::string why;
  const auto t = tool_end(cam, frames, disc(centre, 1.8 * R), 1.0, &why, false);
  REQUIRE(t.has_value());
  CHECK(t->extent_frames > 60);
  CHECK(std::abs(t->shift - R) < 0.002);
  CHECK((t->end - end).norm() < 0.003);
  // No edges at all: no outline's end (tool_end then falls back to the radius).
  std::vector<EdgeFrame> empty;
  for (const auto& T : poses) empty.push_back(EdgeFrame{T, {}});
  CHECK_FALSE(outline_extent(cam, empty, centre, axis, R).has_value());
}
