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

// A thin tool (radius R, `length` long behind its end along unit `axis`)
// with its end, held in a fist: `fingers` lines across it, 40 mm long and 8 mm apart, the
// first `fist_back` behind the end, as strong as the tool's sides.
EdgeFrame fisted_frame(const Camera& cam, const Eigen::Isometry3d& T, const Eigen::Vector3d& end,
                       const Eigen::Vector3d& axis, double R, double length, double fist_back, int fingers) {
  EdgeFrame f;
  f.T_cam_hand = T;
  const Eigen::Vector2d e = predict(cam, T, end), b = predict(cam, T, end - length * axis);
  const Eigen::Vector2d d = (e - b).normalized(), n(-d.y(), d.x());
  const double px_per_m = cam.K(0, 0) / (T * end).z();
  const auto angle = [](const Eigen::Vector2d& v) {
    return static_cast<float>(std::atan(v.y() / (std::abs(v.x()) > 1e-9 ? v.x() : 1e-9)));
  };
  for (double t = 0; t <= (e - b).norm(); t += 2.0)
    for (const double side : {-1.0, 1.0}) {
      const Eigen::Vector2d x = b + t * d + side * R * px_per_m * n;
      f.edges.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()), angle(d), 1.0f});
    }
  for (double t = -R * px_per_m; t <= R * px_per_m; t += 1.0) {  // its end
    const Eigen::Vector2d x = e + t * n;
    f.edges.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()), angle(n), 1.0f});
  }
  for (int j = 0; j < fingers; ++j) {
    const Eigen::Vector2d c = predict(cam, T, end - (fist_back + 0.008 * j) * axis);
    for (double t = -0.02 * px_per_m; t <= 0.02 * px_per_m; t += 1.0) {
      const Eigen::Vector2d x = c + t * n;
      f.edges.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()), angle(n), 1.0f});
    }
  }
  return f;
}

using synthetic::faced_frame;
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
    const auto median = tool_end(cam, frames, disc(centre, R), 1.0, &why, true, false);
    REQUIRE(median.has_value());
    CHECK((median->end - end).norm() < 0.003);
    CHECK(median->frames > 60);
    // fit_end on top: this clutter is as strong as the outline and lies
    // beyond the end, in the band where the outline's end is looked for, in
    // about half the frames. The median shrugs it off; the fit's robust loss
    // only limits it (in the pipeline the kinematic gate weakens such edges).
    // Here it may also decline (a face between a point's and a flat end's).
    const auto t = tool_end(cam, frames, disc(centre, R), 1.0, &why);
    REQUIRE(t.has_value());
    CHECK(t->median_end == median->end);
    if (t->fit) CHECK((t->end - t->median_end).norm() <= 2 * R);
    else CHECK(t->end == t->median_end);
    CHECK((t->end - end).norm() < 0.005);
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

