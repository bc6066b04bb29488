#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tipflow/sequence_io/error.hpp"

namespace tipflow::sequence_io {

// The exact value of the `format` key of a version-1 sequence.yaml.
inline constexpr const char* kFormatString = "tipflow-sequence/1";

// Pinhole camera, distortion already removed. K is row-major
// [fx 0 cx; 0 fy cy; 0 0 1] in pixels.
struct CameraInfo {
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
};

// One camera frame and the rigid transform from the hand frame {H} to the
// camera frame {C} when it was taken: p_C = T_cam_hand * [p_H; 1].
struct Frame {
  std::string image;  // path relative to the sequence directory, as written in the YAML
  double t = 0.0;     // seconds
  Eigen::Matrix4d T_cam_hand = Eigen::Matrix4d::Identity();
  std::vector<double> joints;  // radians, robot-specific order; may be empty
  std::optional<Eigen::Vector2d> truth_tip_px;  // evaluation only
  std::optional<double> truth_tip_radius_px;    // evaluation only
};

// Whole-sequence ground truth; evaluation only.
struct Truth {
  std::optional<Eigen::Vector3d> tip_hand{};  // metres, in {H}
  std::optional<double> tip_radius{};        // metres
};

struct Sequence {
  std::filesystem::path dir;
  CameraInfo camera;
  std::vector<Frame> frames;
  Truth truth;  // empty unless read with ReadOptions::load_truth

  // dir / frames[i].image; throws SequenceError if i is out of range.
  std::filesystem::path image_path(std::size_t i) const;
  // The image as stored: CV_8UC1 (grey) or CV_8UC3 (BGR). Throws SequenceError
  // when the file cannot be decoded or is not of the camera's size.
  cv::Mat load_image(std::size_t i) const;
};

struct ReadOptions {
  // Detectors and estimators must never see truth: by default every truth
  // key is ignored like an unknown key. When true they are read and checked.
  bool load_truth = false;
  // Check that every image exists, is a PNG and has the camera's size (from
  // the PNG header only, no decoding).
  bool check_images = true;
};

// Reads and validates SEQ/sequence.yaml. Throws SequenceError on anything the
// format forbids.
Sequence read_sequence(const std::filesystem::path& dir, const ReadOptions& options = {});

}  // namespace tipflow::sequence_io
