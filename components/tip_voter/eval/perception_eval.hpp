#pragma once

// Simulated test sequences for the perception pipeline and their scoring:
// the renderer turns a tool as an exploring robot would (people walking
// behind), the sequence_io writer stores frames, poses and truth; a detections
// CSV is then scored against the truth the detector never saw.
#include <cstdint>
#include <filesystem>
#include <string>

#include <Eigen/Geometry>

namespace tipflow::perception_eval {

struct SimSequenceSpec {
  std::string tool = "bottle";
  std::uint64_t seed = 1;
  int frames = 200;
  double duration_s = 15.0;
  int width = 640;
  int height = 480;
  std::string background = "video";  // video (people walking), procedural or none
  std::string hand = "fist";          // the hand's look: fist or gripper (camera::HandStyle)
  // The hand frame {H} the sequence records, given in the frame the tool is
  // rendered in ({G}: the tool along z_G from the origin, the fist about it).
  // Identity: the tool's axis runs through {H}'s origin, as this simulator
  // holds every tool; the independent renderer's sample holds its brush
  // about 0.1 m beside its hand frame's origin. The images do not change
  // with it, only the poses and the truth: a pipeline that reads the same
  // images the same way in any hand frame gives the same tip.
  Eigen::Isometry3d T_grip_hand = Eigen::Isometry3d::Identity();
  // Whose origin the exploration turns about: false, the grip's (the images
  // do not depend on T_grip_hand); true, {H}'s, as the sample's renderer
  // turns its hand about a point 0.1 m beside the brush (the images change).
  bool turn_about_hand = false;
  // Write the poses and the truth in the grip frame {G} whatever
  // T_grip_hand is: with turn_about_hand, the images of a hand turned about
  // {H}'s origin beside the tool, recorded as this simulator's own hand
  // frame records them. What then differs from the same images recorded in
  // {H} is only what a pipeline reads from the hand frame's origin.
  bool poses_in_grip = false;
  // Replayed motion: each frame's T_cam_hand, time, and the camera (K and
  // size) of another sequence, as the shared sample's renderer moved its
  // hand, instead of the simulator's own sweep. T_grip_hand then places the
  // tool in that sequence's hand frame, as turn_about_hand does; `frames`,
  // `duration_s`, `width` and `height` are the replayed sequence's.
  std::filesystem::path poses_from;
  // With poses_from: the whole replayed motion turned by a rotation drawn
  // from the seed, about the mean position of {H}'s origin in the camera:
  // up to this angle about the line of sight, a third of it about each of
  // the image's axes [deg]; and an odd seed replays the motion backwards.
  double replay_turn_deg = 0.0;
};

// A hand frame like another robot's or renderer's, drawn from `seed`: its
// origin 0.04-0.12 m from the grip's, anywhere from 0.08 m behind the grip
// (towards the wrist) to 0.02 m out along the tool, and a uniformly random
// orientation. The tool's tip then lies off every axis of {H}, and its axis
// passes beside the origin (the sample's: 0.1 m beside it, 27 deg from the
// ray to the tip).
Eigen::Isometry3d random_hand_frame(std::uint64_t seed);

// Writes SEQ_DIR (frames + sequence.yaml with truth). The exploration is
// hand_sweep_pose with a seed-dependent distance (0.45-0.65 m), phase and
// amplitudes: rotations mostly about x_H / y_H, some spin about z_H.
void write_sim_sequence(const std::filesystem::path& dir, const SimSequenceSpec& spec);

struct Score {
  int visible = 0;         // frames with a truth tip
  int first_hits = 0;      // first candidate within max(10 px, 1.5 r)
  int top5_hits = 0;       // one of the first five candidates within it
  double median_scale_ratio = -1.0;  // first candidate's scale / true radius, over first hits; < 0: none
  double first_hit_rate() const { return visible ? static_cast<double>(first_hits) / visible : 0.0; }
  double top5_hit_rate() const { return visible ? static_cast<double>(top5_hits) / visible : 0.0; }
};

// Scores detections (frame,u,v,scale_px,score) against the sequence's truth_tip_px.
Score score_detections(const std::filesystem::path& sequence_dir, const std::filesystem::path& detections_csv);

}  // namespace tipflow::perception_eval