TEST_CASE("tool_end finds a thin tool's axis through a narrower window when the voter's disc took in the fist") {
  const Camera cam = synthetic::camera();
  const double R = 0.004;  // a marker's barrel
  const Eigen::Vector3d axis(0, 0, 1), end(0.0, 0.0, 0.14);
  const auto poses = synthetic::turning_hand_poses(120, 11, end);
  std::vector<EdgeFrame> frames;
  for (const auto& T : poses) frames.push_back(fisted_frame(cam, T, end, axis, R, 0.1, 0.035, 5));
  // The voter's disc: fist and end together, 45 mm, centred 15 mm short.
  const Estimate e = disc(end - 0.015 * axis, 0.045);
  std::string why;
  // Through the voter's window the fingers outweigh the tool's sides.
  const auto wide = tool_axis(cam, frames, e.tip_hand, e.tip_radius, &why);
  REQUIRE(wide.has_value());
  CHECK(std::abs(wide->dot(axis)) < std::cos(45.0 * M_PI / 180.0));
  const auto t = tool_end(cam, frames, e, 1.0, &why, true, false);
  INFO(why);
  REQUIRE(t.has_value());
  CAPTURE(t->window_radius, t->axis.transpose(), t->end.transpose());
  CHECK(t->window_radius <= 0.5 * e.tip_radius);
  CHECK(std::acos(std::min(1.0, t->axis.dot(axis))) < 5.0 * M_PI / 180.0);
  CHECK((t->end - end).norm() < 0.004);
  CHECK((e.tip_hand - end).norm() > 0.014);  // where it started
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
    // Without fit_end, which measures the midline again from the end.
    const auto t = tool_end(cam, frames, disc(c, R), 1.0, &why, true, false);
    REQUIRE(t.has_value());
    const auto plain = tool_end(cam, frames, disc(c, R), 1.0, &why, false, false);
    REQUIRE(plain.has_value());
    CHECK(plain->across.norm() == 0.0);
    CHECK((t->end - end).norm() < (plain->end - end).norm());
    // With it, either way; the clutter beyond the end (see the first test)
    // costs it some of the median's accuracy.
    for (const bool centre : {true, false}) {
      const auto fitted = tool_end(cam, frames, disc(c, R), 1.0, &why, centre, true);
      REQUIRE(fitted.has_value());
      INFO(fitted->fit_note);
      REQUIRE(fitted->fit.has_value());
      CHECK((fitted->end - end).norm() < 0.006);
    }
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
  REQUIRE(t->fit.has_value());
  CAPTURE(t->fit->face_radius, t->fit->tilt_deg, t->end.transpose(), t->median_end.transpose());
  CHECK(t->extent_frames > 60);
  CHECK(std::abs(t->shift - R) < 0.002);
  CHECK((t->end - end).norm() < 0.003);
  // No edges at all: no outline's end (tool_end then falls back to the radius).
  std::vector<EdgeFrame> empty;
  for (const auto& T : poses) empty.push_back(EdgeFrame{T, {}});
  CHECK_FALSE(outline_extent(cam, empty, centre, axis, R).has_value());
}

TEST_CASE("fit_end finds a flat face's centre, and the depth the median move leaves wrong") {
  const Camera cam = synthetic::camera();
  const double face = 0.015;
  const Eigen::Vector3d axis(0, 0, 1), end(0.0, 0.0, 0.2);
  std::vector<EdgeFrame> frames;
  for (const auto& T : synthetic::turning_hand_poses(150, 11, end)) frames.push_back(faced_frame(cam, T, end, axis, face, face));
  // The voter's disc a face radius inside the end, and its estimate 6 mm
  // off along the line of sight (x_H points at the camera).
  const Eigen::Vector3d centre = end - face * axis + Eigen::Vector3d(0.006, 0, 0);
  std::string why;
  const auto median = tool_end(cam, frames, disc(centre, face), 1.0, &why, true, false);
  INFO(why);
  REQUIRE(median.has_value());
  const auto fitted = tool_end(cam, frames, disc(centre, face), 1.0, &why, true, true);
  REQUIRE(fitted.has_value());
  INFO(fitted->fit_note);
  REQUIRE(fitted->fit.has_value());
  CAPTURE(median->end.transpose(), fitted->end.transpose(), fitted->fit->face_radius, fitted->fit->tilt_deg);
  CHECK((median->end - end).norm() > 0.003);  // the face's reach and the depth, left
  CHECK((fitted->end - end).norm() < 0.0015);
  CHECK(fitted->fit->face_radius == Approx(face).margin(0.003));
  CHECK(fitted->fit->along_frames > 100);
}

TEST_CASE("fit_end finds a rounded end's apex: a dome, which a flat face fits worse") {
  // A brush's tuft, as a hemisphere on a 24 mm wide tool: its outline ends
  // about D (1 - cos tilt) beyond the apex's image, not R |sin tilt| beyond
  // a face's centre. The flat model alone finds a face between a point's
  // and a flat end's here and declines; on brush-93 and -94 of the
  // paper-like exploration it sized one at its bound and left the tip
  // 10.5-11.1 mm off.
  const Camera cam = synthetic::camera();
  const double dome = 0.012;
  const Eigen::Vector3d axis(0, 0, 1), apex(0.0, 0.0, 0.2);
  std::vector<EdgeFrame> frames;
  for (const auto& T : synthetic::turning_hand_poses(150, 29, apex))
    frames.push_back(synthetic::domed_frame(cam, T, apex, axis, dome));
  std::string why;
  // Started 5 mm off along the line of sight (x_H points at the camera).
  const auto f = fit_end(cam, frames, apex - Eigen::Vector3d(0.005, 0, 0), axis, dome, &why);
  INFO(why);
  REQUIRE(f.has_value());
  CAPTURE(f->end.transpose(), f->face_radius, f->dome_radius, f->tilt_deg, f->width);
  CHECK(f->width == Approx(2 * dome).margin(0.003));
  CHECK(f->face_radius == 0.0);
  CHECK(f->dome_radius == Approx(dome).margin(0.003));
  CHECK((f->end - apex).norm() < 0.0015);
}

