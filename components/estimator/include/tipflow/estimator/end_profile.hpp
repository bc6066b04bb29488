#pragma once

// tipflow, beyond the paper: the tool's end found again in every frame's own
// pixels. correct_end (rim.hpp) gives one rigid end in {H}: every frame's
// candidates move by the projection of the same 3D shift, so what stays in
// them is the voter's per-frame placement and whatever the subsampled edge
// sets (1 Canny edge in about 17 on a 640x480 frame) could not show. A
// sharp blade's outline then ends about a pixel short of its end, and a
// calibration error in the reported hand pose, which the image shows and a
// hand-labelled tip absorbs, is not followed.
//
// Here, near the end's projection in each frame, the grey levels themselves
// are read along the projected axis (where the silhouette ends) and across it
// just behind the end (where the tool's two sides lie): the strongest step of
// each profile, to a quarter of a pixel by a parabola through its peak. What
// the outline cannot show (a flat face's centre lies R |sin tilt| short of
// the outline's end, a rounded end's apex about D (1 - cos tilt)) comes from
// the model: the face's and the dome's reach is subtracted.
// OpenCV converts and blurs a small crop round the end; the profiles
// themselves, a few hundred bilinear reads along the tool's own directions,
// are read by hand (cv::remap would need maps built for each frame).
#include <cstdint>
#include <map>
#include <optional>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "tipflow/estimator/types.hpp"

namespace tipflow::estimator {

// The end to look for, in {H}: what correct_end and fit_end found.
struct EndModel {
  Eigen::Vector3d end = Eigen::Vector3d::Zero();    // the end's centre [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, out of the tool
  double face_radius = 0.0;                         // [m] a flat end face's radius; 0 for a pointed end
  double dome_radius = 0.0;                         // [m] a rounded end's radius (apex at `end`); 0: not rounded
  double width = 0.0;                               // [m] the tool's width near its end; 0: unknown (no sides)
};

struct EndProfileOptions {
  double along_px = 5.0;     // the outline's end is looked for within this distance of the model's [px of 640 px
                             // wide frames; never less in smaller ones]
  double min_step = 6.0;     // weakest grey-level step per pixel taken for the outline (8-bit units)
  double blur_sigma = 1.0;   // Gaussian blur before reading [px], as edge motion's
  double width_tolerance = 0.3;  // sides kept where their distance is within this fraction of the frames' median
  double thin_side_px = 12.0;    // with no width known, the sides are looked for this far to either side of the
                                 // model's axis [px of 640 px wide frames; never less in smaller ones]
};

// One frame's reading.
struct FrameProfile {
  Eigen::Vector2d d = Eigen::Vector2d::UnitX();  // the projected axis's unit direction (out of the tool)
  Eigen::Vector2d n = Eigen::Vector2d::UnitY();  // its normal
  double along = 0.0;   // [px] where the outline ends, along d, from where the model puts it
  bool sides = false;   // both sides found across the axis, behind the end
  double mid = 0.0;     // [px] with sides: their midline along n, from the model's axis
  double width = 0.0;   // with sides: their distance over the model's width in this frame; with no width known,
                        // their distance [px]
};

// Reads frame `image` (CV_8UC1 or CV_8UC3 BGR, the camera's size) seen from
// T_cam_hand. With the model's width known, the end is read along the
// model's axis and the sides just behind it, within about a width of the
// axis. With none (model.width 0: a thin tool whose sides few frames'
// edges showed, where the model's axis can pass a few pixels beside it), the
// sides come first: the strongest rising and falling steps within
// thin_side_px of the axis, 4 px behind the model's end, and the end is
// then read along their midline. Nullopt when the end is behind the camera, the axis is
// foreshortened (5 mm of it under a pixel), the end lies too near the
// image's border, or no step along the axis reaches min_step inside the
// search (the end is not seen: it is then left where the model puts it).
std::optional<FrameProfile> profile_end(const cv::Mat& image, const Camera& camera,
                                        const Eigen::Isometry3d& T_cam_hand, const EndModel& model,
                                        const EndProfileOptions& options = {});

// The image move of each frame's end from the model's: along its axis
// always, across it where the frame's sides lie about as far apart as in
// most frames (within width_tolerance of the median ratio to the model's
// width: a texture inside the outline, a label or bristles, gives a narrower
// pair that would pull the midline). `sided`, when given, receives the
// number of frames moved across.
std::map<std::uint64_t, Eigen::Vector2d> profile_moves(const std::map<std::uint64_t, FrameProfile>& profiles,
                                                       const EndProfileOptions& options = {},
                                                       int* sided = nullptr);

}  // namespace tipflow::estimator
