#include "perception_eval.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "tipflow/camera/hand_sweep.hpp"
#include "tipflow/camera/sim_renderer.hpp"
#include "tipflow/camera/tools.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"

namespace tipflow::perception_eval {

namespace sio = tipflow::sequence_io;
namespace cam = tipflow::camera;

namespace {

cam::HandSweep sweep_for(std::uint64_t seed, double duration_s) {
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cam::HandSweep s;
  s.centre = Eigen::Vector3d(0.02 + 0.06 * u(rng), 0.03 + 0.06 * u(rng), 0.45 + 0.2 * u(rng));
  s.tilt_amplitude = 0.35 + 0.2 * u(rng);
  s.roll_amplitude = 0.3 + 0.5 * u(rng);
  s.period = duration_s;
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

Eigen::Isometry3d random_hand_frame(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 104729 + 3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d origin;
  do {
    origin = Eigen::Vector3d(-0.12 + 0.24 * u(rng), -0.12 + 0.24 * u(rng), -0.08 + 0.10 * u(rng));
  } while (origin.norm() < 0.04 || origin.norm() > 0.12);
  // A unit quaternion of four normal deviates is a uniformly random rotation.
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = origin;
  return T;
}

// The replayed motion of SimSequenceSpec::poses_from: the source's poses
// (turned and reversed as the spec asks) and times.
struct Replay {
  std::vector<Eigen::Isometry3d> T_cam_hand;
  std::vector<double> t;
  sio::CameraInfo camera;
};

Replay replay_of(const SimSequenceSpec& spec) {
  sio::ReadOptions ro;
  ro.check_images = false;
  const sio::Sequence src = sio::read_sequence(spec.poses_from, ro);
  if (src.frames.size() < 2) throw std::invalid_argument("perception_eval: " + spec.poses_from.string() + " has under 2 frames to replay");
  Replay r;
  r.camera = src.camera;
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  for (const auto& f : src.frames) {
    Eigen::Isometry3d T;
    T.matrix() = f.T_cam_hand;
    r.T_cam_hand.push_back(T);
    r.t.push_back(f.t);
    pivot += T.translation();
  }
  pivot /= static_cast<double>(src.frames.size());
  std::mt19937_64 rng(spec.seed * 6151 + 11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double d = spec.replay_turn_deg * kDeg;
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(d * u(rng), Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(d / 3.0 * u(rng), Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(d / 3.0 * u(rng), Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  Eigen::Isometry3d about = Eigen::Isometry3d::Identity();  // the turn about the pivot, in {C}
  about.linear() = turn;
  about.translation() = pivot - turn * pivot;
  for (auto& T : r.T_cam_hand) T = about * T;
  if (spec.seed % 2 == 1) std::reverse(r.T_cam_hand.begin(), r.T_cam_hand.end());
  return r;
}

void write_sim_sequence(const std::filesystem::path& dir, const SimSequenceSpec& spec) {
  const bool replayed = !spec.poses_from.empty();
  const Replay replay = replayed ? replay_of(spec) : Replay{};
  const int frames = replayed ? static_cast<int>(replay.t.size()) : spec.frames;
  if (!replayed && (spec.frames < 2 || spec.duration_s <= 0))
    throw std::invalid_argument("perception_eval: need >= 2 frames and a duration");
  cam::RenderConfig rc;
  rc.width = replayed ? replay.camera.width : spec.width;
  rc.height = replayed ? replay.camera.height : spec.height;
  if (replayed) {
    rc.K = replay.camera.K;
  } else {
    rc.K(0, 0) = rc.K(1, 1) = 525.0 * spec.width / 640.0;
    rc.K(0, 2) = (spec.width - 1) / 2.0;
    rc.K(1, 2) = (spec.height - 1) / 2.0;
  }
  rc.tool = spec.tool;
  rc.background = cam::parse_background_mode(spec.background);
  rc.hand = cam::parse_hand_style(spec.hand);
  rc.seed = spec.seed;
  cam::SimRenderer renderer(rc);
  const cam::HandSweep sweep = sweep_for(spec.seed, spec.duration_s);
  const double phase = 3.0 * static_cast<double>(spec.seed % 5);
  sio::CameraInfo camera{rc.width, rc.height, rc.K};
  sio::SequenceWriter writer(dir, camera);
  // The frame the poses and the truth are written in, given in {G}.
  const Eigen::Isometry3d recorded = spec.poses_in_grip ? Eigen::Isometry3d::Identity() : spec.T_grip_hand;
  for (int i = 0; i < frames; ++i) {
    const double t = replayed ? replay.t[static_cast<std::size_t>(i)] : spec.duration_s * i / spec.frames;
    cam::RenderInput in;
    // The renderer draws the tool and the fist about the grip frame: its
    // pose, and the recorded hand frame's. A replayed pose is {H}'s.
    const Eigen::Isometry3d swept =
        replayed ? replay.T_cam_hand[static_cast<std::size_t>(i)] : cam::hand_sweep_pose(t + phase, sweep);
    in.T_cam_hand = replayed || spec.turn_about_hand ? swept * spec.T_grip_hand.inverse() : swept;
    in.t = t + phase;
    const cam::RenderOutput out = renderer.render(in);
    sio::Frame f;
    f.t = t;
    f.T_cam_hand = (in.T_cam_hand * recorded).matrix();
    if (out.tip_visible) {
      f.truth_tip_px = out.tip_px;
      f.truth_tip_radius_px = out.tip_radius_px;
    }
    writer.add(f, out.bgr);
  }
  const cam::ToolModel& tool = cam::tool(spec.tool);
  sio::Truth truth;
  truth.tip_hand = recorded.inverse() * tool.tip_hand;
  truth.tip_radius = tool.tip_radius;
  writer.finish(truth);
}

Score score_detections(const std::filesystem::path& sequence_dir, const std::filesystem::path& detections_csv) {
  sio::ReadOptions ro;
  ro.load_truth = true;
  ro.check_images = false;
  const sio::Sequence seq = sio::read_sequence(sequence_dir, ro);
  const auto dets = sio::read_detections(detections_csv, seq.frames.size());
  std::vector<const sio::FrameDetections*> by_frame(seq.frames.size(), nullptr);
  for (const auto& d : dets) by_frame[d.frame] = &d;
  Score s;
  std::vector<double> ratios;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const auto& f = seq.frames[i];
    if (!f.truth_tip_px) continue;
    ++s.visible;
    if (!by_frame[i]) continue;
    const double r = f.truth_tip_radius_px.value_or(0.0);
    const double limit = std::max(10.0, 1.5 * r);
    const auto& c = by_frame[i]->candidates;
    auto hit = [&](const sio::DetectionRow& row) { return std::hypot(row.u - f.truth_tip_px->x(), row.v - f.truth_tip_px->y()) <= limit; };
    if (hit(c.front())) {
      ++s.first_hits;
      if (c.front().scale_px && r > 0) ratios.push_back(*c.front().scale_px / r);
    }
    if (std::any_of(c.begin(), c.begin() + std::min<std::size_t>(5, c.size()), hit)) ++s.top5_hits;
  }
  s.median_scale_ratio = median(ratios);
  return s;
}

}  // namespace tipflow::perception_eval