TEST_CASE("fit_end gives a pointed end no face, and finds an axis tilted toward the camera") {
  const Camera cam = synthetic::camera();
  const Eigen::Vector3d end(0.0, 0.0, 0.2);
  for (const double lean : {0.0, 0.25}) {
    // The true axis leans `lean` rad toward the camera; fit_end starts from
    // the upright one, as a frames' line directions leave it.
    const Eigen::Vector3d truth = Eigen::Vector3d(std::sin(lean), 0, std::cos(lean));
    std::vector<EdgeFrame> pointed, faced;
    for (const auto& T : synthetic::turning_hand_poses(150, 17, end)) {
      pointed.push_back(faced_frame(cam, T, end, truth, 0.0, 0.008));
      faced.push_back(faced_frame(cam, T, end, truth, 0.015, 0.015));
    }
    std::string why;
    const auto p = fit_end(cam, pointed, end - Eigen::Vector3d(0.004, 0, 0), Eigen::Vector3d::UnitZ(), 0.008, &why);
    INFO(why);
    REQUIRE(p.has_value());
    CAPTURE(lean, p->end.transpose(), p->face_radius, p->tilt_deg);
    CHECK((p->end - end).norm() < 0.0015);
    CHECK(p->face_radius < 0.002);
    CHECK(p->dome_radius < 0.002);
    const auto f = fit_end(cam, faced, end - Eigen::Vector3d(0.004, 0, 0), Eigen::Vector3d::UnitZ(), 0.015, &why);
    REQUIRE(f.has_value());
    CAPTURE(f->end.transpose(), f->face_radius, f->tilt_deg, f->axis.transpose());
    CHECK((f->end - end).norm() < 0.0015);
    CHECK(f->face_radius == Approx(0.015).margin(0.003));
    CHECK(f->dome_radius == 0.0);
    // A face's reach shows the tilt; with none there is no reason to tilt.
    if (lean == 0.0) CHECK(f->tilt_deg == 0.0);
    else CHECK(std::acos(std::min(1.0, f->axis.dot(truth))) < 5.0 * M_PI / 180.0);
  }
  // A small flat tip on a tool that narrows to it, as a brush's tuft: the
  // flat model's face comes out between a point's and a flat end's (with
  // that model alone the fit declined here); the narrowing outline fits as
  // a rounded end, and the tip comes out within 1.5 mm.
  {
    std::vector<EdgeFrame> rounded;
    for (const auto& T : synthetic::turning_hand_poses(150, 19, end)) rounded.push_back(faced_frame(cam, T, end, Eigen::Vector3d::UnitZ(), 0.006, 0.015));
    std::string why;
    const auto r = fit_end(cam, rounded, end - Eigen::Vector3d(0.004, 0, 0), Eigen::Vector3d::UnitZ(), 0.015, &why);
    CAPTURE(r ? r->face_radius : -1.0, r ? r->dome_radius : -1.0, r ? r->width : -1.0, why);
    const double off = r ? (r->end - end).norm() : -1.0;
    CAPTURE(off);
    REQUIRE(r.has_value());
    CHECK(r->face_radius == 0.0);
    CHECK(r->dome_radius > 0.4 * r->width);
    CHECK(off < 0.0015);
    // A smaller tip (3 mm on a tool narrowing from 15) fits as neither
    // model's end: the fit declines rather than trade a wrong size against
    // depth.
    std::vector<EdgeFrame> small_tip;
    for (const auto& T : synthetic::turning_hand_poses(150, 19, end)) small_tip.push_back(faced_frame(cam, T, end, Eigen::Vector3d::UnitZ(), 0.003, 0.015));
    CHECK_FALSE(fit_end(cam, small_tip, end - Eigen::Vector3d(0.004, 0, 0), Eigen::Vector3d::UnitZ(), 0.015, &why).has_value());
    CHECK_THAT(why, Catch::Contains("neither pointed nor"));
  }
  // With a factor other than 1, tool_end leaves the move as scaled.
  {
    std::vector<EdgeFrame> faced;
    for (const auto& T : synthetic::turning_hand_poses(150, 17, end)) faced.push_back(faced_frame(cam, T, end, Eigen::Vector3d::UnitZ(), 0.015, 0.015));
    std::string why;
    const auto t = tool_end(cam, faced, disc(end - 0.015 * Eigen::Vector3d::UnitZ(), 0.015), 0.5, &why, true, true);
    REQUIRE(t.has_value());
    CHECK_FALSE(t->fit.has_value());
    CHECK(t->end == t->median_end);
    CHECK_THAT(t->fit_note, Catch::Contains("scaled"));
  }
  // Frames whose edges are scattered at random: each shows an "end", and
  // they disagree by tens of pixels; no fit rather than a made-up end.
  std::mt19937 rng(5);
  std::vector<EdgeFrame> scattered;
  for (const auto& T : synthetic::turning_hand_poses(100, 23, end)) {
    EdgeFrame f;
    f.T_cam_hand = T;
    const Eigen::Vector2d e = predict(cam, T, end);
    std::uniform_real_distribution<double> u(-60, 60), ang(-M_PI / 2, M_PI / 2);
    for (int k = 0; k < 15; ++k)
      f.edges.push_back({static_cast<float>(e.x() + u(rng)), static_cast<float>(e.y() + u(rng)),
                         static_cast<float>(ang(rng)), 1.0f});
    scattered.push_back(std::move(f));
  }
  {
    std::string why;
    CHECK_FALSE(fit_end(cam, scattered, end, Eigen::Vector3d::UnitZ(), 0.015, &why).has_value());
    CHECK_THAT(why, Catch::Contains("disagree"));
  }
  // Frames that do not show the outline's end: nothing to fit.
  std::vector<EdgeFrame> empty;
  for (const auto& T : synthetic::turning_hand_poses(20, 3, end)) empty.push_back(EdgeFrame{T, {}});
  std::string why;
  CHECK_FALSE(fit_end(cam, empty, end, Eigen::Vector3d::UnitZ(), 0.01, &why).has_value());
  CHECK_THAT(why, Catch::Contains("outline ends"));
}

