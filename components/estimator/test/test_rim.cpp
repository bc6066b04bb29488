// The rim of a broad end: a cup-like tool's rim and a printed band nearer the
// hand, both circles, seen from a turning hand, with clutter.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "synthetic.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/estimator/rim.hpp"

using namespace tipflow::estimator;

namespace {

const Eigen::Vector3d kAxis = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kRim{0.0, 0.0, 0.12};   // the rim's centre: the tip
const Eigen::Vector3d kBand{0.0, 0.0, 0.08};  // a printed band's edge, nearer the hand
constexpr double kR = 0.04;

// Where the voter's disc sits on a wide cup: on the body, off the axis.
const Eigen::Vector3d kDisc{-0.015, 0.01, 0.09};

// A circle about kAxis, drawn over the share `arc` of its turn.
struct Ring {
  Eigen::Vector3d centre;
  double radius;
  double arc = 1.0;
};

// Edges every ~1.5 px along the rings' images, running along them, plus
// `clutter` random edges around the rim.
std::vector<EdgeFrame> ring_frames(const Camera& cam, const std::vector<Eigen::Isometry3d>& poses,
                                   const std::vector<Ring>& rings, int clutter, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<EdgeFrame> frames;
  const Eigen::Vector3d u = Eigen::Vector3d::UnitX(), w = Eigen::Vector3d::UnitY();
  for (const auto& T : poses) {
    EdgeFrame f;
    f.T_cam_hand = T;
    for (const auto& r : rings)
      for (int k = 0; k < static_cast<int>(180 * r.arc); ++k) {
        const double phi = 2 * M_PI * k / 180, dphi = 1e-3;
        const Eigen::Vector2d p = predict(cam, T, r.centre + r.radius * (std::cos(phi) * u + std::sin(phi) * w));
        const Eigen::Vector2d q =
            predict(cam, T, r.centre + r.radius * (std::cos(phi + dphi) * u + std::sin(phi + dphi) * w));
        const Eigen::Vector2d t = q - p;
        f.edges.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                           static_cast<float>(std::atan2(t.y(), t.x())), 1.0f});
      }
    const Eigen::Vector2d o = predict(cam, T, kRim);
    std::uniform_real_distribution<double> spread(-120, 120), ang(-M_PI, M_PI);
    for (int k = 0; k < clutter; ++k)
      f.edges.push_back({static_cast<float>(o.x() + spread(rng)), static_cast<float>(o.y() + spread(rng)),
                         static_cast<float>(ang(rng)), 1.0f});
    frames.push_back(std::move(f));
  }
  return frames;
}

// Whole circles of kR about kAxis at `centres`.
std::vector<EdgeFrame> circle_frames(const Camera& cam, const std::vector<Eigen::Isometry3d>& poses,
                                     const std::vector<Eigen::Vector3d>& centres, int clutter, unsigned seed) {
  std::vector<Ring> rings;
  for (const auto& c : centres) rings.push_back({c, kR});
  return ring_frames(cam, poses, rings, clutter, seed);
}

}  // namespace

TEST_CASE("fit_rim finds the rim's circle in the hand frame, the farthest of two from the hand, through clutter") {
  const Camera cam = synthetic::camera();
  const auto poses = synthetic::turning_hand_poses(40, 11, kRim);
  const auto frames = circle_frames(cam, poses, {kRim, kBand}, 150, 4);
  std::string why;
  const auto rim = fit_rim(cam, frames, kDisc, 1.1 * kR, &why);
  INFO(why);
  REQUIRE(rim.has_value());
  CAPTURE(rim->centre.transpose(), rim->normal.transpose(), rim->radius, rim->cost, rim->on_edges);
  CHECK((rim->centre - kRim).norm() < 0.002);
  CHECK(std::abs(rim->normal.dot(kAxis)) > std::cos(5.0 * M_PI / 180.0));
  CHECK(std::abs(rim->radius - kR) < 0.002);
  CHECK(rim->on_edges > 0.8);
  CHECK(rim->tube < 0.0005);  // a sharp edge: no lip
  CHECK((rim->top() - kRim).norm() < 0.002);
  // Its cost is the cost there; a circle 1 cm along the axis is off the edges.
  CHECK(rim_cost(cam, frames, kRim, kAxis, kR).first < 0.2);
  CHECK(rim_cost(cam, frames, kRim + 0.01 * kAxis, kAxis, kR).first > 0.6);
}

