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

// fit_end's answer: the end, the axis it used, and the end face's radius.
struct EndFit {
  Eigen::Vector3d end = Eigen::Vector3d::Zero();     // {H} [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit, {H}: the given axis, or it tilted
  double face_radius = 0.0;                          // [m]: 0 for a pointed end
  double dome_radius = 0.0;                          // [m] a rounded end's cap (then face_radius is 0)
  double width = 0.0;                                // [m] the tool's median width near its end (0: unseen)
  double tilt_deg = 0.0;                             // the angle between that axis and the given one (unsigned)
  int along_frames = 0;                              // frames that showed where the outline ends
  int across_frames = 0;                             // frames that showed both sides
};

// [m] Two sides near the end farther apart than this are not one tool's end
// but its end and the fist holding it (docs/results-perception.md,
// fourteenth session): no move across the tool, no fit to every frame.
inline constexpr double kMaxEndWidth = 0.040;
// Sides `width` apart [m] near the end are the fist's and the end's.
inline bool fist_wide(double width) { return width > kMaxEndWidth; }

struct ToolEnd {
  Eigen::Vector3d disc_centre = Eigen::Vector3d::Zero();  // the estimate it started from, {H} [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // unit, pointing out of the tool, {H}
  Eigen::Vector3d end = Eigen::Vector3d::Zero();          // fit->end when fitted, else median_end
  Eigen::Vector3d across = Eigen::Vector3d::Zero();       // move onto the tool's axis line, {H} [m]
  double window_radius = 0.0;                             // [m] sizing the windows: tip_radius, or a retry's
  double shift = 0.0;                                     // [m] along the axis: factor * outline extent (or radius)
  int extent_frames = 0;                                  // frames that showed the outline's end (0: radius used)
  int frames = 0;                                         // frames whose line agrees with the axis
  int centred_frames = 0;                                 // frames that showed both sides (centre_across)
  double sides_width = 0.0;  // [m] their median distance apart there (0: fewer than 5 frames showed them)
  std::string centre_note;                                // why there is no move across, when there is none
  Eigen::Vector3d median_end = Eigen::Vector3d::Zero();   // disc_centre + across + shift * axis
  std::optional<EndFit> fit;                              // fit_end's answer, when it was taken
  std::string fit_note;                                   // why it was not, with `fit`
  double width_seen = 0.0;  // [m] the tool's median width near its end as fit_end measured it, taken or not (0: unseen)
  // With `narrower_when_weak`: the frames that agreed on the voter's disc's
  // own axis, which a narrower window's replaced (-1: not replaced).
  int disc_axis_frames = -1;
};

// An axis that fewer than half of the `frames` frames agree on.
inline bool weak_axis(int agreeing, int frames) { return 2 * agreeing < frames; }
// An end's axis that may run across a broad end instead (a cup's rim seen
// from the side, a bottle's mouth, the fist): weak over `frames` frames, or
// with its two sides near the end as far apart as the fist and the end.
inline bool doubtful_axis(const ToolEnd& e, int frames) {
  return weak_axis(e.frames, frames) || fist_wide(e.sides_width);
}

// The tool's axis from the images. Near the disc centre's projection the
// moving edges run mostly along the tool (its two sides are longer than its
// end), so each frame gives the axis's image direction there: the dominant
// orientation of the weighted edges within 3 tip radii (a doubled-angle mean,
// used when its coherence is at least 0.2). A direction a in {H} whose
// projection at c is parallel to that line in every frame satisfies
// n_i^T J_i a = 0 (J_i the 2x3 Jacobian of the projection at c, n_i the line's
// normal). Some frames' windows are dominated by the end, a rim or the fist,
// so a RANSAC over pairs of frames finds the direction most agree with (within
// 11.5 degrees), refined by a pattern search on the angles themselves; a very
// weak prior leans the axis across the mean line of sight, only enough to
// settle it where the ~15 degree spread of an exploration's views leaves it
// free (a stronger one tilts a tool that points partly toward the camera
// away from it). The sign points away from the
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
//
// Before declining for want of an axis, it looks again through windows of
// half, a quarter and an eighth of the radius: the voter's disc can take in
// the fist with a thin tool's end (a marker's 1-2 px nib at 320x240 comes out
// as a disc of 4-5 cm), and a window of 3 such radii holds mostly the fist's
// edges. The first narrower axis within 15 degrees of that ray is taken, and
// its radius (window_radius) then sizes every step below in place of the
// voter's. Over 85 simulated sequences this moved 6 markers from 13.5-92 mm
// to 3.4-8.2 mm, and no other sequence's detections changed
// (docs/results-perception.md, seventh session).
//
// Then, when none of those shows it either, through the wider windows of
// `wider_radii` [m], smallest first, each larger than the radius, under the
// same 15 degree rule (`retry_angle_deg`; correct_end asks again with 45
// when the rim it falls back on is the fist's, see rim.hpp). The voter's
// radius can be no guide the other way too: a live voter without the
// re-detection passes' scale weighting puts a bottle's mouth at r_min
// (2.5 mm), and a window that small holds only the mouth's rim, which runs
// across the tool; at 10 mm the neck's sides show the axis (the live
// demo's bottle: 11.9 -> 2.9 mm; twelfth session).
//
// The move along the axis is `factor` times the outline's extent beyond the
// centre (outline_extent), at most twice factor * radius; factor * radius when
// too few frames show where the outline ends, unless the radius is a wider
// window's, which says nothing of the end's size: it then declines.
//
// With `centre`, the disc centre is first moved across the axis onto the
// tool's axis line (centre_across); without, or when that declines (see
// centre_note), only along it.
//
// With `fit` (and a factor of 1: the fit would undo any other), that end is
// then refined by fit_end (below) from every frame at once; the fit is taken
// unless it declines or moves the end more than two tip radii: a
// refinement, not a new answer (fit_note says which). `axis` stays the one
// the frames' lines gave; a tilted one is fit->axis.
// An axis more than this from the ray from the hand through the disc centre
// runs across the tool [deg]; the narrower and wider windows' axis is taken
// only within kRetryAxisAngleDeg of it.
inline constexpr double kMaxAxisAngleDeg = 45.0;
inline constexpr double kRetryAxisAngleDeg = 15.0;
// With `narrower_when_weak`, a disc axis that fewer than half the frames
// agree on (weak_axis) is also replaced by the first narrower window's axis
// that most frames agree on, held to kMaxAxisAngleDeg: the disc took in the
// fist with a thin tool's end, and the fist's edges gave it a direction
// few frames share (disc_axis_frames says so).
std::optional<ToolEnd> tool_end(const Camera& camera, const std::vector<EdgeFrame>& frames, const Estimate& estimate,
                                double factor = 1.0, std::string* why = nullptr, bool centre = true, bool fit = true,
                                const std::vector<double>& wider_radii = {},
                                double retry_angle_deg = kRetryAxisAngleDeg, bool narrower_when_weak = false);