TEST_CASE("tool_end looks through wider windows when the voter's disc is too small to see past a broad end's rim") {
  const Camera cam = synthetic::camera();
  const double R = 0.012;  // a bottle's neck
  const Eigen::Vector3d axis(0, 0, 1), end(0.0, 0.0, 0.2);
  const auto poses = synthetic::turning_hand_poses(120, 13, end);
  // The neck's two sides, 100 mm long, and its mouth: the end line and the
  // lip's second edge 1.5 mm behind it (half as dense), both across the tool.
  std::vector<EdgeFrame> frames;
  for (const auto& T : poses) {
    EdgeFrame f = fisted_frame(cam, T, end, axis, R, 0.1, 0.0, 0);
    // fisted_frame's last edges are its end line, one per pixel across 2 R.
    const std::size_t n_end = static_cast<std::size_t>(std::floor(2 * R * cam.K(0, 0) / (T * end).z())) + 1;
    const Eigen::Vector2d lip = predict(cam, T, end - 0.0015 * axis) - predict(cam, T, end);
    const std::size_t all = f.edges.size();
    for (std::size_t k = all - n_end; k < all; k += 2) {
      ImageEdge m = f.edges[k];
      m.x += static_cast<float>(lip.x());
      m.y += static_cast<float>(lip.y());
      f.edges.push_back(m);
    }
    frames.push_back(std::move(f));
  }
  // A live voter's disc at r_min: 2.5 mm, just inside the mouth.
  const Estimate e = disc(end - 0.002 * axis, 0.0025);
  std::string why;
  CHECK_FALSE(tool_end(cam, frames, e, 1.0, &why, true, false).has_value());
  CHECK_THAT(why, Catch::Contains("across"));
  const auto t = tool_end(cam, frames, e, 1.0, &why, true, false, {0.005, 0.01, 0.02});
  INFO(why);
  REQUIRE(t.has_value());
  CAPTURE(t->window_radius, t->axis.transpose(), t->end.transpose());
  CHECK(t->window_radius > e.tip_radius);
  CHECK(std::acos(std::min(1.0, t->axis.dot(axis))) < 5.0 * M_PI / 180.0);
  CHECK((t->end - end).norm() < 0.004);
  // Only radii beyond the disc's are tried: none here, and no axis.
  CHECK_FALSE(tool_end(cam, frames, e, 1.0, &why, true, false, {0.001, 0.002}).has_value());
}

