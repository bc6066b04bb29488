#pragma once

// The end of a broad tool as a circle in the hand frame: a cup's or a
// bottle's rim. Beyond the paper (tipflow's robust mode).
//
// The multi-scale voter finds a broad end's scale, but the disc it centres
// there sits where the rim, the print and the sides vote together, which on a
// wide cup is on its body, and the rim's and the print's edges outvote the
// sides, so no axis comes out of the images either (tool_end declines). What a
// broad end does show in every frame is its rim: one rigid circle in {H}
// whose image is an ellipse that the edges trace, whichever way the tool is
// turned. The fit looks for the circle (centre, normal, radius near the
// voter's) whose images lie on the frames' strong edges, and of the circles
// found along the tool it keeps the one farthest from the hand: the rim, not
// a printed band. Its centre is the tip the paper's cup is measured at.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "tipflow/estimator/tool_end.hpp"
#include "tipflow/estimator/types.hpp"

namespace tipflow::estimator {

struct Rim {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // {H} [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // unit, away from the hand
  double radius = 0.0;                               // [m]
  double cost = 0.0;        // rim_cost: 0 on the edges, 1 off them
  double on_edges = 0.0;    // fraction of its image points within the truncation distance
  int frames = 0;           // frames it was fitted on
  // A rolled lip: a tube of this radius [m] about the circle (0: a sharp
  // edge). Its outlines lie the tube's radius out and in from the circle's
  // image, and the end is the lip's top, the tube's radius out along the
  // normal from the centre.
  double tube = 0.0;
  Eigen::Vector3d top() const { return centre + tube * normal; }
};

// [m] A rim wider than this is the fist's, not a held tool's: the simulated
// cups' rims are 40 mm in radius, and of 148 rims fitted on 410 sequences
// the 6 wider than 60 mm (70-99 mm) were none of them a cup's own.
inline constexpr double kFistRimRadius = 0.06;
inline bool fist_wide(const Rim& r) { return r.radius > kFistRimRadius; }

// The share of a rim's points on edges for it to count as clearly the
// end's (fit_rim itself needs 30 %): to replace a doubtful axis, to be
// taken from the wide search where the images show no axis, and to beat
// another look's rim. The cups' own rims lay at 38-62 %, the fist's and
// the other wrong circles at 30-39 % (twentieth session).
inline constexpr double kClearRimShare = 0.45;
// A clear rim: no wider than a tool's end, and on the edges at
// kClearRimShare of its points or more.
inline bool clear_rim(double radius, double on_edges) {
  return radius <= kFistRimRadius && on_edges >= kClearRimShare;
}
inline bool clear_rim(const Rim& r) { return clear_rim(r.radius, r.on_edges); }

// A rim is the widest circle at a broad tool's end: a clear rim over
// kWiderRim times another's radius that lies on the edges at no fewer of
// its points is the end's, whether the other is clear or not (a smaller
// circle there is an arc of the rim and the lip's inside, or the rim's near
// half and the print below it).
// On 163 simulated cups the circles it took over were 10-31 mm in radius
// where the rim is 40 mm; the wider ones it refused, on fewer points
// (46-51 % against 53-65 %), were 48-60 mm circles about right-sized rims
// (docs/results-perception.md, twenty-sixth session).
inline constexpr double kWiderRim = 1.2;
inline bool wider_clear_rim(double radius, double on_edges, double other_radius, double other_on_edges) {
  return clear_rim(radius, on_edges) && radius > kWiderRim * other_radius && on_edges >= other_on_edges;
}

// Fits the rim near an estimate of the voter's disc centre `c` (with its
// radius `radius` [m]): a circle whose centre lies within 1.5 radii of c,
// whose normal is within 45 degrees of the ray from the hand through c
// (RimNormal::wide: 59.5, below) and whose radius is 0.6-1.4 times
// `radius`, minimising rim_cost by Nelder-Mead (NLopt) from 27 starts
// (normals along the ray and tilted 20 degrees about it; wide: 51, also
// tilted 45 degrees), coarse to fine. The rim's edges need only cover
// part of it (a cup's far lip hides behind the near one from below); a
// printed band nearer the hand fits as well, so of the circles within 25 %
// of the best cost the farthest from the hand is kept. Then its lip: with
// the centre and normal kept, a grid over a tube radius (up to 8 % of the
// circle's) and the circle's radius (within 4 %) puts the rolled lip's two
// outlines on the edges; the tube stays 0 when no lip fits better than the
// thin circle. Nullopt, with the reason in `why`, when fewer than 10 frames
// have strong edges or no circle has 30 % of its image points on edges (a
// thin circle with 24-30 % is judged with its lip: a cup seen from below
// shows only its rim's near half).
//
// How far from the ray the normal is looked for. The ray stands for the
// tool's axis only where the tool points from {H}'s origin: held 8.8 cm
// beside it, as on the shared sample, a 12 cm cup's axis lies 45 degrees
// from the ray through its mouth. Wide is for where a strict acceptance
// follows (correct_end over a doubtful axis): with a rim taken at 30 % on
// edges, it found wrong circles as well as the cups' (twenty-first session).
enum class RimNormal {
  near_ray,  // each of two tangents across the ray at most 1 (45 degrees)
  wide,      // at most 1.7 (59.5 degrees; 67 diagonally)
};
std::optional<Rim> fit_rim(const Camera& camera, const std::vector<EdgeFrame>& frames, const Eigen::Vector3d& c,
                           double radius, std::string* why = nullptr, RimNormal normal = RimNormal::near_ray);

// What fit_rim minimises: over the frames and 32 points of the circle's
// image, the squared distance to the nearest strong edge that runs along the
// image there (within 30 degrees), truncated at 8 % of the radius in pixels
// (at least 2 px) and divided by that square, so 0 is on the edges and 1 off
// them; and the fraction of points on an edge. "Strong" is at least 0.3 of
// the 95th-percentile weight of the edges within 3 radii of the centre.
std::pair<double, double> rim_cost(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                   const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius);

// The voter's radius at c: the median over the frames of the first
// candidate's scale at c's depth [m]; 0 when no candidate has a scale. The
// estimate's own tip_radius comes from the candidates that explain it, which
// need not be the voter's best (a small one near the point can explain it).
double first_candidate_radius(const Camera& camera, const std::vector<Observation>& observations,
                              const Eigen::Vector3d& c);

// How correct_end goes from the voter's disc centre to the tool's end.
struct EndOptions {
  double factor = 1.0;             // the move along the axis, times the outline's extent
  bool centre = true;              // first onto the tool's axis line (centre_across)
  bool fit = true;                 // then refine the end from every frame at once (fit_end)
  bool rim = true;                 // with no axis along the tool, or a doubtful one, fit a broad end's rim
  std::vector<double> rim_radii;   // [m] the rim's fits start from; none: the estimate's tip_radius
  // [m] wider windows the axis is looked for through when the voter's
  // disc, and narrower ones, show none along the tool (tool_end)
  std::vector<double> axis_radii = {0.005, 0.01, 0.02};
};

// The move from an estimate of the voter's disc centre to the tool's end:
// tool_end's, and when that finds no axis along the tool and `rim` is set,
// to the centre of the end's rim (fit_rim, from each positive radius of
// `rim_radii`, keeping the best fit; from the estimate's tip_radius when there
// is none). `note` says which, with the figures. Nullopt, with the reasons in
// `why`, when neither applies. A rim wider than 60 mm is the fist's (the
// voter's disc took it in with a thin tool's end): tool_end is then asked
// again with its narrower windows' axis held to 45 degrees from the ray
// from the hand instead of 15, and its end replaces the rim when it finds
// one (a hand frame whose origin lies beside the tool; nineteenth session).
// And where tool_end's axis is doubtful (fewer than half the frames agree
// on it, or its sides near the end lie over 40 mm apart: kMaxEndWidth),
// the rim is fitted too (from the tip_radius and, where that circle is as
// wide as a fist, from 0.75 and 0.6 of it: the voter's disc took in the
// fist with a cup's end; where it is held at the top of fit_rim's range,
// 1.4 times its start, from 1.4 and 1.96 times the tip_radius: a disc on a
// cup's body half the rim's radius, twenty-third session), its normal
// looked for widely, and a rim no wider
// than a tool's with at least 45 % of its points on edges replaces the
// axis's end: the across-the-cup axis that passes the 45 degree test in a
// hand frame beside a cup, and a bottle's mouth (twentieth and twenty-first
// sessions). Where the images show no axis and the rim looked for near the
// ray has under 45 % of its points on edges (or is as wide as a fist, with
// no axis found again), the normal is looked for widely as well, and that
// rim taken when it has 45 % or more: held as the shared sample's renderer
// holds its brush, a cup's rim normal lies 46-49 degrees from the ray
// (twenty-second session).
struct EndCorrection {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  // the disc centre, {H} [m]
  Eigen::Vector3d to = Eigen::Vector3d::Zero();    // the tool's end, {H} [m]
  std::string note;
  std::optional<ToolEnd> end;  // when tool_end made it
  std::optional<Rim> rim;      // when the rim did
};
std::optional<EndCorrection> correct_end(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                         const Estimate& estimate, const EndOptions& options = {},
                                         std::string* why = nullptr);

}  // namespace tipflow::estimator
