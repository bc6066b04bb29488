#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "tipflow/sequence_io/sequence.hpp"

namespace tipflow::sequence_io::detail {

// Checks shared by the reader and the writer, so both accept exactly the
// same sequences. Each returns what is wrong, or nothing.
struct Problem {
  std::string key;
  std::string text;
};

// Tolerance of the spec on R^T R - I (and, by extension, on det R - 1).
inline constexpr double kRigidTolerance = 1e-3;

std::optional<std::string> non_finite_problem(std::span<const double> values);
std::optional<std::string> rigid_transform_problem(const Eigen::Matrix4d& T);
std::optional<std::string> image_size_problem(int width, int height);
std::optional<Problem> camera_matrix_problem(const Eigen::Matrix3d& K);
std::optional<Problem> camera_problem(const CameraInfo& camera);
std::optional<std::string> time_order_problem(double previous_t, double t,
                                              std::size_t previous_index);
std::optional<std::string> radius_problem(double radius);
// Every key of a frame except `image` and the time order.
std::optional<Problem> frame_problem(const Frame& frame);
std::optional<Problem> truth_problem(const Truth& truth);

}  // namespace tipflow::sequence_io::detail