TEST_CASE("fit_rim takes the band when there is no rim, and finds nothing in clutter alone") {
  const Camera cam = synthetic::camera();
  const auto poses = synthetic::turning_hand_poses(40, 12, kRim);
  std::string why;
  const auto band = fit_rim(cam, circle_frames(cam, poses, {kBand}, 150, 5), kDisc, kR, &why);
  INFO(why);
  REQUIRE(band.has_value());
  CHECK((band->centre - kBand).norm() < 0.002);
  const auto none = fit_rim(cam, circle_frames(cam, poses, {}, 200, 6), kDisc, kR, &why);
  CHECK_FALSE(none.has_value());
  CHECK(why.find("lies on the edges") != std::string::npos);
  // The radius bounds the circle: one a third of the rim's size is not fitted to it.
  const auto small = fit_rim(cam, circle_frames(cam, poses, {kRim}, 0, 7), kDisc, kR / 3, &why);
  if (small) CHECK((small->centre - kRim).norm() > 0.005);
}

TEST_CASE("fit_rim reaches a rim whose normal lies over 45 degrees from the ray from the hand only when asked to look widely") {
  // A cup held beside {H}'s origin, as the shared sample's renderer holds
  // its tools: its rim's normal (z) lies 52 deg from the ray through the
  // rim's centre, beyond the 45 deg that the near-ray search allows.
  const Camera cam = synthetic::camera();
  const Eigen::Vector3d beside{0.13, 0.0, 0.10};
  REQUIRE(std::acos(beside.normalized().dot(kAxis)) > 50.0 * M_PI / 180.0);
  const auto poses = synthetic::turning_hand_poses(40, 15, beside);
  const auto frames = circle_frames(cam, poses, {beside}, 0, 9);
  const Eigen::Vector3d disc = beside + Eigen::Vector3d(-0.01, 0.008, -0.02);
  std::string why;
  const auto wide = fit_rim(cam, frames, disc, 1.1 * kR, &why, RimNormal::wide);
  INFO(why);
  REQUIRE(wide.has_value());
  CAPTURE(wide->centre.transpose(), wide->normal.transpose(), wide->radius, wide->on_edges);
  CHECK((wide->centre - beside).norm() < 0.002);
  CHECK(std::abs(wide->normal.dot(kAxis)) > std::cos(5.0 * M_PI / 180.0));
  CHECK(wide->on_edges > 0.8);
  const auto near = fit_rim(cam, frames, disc, 1.1 * kR, &why, RimNormal::near_ray);
  if (near) {
    CAPTURE(near->normal.transpose(), near->on_edges);
    CHECK(std::abs(near->normal.dot(kAxis)) < std::cos(5.0 * M_PI / 180.0));
    CHECK(near->cost > wide->cost);
  }
}

