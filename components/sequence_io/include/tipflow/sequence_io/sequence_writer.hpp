#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "tipflow/sequence_io/sequence.hpp"

namespace tipflow::sequence_io {

// Writes a sequence: frames/NNNNNN.png as frames are added, sequence.yaml on
// finish(). sequence.yaml is written to a temporary name and renamed, and any
// sequence.yaml already in `dir` is removed on construction, so an interrupted
// writer never leaves a sequence.yaml that looks complete.
class SequenceWriter {
 public:
  // Creates dir and dir/frames. Throws SequenceError for an invalid camera or
  // when the directories cannot be created.
  SequenceWriter(std::filesystem::path dir, CameraInfo camera);

  // Validates the frame like the reader does (rigid T_cam_hand, t strictly
  // increasing, finite numbers) and the image (8-bit grey or BGR, camera size),
  // then writes the image. Frame::image is ignored: the writer names the file
  // frames/NNNNNN.png after the frame's index.
  void add(const Frame& frame, const cv::Mat& image);

  // Writes sequence.yaml (with the truth fields that are set). Needs at least
  // one frame. No add() or finish() is accepted afterwards.
  void finish(const Truth& truth = {});

  std::size_t size() const noexcept { return frames_.size(); }
  const std::vector<Frame>& frames() const noexcept { return frames_; }

 private:
  std::filesystem::path dir_;
  CameraInfo camera_;
  std::vector<Frame> frames_;
  bool finished_ = false;
};

}  // namespace tipflow::sequence_io
