#pragma once

// Simulated test sequences for the perception pipeline and their scoring:
// the renderer turns a tool as an exploring robot would (people walking
// behind), the sequence_io writer stores frames, poses and truth; a detections
// CSV is then scored against the truth the detector never saw.
#include <cstdint>
#include <filesystem>
#include <string>

namespace tipflow::perception_eval {

struct SimSequenceSpec {
  std::string tool = "bottle";
  std::uint64_t seed = 1;
  int frames = 200;
  double duration_s = 15.0;
  int width = 640;
  int height = 480;
  std::string background = "video";  // video (people walking), procedural or none
};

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
