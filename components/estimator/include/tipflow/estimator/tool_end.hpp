#pragma once

// tipflow, beyond the paper: from the multi-scale voter's disc centre to the
// tool's end. The voter's strongest response to a broad tip is the centre of
// the largest disc that fits the tool's end (§4: votes land r_s inside every
// edge), so the 3D estimate of its detections is a point about one tip radius
// short of the end, along the tool. A labelled tip, and the shared format's
// truth, is the centre of the end itself. With the robot's knowledge of its
// hand the fix is rigid: move the estimate out along the tool's axis by the
// estimated tip radius.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "tipflow/estimator/types.hpp"

namespace tipflow::estimator {

// One motion-weighted image edge: position [px], direction along the edge
// [rad] and weight >= 0, as edge motion reports it.
struct ImageEdge {
  float x = 0.0f;
  float y = 0.0f;
  float theta = 0.0f;
  float weight = 0.0f;
};

// One frame for the axis fit: its pose and its edges.
struct EdgeFrame {
  Eigen::Isometry3d T_cam_hand = Eigen::Isometry3d::Identity();
  std::vector<ImageEdge> edges;
};

struct ToolEnd {
  Eigen::Vector3d disc_centre = Eigen::Vector3d::Zero();  // the estimate it started from, {H} [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // unit, pointing out of the tool, {H}
  Eigen::Vector3d end = Eigen::Vector3d::Zero();          // disc_centre + factor * radius * axis
  double shift = 0.0;                                     // [m]
  int frames = 0;                                         // frames whose line agrees with the axis
};

// The tool's axis from the images. Near the disc centre's projection the
// moving edges run mostly along the tool (its two sides are longer than its
// end), so each frame gives the axis's image direction there: the dominant
// orientation of the weighted edges within 3 tip radii (a doubled-angle mean,
// used when its coherence is at least 0.2). A direction a in {H} whose
// projection at c is parallel to that line in every frame satisfies
// n_i^T J_i a = 0 (J_i the 2x3 Jacobian of the projection at c, n_i the line's
// normal). Some frames' windows are dominated by the end, a rim or the fist,
// so a RANSAC over pairs of frames finds the direction most agree with (within
// 11.5 degrees), refined by a pattern search on the angles themselves; a weak
// prior holds the axis across the mean line of sight, which the ~15 degree
// spread of an exploration's views cannot fix. The sign points away from the
// hand frame's origin (from the image side when the axis passes across it).
// Nullopt, with the reason in `why`, when fewer than a quarter of the frames
// (or fewer than 5) agree.
std::optional<Eigen::Vector3d> tool_axis(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                         const Eigen::Vector3d& disc_centre, double tip_radius,
                                         std::string* why = nullptr);

// The end of the tool from an estimate of the voter's disc centre (with its
// tip_radius): nullopt with the reason in `why` when the estimate has no
// radius, the images fix no axis, or the axis lies more than 45 degrees from
// the ray from the hand frame's origin through the centre (a straight tool
// held in the fist points away from the hand; a broad rim's edges, as on a
// wide cup, then outvoted the sides, and no correction beats a wrong one).
std::optional<ToolEnd> tool_end(const Camera& camera, const std::vector<EdgeFrame>& frames, const Estimate& estimate,
                                double factor = 1.0, std::string* why = nullptr);

}  // namespace tipflow::estimator
