#include "validate.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/LU>

#include "number_text.hpp"

namespace tipflow::sequence_io::detail {
namespace {

std::string number_text(double value) { return format_double(value); }

std::optional<Problem> keyed(const std::string& key, std::optional<std::string> text) {
  if (!text) return std::nullopt;
  return Problem{key, *text};
}

}  // namespace

std::optional<std::string> non_finite_problem(std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      return "element " + std::to_string(i) + " is " + number_text(values[i]) +
             ", not a finite number";
  return std::nullopt;
}

std::optional<std::string> rigid_transform_problem(const Eigen::Matrix4d& T) {
  const Eigen::Matrix4d row_major = T.transpose();  // element numbers as written
  if (auto bad = non_finite_problem({row_major.data(), 16})) return bad;
  if (T.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    std::ostringstream out;
    out << "last row is [" << T.row(3) << "], must be [0 0 0 1]";
    return out.str();
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > kRigidTolerance)
    return "not rigid: rotation part is not orthonormal (max |R^T R - I| = " +
           number_text(off) + " > 1e-3)";
  const double det = R.determinant();
  if (std::abs(det - 1.0) > kRigidTolerance)
    return "not rigid: rotation part has determinant " + number_text(det) +
           ", must be +1 (a reflection is not a rotation)";
  return std::nullopt;
}

std::optional<std::string> image_size_problem(int width, int height) {
  if (width <= 0 || height <= 0)
    return "image size " + std::to_string(width) + "x" + std::to_string(height) +
           " is not positive";
  return std::nullopt;
}

std::optional<Problem> camera_matrix_problem(const Eigen::Matrix3d& K) {
  const Eigen::Matrix3d row_major = K.transpose();  // element numbers as written
  if (auto bad = non_finite_problem({row_major.data(), 9})) return Problem{"camera.K", *bad};
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0))
    return Problem{"camera.K", "focal lengths fx = " + number_text(K(0, 0)) +
                                   ", fy = " + number_text(K(1, 1)) + " must be positive"};
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
    return Problem{"camera.K", "not a pinhole matrix [fx s cx, 0 fy cy, 0 0 1]"};
  return std::nullopt;
}

std::optional<Problem> camera_problem(const CameraInfo& camera) {
  if (camera.width <= 0) return Problem{"camera.width", "must be a positive integer"};
  if (camera.height <= 0) return Problem{"camera.height", "must be a positive integer"};
  return camera_matrix_problem(camera.K);
}

std::optional<std::string> time_order_problem(double previous_t, double t,
                                              std::size_t previous_index) {
  if (t > previous_t) return std::nullopt;
  return "t = " + number_text(t) + " is not strictly greater than t = " +
         number_text(previous_t) + " of frame " + std::to_string(previous_index);
}

std::optional<std::string> radius_problem(double radius) {
  if (!std::isfinite(radius) || radius < 0.0)
    return "radius " + number_text(radius) + " must be a finite, non-negative number";
  return std::nullopt;
}

std::optional<Problem> frame_problem(const Frame& frame) {
  if (!std::isfinite(frame.t)) return Problem{"t", "is " + number_text(frame.t) + ", not finite"};
  if (auto bad = keyed("T_cam_hand", rigid_transform_problem(frame.T_cam_hand)))
    return bad;
  if (auto bad = keyed("joints", non_finite_problem(frame.joints))) return bad;
  if (frame.truth_tip_px)
    if (auto bad = keyed("truth_tip_px", non_finite_problem({frame.truth_tip_px->data(), 2})))
      return bad;
  if (frame.truth_tip_radius_px)
    return keyed("truth_tip_radius_px", radius_problem(*frame.truth_tip_radius_px));
  return std::nullopt;
}

std::optional<Problem> truth_problem(const Truth& truth) {
  if (truth.tip_hand)
    if (auto bad = keyed("truth.tip_hand", non_finite_problem({truth.tip_hand->data(), 3})))
      return bad;
  if (truth.tip_radius) return keyed("truth.tip_radius", radius_problem(*truth.tip_radius));
  return std::nullopt;
}

}  // namespace tipflow::sequence_io::detail