TEST_CASE("correct_end moves to the rim's centre only when the images show no axis along the tool, and when asked") {
  const Camera cam = synthetic::camera();
  const auto poses = synthetic::turning_hand_poses(40, 13, kRim);
  const auto frames = circle_frames(cam, poses, {kRim, kBand}, 60, 8);
  EndOptions no_rim;
  no_rim.rim = false;
  const auto radii = [](std::vector<double> r) {
    EndOptions o;
    o.rim_radii = std::move(r);
    return o;
  };
  std::string why;
  const auto with = correct_end(cam, frames, synthetic::disc(kDisc, kR), {}, &why);
  INFO(why);
  REQUIRE(with.has_value());
  CHECK_FALSE(with->end.has_value());  // tool_end declined: the circles' edges run across the tool
  REQUIRE(with->rim.has_value());
  CHECK((with->to - kRim).norm() < 0.002);
  CHECK(with->from == kDisc);
  CHECK(with->note.find("rim") != std::string::npos);
  const auto without = correct_end(cam, frames, synthetic::disc(kDisc, kR), no_rim, &why);
  CHECK_FALSE(without.has_value());
  // Given radii override the estimate's (the voter's first candidates may be
  // larger than its inliers, or its scale no guide at all): the best fit wins.
  const auto tiny = correct_end(cam, frames, synthetic::disc(kDisc, 0.003), radii({0.003, 0.0}), &why);
  CHECK_FALSE(tiny.has_value());
  const auto ladder = correct_end(cam, frames, synthetic::disc(kDisc, 0.003), radii({0.003, 0.01, 0.02, 0.04, 0.08}), &why);
  INFO(why);
  REQUIRE(ladder.has_value());
  CHECK((ladder->to - kRim).norm() < 0.002);
  CHECK(std::abs(ladder->rim->radius - kR) < 0.002);
}

TEST_CASE("correct_end takes the widest clear rim from larger starts, where it lies on the edges at no fewer of its points") {
  // The voter's disc took in a part of the end: from its 24 mm radius
  // fit_rim's range ends at 34 mm, short of the 40 mm rim, and its circle
  // is a smaller one nearer the hand (a band drawn over 70 % of its turn).
  const Camera cam = synthetic::camera();
  const auto poses = synthetic::turning_hand_poses(40, 16, kRim);
  const Eigen::Vector3d inner{0.0, 0.0, 0.09};
  std::string why;
  const auto band_and_rim = ring_frames(cam, poses, {{kRim, kR}, {inner, 0.026, 0.7}}, 60, 10);
  const auto wider = correct_end(cam, band_and_rim, synthetic::disc(kDisc, 0.024), {}, &why);
  INFO(why);
  REQUIRE(wider.has_value());
  REQUIRE(wider->rim.has_value());
  INFO(wider->note);
  CAPTURE(wider->rim->radius, wider->rim->on_edges);
  CHECK((wider->to - kRim).norm() < 0.002);
  CHECK(std::abs(wider->rim->radius - kR) < 0.002);
  CHECK(wider->note.find("is a smaller one than the widest clear rim from larger starts") != std::string::npos);
  // A wider circle on fewer of its points is no rim to take over a clear
  // one: the end's 26 mm rim stays, against a 36 mm arc over 60 % of its
  // turn nearer the hand.
  const auto arc_and_end = ring_frames(cam, poses, {{kRim, 0.026}, {inner, 0.036, 0.6}}, 60, 11);
  const auto kept = correct_end(cam, arc_and_end, synthetic::disc(kDisc, 0.026), {}, &why);
  REQUIRE(kept.has_value());
  REQUIRE(kept->rim.has_value());
  INFO(kept->note);
  CAPTURE(kept->rim->radius, kept->rim->on_edges);
  CHECK((kept->to - kRim).norm() < 0.002);
  CHECK(std::abs(kept->rim->radius - 0.026) < 0.002);
  CHECK(kept->note.find("larger starts") == std::string::npos);
}

TEST_CASE("first_candidate_radius is the median first candidate's scale at the point's depth") {
  const Camera cam = synthetic::camera();
  const auto poses = synthetic::turning_hand_poses(21, 14, kRim);
  std::vector<Observation> obs;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Observation o;
    o.T_cam_hand = poses[i];
    const double z = (poses[i] * kRim).z();
    Candidate first;
    first.scale = (i % 3 == 0 ? 0.5 : 1.0) * kR * 525.0 / z;  // a third of them half as large
    Candidate second;
    second.scale = 3.0;
    o.candidates = {first, second};
    obs.push_back(o);
  }
  CHECK(first_candidate_radius(cam, obs, kRim) == Approx(kR).epsilon(1e-6));
  CHECK(first_candidate_radius(cam, {}, kRim) == 0.0);
}
