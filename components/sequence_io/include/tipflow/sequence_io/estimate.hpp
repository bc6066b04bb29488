#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tipflow/sequence_io/error.hpp"

namespace tipflow::sequence_io {

// What the 3D estimator writes: the maximum-likelihood tip position in {H}
// (paper eq 2) and how well it explains the detections.
struct EstimateFile {
  Eigen::Vector3d tip_hand = Eigen::Vector3d::Zero();  // metres, in {H}
  std::optional<Eigen::Matrix3d> covariance;           // metres^2
  int detections_used = 0;   // rows treated as inliers
  int detections_total = 0;  // rows available
  double reprojection_rms_px = 0.0;  // over the inliers
  std::vector<std::string> notes;    // free text, e.g. warnings
};

// Writes the estimate YAML (temporary name, then rename).
void write_estimate(const std::filesystem::path& path, const EstimateFile& estimate);

// Reads an estimate YAML; unknown keys are ignored. Throws SequenceError.
EstimateFile read_estimate(const std::filesystem::path& path);

}  // namespace tipflow::sequence_io