// The tool's end from every frame at once. The median move above treats the
// outline's end as one point in {H}, so two things it cannot see turn into
// depth along the mean line of sight, where ~15-35 degree views fix the
// estimate least: the view-dependent reach of the end's outline beyond the
// tip (a bottle's mouth seen tilted reaches R |sin tilt| beyond its centre
// along the tool, a brush's rounded tuft about D (1 - cos tilt) beyond its
// apex), and a tilt of the axis toward the camera, which the frames' line
// directions hardly show. Here each frame gives, measured from `end`'s pixel,
// where its outline ends along the projected axis (as outline_extent) and,
// where it shows both sides, where their midline lies across it (as
// centre_across); the end's move in 3D and its size are fitted to all of
// them (robust Gauss-Newton; see solve_end in tool_end.cpp) for two models
// of the end, a flat face of radius R >= 0 and, where the tool's width is
// seen, a rounded cap of radius D >= 0 (a hemisphere whose apex is the
// tip), and the one fitting the frames better is kept: for the given axis
// and for it tilted by up to 30 degrees toward the mean line of sight. A
// tilt is kept only where it fits significantly better (a chi-square test
// at 1 %, and not at the search's bound); the frames are then measured again
// along the tilted axis and fitted once more (where that second round
// declines, the first round's answer stands). R or D is at most 0.6 of the
// tool's median width near its end, between its sides (where at least 5
// frames show both; else at most the tip radius, and only the flat model).
// A pointed end comes out with a size near 0, a flat or rounded one with
// about half the tool's width. Nullopt, with `why`, when fewer than a
// quarter of the frames (or 5) show the outline's end; when the axis lies
// along the line of sight or the end goes behind a camera; when the frames
// disagree (a mean robust cost per measurement over 10 px^2, about 7 px);
// and when the size lies between 0.1 and 0.4 of the tool's width: an end
// the kept model fits as neither a point nor as wide as the tool (not
// applied where the width is unseen), where the flat model's fit was as
// often worse as better over 53 simulated sequences
// (docs/results-perception.md, fifth session).
// `width_seen`, when given, receives the tool's median width near its end
// wherever at least 5 frames showed both sides, whether or not the fit is
// then taken (0 otherwise).
std::optional<EndFit> fit_end(const Camera& camera, const std::vector<EdgeFrame>& frames, const Eigen::Vector3d& end,
                              const Eigen::Vector3d& axis, double radius, std::string* why = nullptr,
                              double* width_seen = nullptr);

// How far beyond c, along unit `axis` in {H} [m], the tool's outline ends:
// in each frame where the axis is not foreshortened, the farthest edge along
// the projected axis within half a tip radius of it (up to 3 radii beyond c),
// among edges of at least half the strongest weight there, over |J_i a|; the
// median over the frames. The voter's radius can be far off (a sharp tip is
// detected at r_min, a thin one at a wider part), the outline's end is where
// it is. Nullopt when fewer than a quarter of the frames (or 5) show it;
// `used` receives their number.
std::optional<double> outline_extent(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                     const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double radius,
                                     int* used = nullptr);

// The move across unit `axis` that puts the disc centre c on the tool's axis
// line. The voter's disc leans toward the side of the tool with the stronger
// edges and the estimate of its centre slides along the line of sight, while
// a turned tool's two sides stay symmetric about its axis. In each frame where
// the axis is not foreshortened, the edges near c that run along the projected
// axis are split into two sides; the midline halfway between their outer
// weighted quartiles is the axis's image (its offset from c's projection m_i). The move
// d across the axis then satisfies n_i^T J_i d = m_i (n_i the image normal of
// the axis), solved robustly over the frames with a weak ridge. Nullopt, with
// `why`, when the sides lie more than 40 mm apart in the median of 5 frames
// or more (the fist's and the end's, not one tool's end: kMaxEndWidth), when
// fewer than a quarter of the frames (or fewer than 5) show both sides, or
// when the move exceeds 1.5 tip radii. `used`, when given, receives the
// number of frames that showed both sides; `width`, the median distance
// between the two sides there [m] (0 when fewer than 5 frames showed them).
std::optional<Eigen::Vector3d> centre_across(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                             const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double radius,
                                             int* used = nullptr, std::string* why = nullptr,
                                             double* width = nullptr);

}  // namespace tipflow::estimator
