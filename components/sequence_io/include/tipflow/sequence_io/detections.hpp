#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "tipflow/sequence_io/error.hpp"

namespace tipflow::sequence_io {

// One row of a detections CSV: a tip candidate in one frame.
struct DetectionRow {
  int frame = 0;      // 0-based index into the sequence's frames
  double u = 0.0;     // pixels
  double v = 0.0;     // pixels
  std::optional<double> scale_px;  // tip radius in pixels; empty without a notion of scale
  double score = 0.0;              // the detector's own response value
};

// All candidates of one frame, best first (file order).
struct FrameDetections {
  int frame = 0;
  std::vector<DetectionRow> candidates;  // never empty

  const DetectionRow& best() const { return candidates.front(); }
};

// Reads a detections CSV. The result holds one entry per frame that has rows,
// in increasing frame order. Throws SequenceError naming the file and line.
std::vector<FrameDetections> read_detections(const std::filesystem::path& path,
                                             std::size_t n_frames);

// Writes a detections CSV (temporary name, then rename). Frames must be
// distinct and each must have at least one candidate.
void write_detections(const std::filesystem::path& path,
                      const std::vector<FrameDetections>& detections);

}  // namespace tipflow::sequence_io