TEST_CASE("tool_end with narrower_when_weak: a disc axis few frames agree on gives way to a narrower window's") {
  // A marker held 7 cm beside {H}'s origin: its axis (+z) lies 34 deg from
  // the ray through the voter's disc, a 45 mm disc centred 15 mm short of
  // its end. Far behind the end, inside that disc's window only, the fist
  // shows a strong edge along D in 4 frames of 10 (D 11 deg from the ray)
  // and along another direction in 3 of 10: the disc's axis is D, which
  // fewer than half the frames agree on, near enough the ray to pass.
  const Camera cam = synthetic::camera();
  const double R = 0.004;
  const Eigen::Vector3d axis(0, 0, 1), end(0.0, 0.07, 0.12);
  const Eigen::Vector3d D = Eigen::Vector3d(0, 1, 1).normalized(), D2(1, 0, 0);
  const auto poses = synthetic::turning_hand_poses(60, 17, end);
  std::vector<EdgeFrame> frames;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto& T = poses[k];
    EdgeFrame f = fisted_frame(cam, T, end, axis, R, 0.1, 0.0, 0);
    const int slot = static_cast<int>(k % 10);
    if (slot < 7) {
      const Eigen::Vector3d dir = slot < 4 ? D : D2, mid = end - 0.08 * axis;
      const Eigen::Vector2d p = predict(cam, T, mid - 0.015 * dir), q = predict(cam, T, mid + 0.015 * dir);
      const Eigen::Vector2d u = (q - p).normalized();
      const auto theta = static_cast<float>(std::atan(u.y() / (std::abs(u.x()) > 1e-9 ? u.x() : 1e-9)));
      for (double t = 0; t <= (q - p).norm(); t += 0.5) {
        const Eigen::Vector2d x = p + t * u;
        f.edges.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()), theta, 8.0f});
      }
    }
    frames.push_back(std::move(f));
  }
  const Estimate e = disc(end - 0.015 * axis, 0.045);
  REQUIRE(std::acos(e.tip_hand.normalized().dot(axis)) * 180.0 / M_PI > 30.0);  // beyond the 15 deg retries
  std::string why;
  const auto plain = tool_end(cam, frames, e, 1.0, &why, true, false);
  INFO(why);
  REQUIRE(plain.has_value());
  CAPTURE(plain->axis.transpose(), plain->frames);
  CHECK(weak_axis(plain->frames, static_cast<int>(frames.size())));
  CHECK(std::acos(std::min(1.0, std::abs(plain->axis.dot(axis)))) > 20.0 * M_PI / 180.0);
  CHECK(plain->disc_axis_frames == -1);
  const auto t = tool_end(cam, frames, e, 1.0, &why, true, false, {}, kRetryAxisAngleDeg, true);
  REQUIRE(t.has_value());
  CAPTURE(t->window_radius, t->axis.transpose(), t->frames, t->end.transpose());
  CHECK(t->disc_axis_frames == plain->frames);
  CHECK(t->window_radius < e.tip_radius);
  CHECK_FALSE(weak_axis(t->frames, static_cast<int>(frames.size())));
  CHECK(std::acos(std::min(1.0, t->axis.dot(axis))) < 5.0 * M_PI / 180.0);
  CHECK((t->end - end).norm() < 0.004);
  // Where the disc's own axis is one most frames agree on, nothing changes.
  std::vector<EdgeFrame> clean;
  for (const auto& T : poses) clean.push_back(fisted_frame(cam, T, end, axis, R, 0.1, 0.0, 0));
  const auto c = tool_end(cam, clean, e, 1.0, &why, true, false, {}, kRetryAxisAngleDeg, true);
  REQUIRE(c.has_value());
  CHECK(c->disc_axis_frames == -1);
  CHECK(c->window_radius == e.tip_radius);
}
