// The tool-end correction (see tool_end.hpp): the axis of the tool from the
// images, and the move from the voter's disc centre to the tool's end.
#include "tipflow/estimator/tool_end.hpp"

#include "median.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

namespace tipflow::estimator {
namespace {

constexpr double kAxisTolerance = 0.2;  // |sin| of the angle to a frame's line (11.5 deg)
constexpr double kMinCoherence = 0.2;   // below: an end seen head-on, no direction in this frame
constexpr double kDepthWeight = 0.005;  // per frame, against at most kAxisTolerance^2 = 0.04 of data cost
constexpr int kAxisRetries = 3;         // halvings of the window's radius when the axis fails
constexpr double kCentreRidge = 0.05;   // of the frames' summed information, on the move across the axis
constexpr double kCentreHuber = 1.5;    // [px] residual beyond which a frame's midline counts linearly
constexpr double kMaxCentreShift = 1.5; // [tip radii] a larger move across the axis is not believed
constexpr double kSideQuantile = 0.75;   // a side is where 3/4 of its edge weight lies inside it
constexpr double kExtentWeight = 0.5;    // of the band's strongest edge: weaker ones are texture or clutter
constexpr double kExtentSearch = 3.0;    // [tip radii] beyond c, the farthest the outline's end is looked for
constexpr double kMaxExtent = 2.0;       // [tip radii] the move along the axis at most (times the factor)
constexpr double kMinForeshortening = 0.33;  // of the axis's full image length: below, a frame shows no sides
constexpr int kGaussNewtonSteps = 3;     // re-linearisations of fit_end's projections
constexpr double kEndRidge = 1e-4;       // of the frames' summed information, on fit_end's unknowns
constexpr double kMaxTilt = 30.0;        // [deg] fit_end's search for the axis's tilt toward the line of sight
constexpr double kTiltChiSquare = 6.63;  // chi-square(1) at 1 %: a tilt must explain the frames this much better
constexpr double kMinNoiseCost = 0.125;  // 0.5 sigma^2 for sigma = 0.5 px: fit_end's least noise per measurement
constexpr double kMaxFitMove = 2.0;      // [tip radii] fit_end's end from the median's, at most
// fit_end's mean Huber cost per measurement at most ([px^2]; a mean residual of about 7 px)
constexpr double kMaxFitCost = 10.0;
constexpr double kPointFace = 0.1;       // fit_end: a face under this of the tool's width is a point
constexpr double kFlatFace = 0.4;        // fit_end: a face over this of it is the flat end; between, neither
constexpr double kFaceOfWidth = 0.6;     // fit_end's face radius at most this of the tool's width near its end
constexpr std::size_t kMinWidthFrames = 5;  // frames showing both sides, for the tool's width to count

// One frame's line through the disc centre's projection.
struct AxisLine {
  Eigen::RowVector3d row;         // n^T J, normalised
  Eigen::Matrix<double, 2, 3> J;  // d pixel / d p_H at c
  Eigen::Vector2d body;           // weighted edge centroid minus c's pixel
  Eigen::Vector3d ray;            // unit viewing ray to c, in {H}
};

// Frame f seen at c: the 2x3 image Jacobian d pixel / d p_H, c's pixel, and
// `radius` at c's depth in pixels. Nullopt behind the camera.
struct View {
  Eigen::Matrix<double, 2, 3> J;
  Eigen::Vector2d px;
  Eigen::Vector3d p;  // c in the camera frame
  double r_px = 0;
};

std::optional<View> view_at(const Camera& camera, const EdgeFrame& f, const Eigen::Vector3d& c, double radius) {
  const double fx = camera.K(0, 0), fy = camera.K(1, 1);
  View v;
  v.p = f.T_cam_hand * c;
  const Eigen::Vector3d& p = v.p;
  if (p.z() < kMinViewDepth) return std::nullopt;
  Eigen::Matrix<double, 2, 3> P;
  P << fx / p.z(), 0, -fx * p.x() / (p.z() * p.z()), 0, fy / p.z(), -fy * p.y() / (p.z() * p.z());
  v.J = P * f.T_cam_hand.linear();
  v.px = Eigen::Vector2d(fx * p.x() / p.z() + camera.K(0, 2), fy * p.y() / p.z() + camera.K(1, 2));
  v.r_px = radius * fx / p.z();
  return v;
}

// The unit image direction of axis a at c, unless the axis is foreshortened
// to under kMinForeshortening of its length there: then the tool's sides are
// short, its end dominates, and the frame says little across or along it.
std::optional<Eigen::Vector2d> axis_direction(const View& v, const Eigen::Vector3d& a) {
  const Eigen::Vector2d d = v.J * a;
  if (d.norm() < kMinForeshortening * v.J.norm() / std::sqrt(2.0)) return std::nullopt;
  return d;
}

std::optional<AxisLine> line_of(const Camera& camera, const EdgeFrame& f, const Eigen::Vector3d& c, double radius) {
  const auto v = view_at(camera, f, c, radius);
  if (!v) return std::nullopt;
  const auto& J = v->J;
  const auto& px = v->px;
  const Eigen::Vector3d& p = v->p;
  const double window = std::max(8.0, 3.0 * v->r_px);
  double c2 = 0, s2 = 0, total = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& m : f.edges) {
    const Eigen::Vector2d d(m.x - px.x(), m.y - px.y());
    if (!(m.weight > 0) || d.norm() > window) continue;
    c2 += m.weight * std::cos(2.0 * m.theta);
    s2 += m.weight * std::sin(2.0 * m.theta);
    centroid += m.weight * d;
    total += m.weight;
  }
  if (total <= 0 || std::hypot(c2, s2) / total < kMinCoherence) return std::nullopt;
  const double phi = 0.5 * std::atan2(s2, c2);
  const Eigen::Vector2d normal(-std::sin(phi), std::cos(phi));
  AxisLine l;
  l.J = J;
  l.row = normal.transpose() * l.J;
  l.row /= std::max(l.row.norm(), 1e-12);
  l.body = centroid / total;
  l.ray = -(f.T_cam_hand.linear().transpose() * p).normalized();
  return l;
}

// Distance of direction a from a frame's line: |sin| of the image angle.
double angle_residual(const AxisLine& l, const Eigen::Vector3d& a) {
  return std::abs(l.row.dot(a)) / std::max((l.J * a).norm(), 1e-12) * (l.J.norm() / std::sqrt(2.0));
}

void say(std::string* why, const std::string& s) {
  if (why) *why = s;
}

struct AxisFit {
  Eigen::Vector3d axis;
  int inliers = 0;  // frames whose line agrees with it
};

std::optional<AxisFit> fit_axis(const Camera& camera, const std::vector<EdgeFrame>& frames, const Eigen::Vector3d& c,
                                double radius, std::string* why) {
  std::vector<AxisLine> lines;
  for (const auto& f : frames)
    if (auto l = line_of(camera, f, c, radius)) lines.push_back(*l);
  const auto n = static_cast<int>(lines.size());
  if (n < 5) {
    say(why, "only " + std::to_string(n) + " frames show a direction near the tip");
    return std::nullopt;
  }
  const auto residual = [&](int i, const Eigen::Vector3d& a) {
    return angle_residual(lines[static_cast<std::size_t>(i)], a);
  };
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& l : lines) m += l.ray;
  m.normalize();
  // Truncated quadratic (MSAC) over the frames, plus the weak prior on the
  // component along the mean line of sight.
  const auto cost = [&](const Eigen::Vector3d& a) {
    double f = kDepthWeight * n * std::pow(a.dot(m), 2);
    for (int k = 0; k < n; ++k) f += std::min(std::pow(residual(k, a), 2), kAxisTolerance * kAxisTolerance);
    return f;
  };
  std::mt19937 rng(20060515u);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double best = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 400; ++it) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const Eigen::Vector3d h =
        lines[static_cast<std::size_t>(i)].row.transpose().cross(lines[static_cast<std::size_t>(j)].row.transpose());
    if (h.norm() < 1e-6) continue;
    if (const double f = cost(h.normalized()); f < best) best = f, a = h.normalized();
  }
  if (!std::isfinite(best)) {
    say(why, "the frames' lines are all parallel");
    return std::nullopt;
  }
  // The linear least squares of n^T J a = 0 would favour the mean viewing ray
  // (J a ~ 0 makes every row small), so the refinement works on the angles
  // themselves: a pattern search on the sphere around the RANSAC direction.
  // Two angles and a few hundred cost evaluations: no library needed.
  Eigen::Vector3d e1 = a.unitOrthogonal(), e2 = a.cross(e1);
  for (double step = 0.2; step > 1e-4; step *= 0.5) {
    for (bool moved = true; moved;) {
      moved = false;
      for (const Eigen::Vector3d& d : std::array<Eigen::Vector3d, 4>{e1, -e1, e2, -e2}) {
        const Eigen::Vector3d t = (a + step * d).normalized();
        if (const double f = cost(t); f < best) {
          best = f, a = t, moved = true;
          e1 = a.unitOrthogonal(), e2 = a.cross(e1);
        }
      }
    }
  }
  int inliers = 0;
  double side = 0;
  for (int k = 0; k < n; ++k) {
    if (residual(k, a) >= kAxisTolerance) continue;
    ++inliers;
    const auto& l = lines[static_cast<std::size_t>(k)];
    side -= (l.J * a).normalized().dot(l.body.normalized());
  }
  if (inliers < std::max(5, n / 4)) {
    say(why, "only " + std::to_string(inliers) + " of " + std::to_string(n) + " frames agree on one direction");
    return std::nullopt;
  }
  // The tool points away from the hand: the sign comes from the hand frame's
  // origin unless the axis passes almost across it, then from the image side
  // (the window's edges lie on the tool's side of the disc centre).
  if (std::abs(a.dot(c.normalized())) > 0.2) {
    if (a.dot(c) < 0) a = -a;
  } else if (side < 0) {
    a = -a;
  }
  return AxisFit{a.normalized(), inliers};
}

// Weighted quantile q of (value, weight) pairs; the pairs are reordered.
double weighted_quantile(std::vector<std::pair<double, double>>& v, double q) {
  std::sort(v.begin(), v.end());
  double total = 0;
  for (const auto& x : v) total += x.second;
  double acc = 0;
  for (const auto& x : v)
    if ((acc += x.second) >= q * total) return x.first;
  return v.back().first;
}

// Frame f seen at p with the tool's axis a: the view, the axis's image
// direction there (unnormalised, |J a|) and its unit direction and normal.
// Nullopt behind the camera or where the axis is foreshortened.
struct AxisView {
  View v;
  Eigen::Vector2d ja, d, n;
};

std::optional<AxisView> axis_view(const Camera& camera, const EdgeFrame& f, const Eigen::Vector3d& p,
                                  const Eigen::Vector3d& a, double radius) {
  const auto v = view_at(camera, f, p, radius);
  if (!v) return std::nullopt;
  const auto ja = axis_direction(*v, a);
  if (!ja) return std::nullopt;
  AxisView x{*v, *ja, ja->normalized(), {}};
  x.n = Eigen::Vector2d(-x.d.y(), x.d.x());
  return x;
}

// How far beyond p's pixel, along the projected axis, this frame's outline
// ends [px]: the farthest edge within half a tip radius of the axis's image
// (from half a radius behind p to kExtentSearch radii beyond), among the
// edges of at least kExtentWeight of the strongest there. Nullopt without
// edges in that band.
std::optional<double> far_edge(const AxisView& x, const EdgeFrame& f) {
  const double r_px = x.v.r_px;
  double strongest = 0;
  std::vector<std::pair<double, double>> band;  // (along, weight)
  for (const auto& m : f.edges) {
    const Eigen::Vector2d e(m.x - x.v.px.x(), m.y - x.v.px.y());
    const double along = x.d.dot(e);
    if (!(m.weight > 0) || std::abs(x.n.dot(e)) > 0.5 * r_px || along < -0.5 * r_px || along > kExtentSearch * r_px)
      continue;
    band.emplace_back(along, m.weight);
    strongest = std::max(strongest, static_cast<double>(m.weight));
  }
  if (band.empty()) return std::nullopt;
  // Every band has an edge of at least half its strongest weight: itself.
  double far = -std::numeric_limits<double>::infinity();
  for (const auto& [along, w] : band)
    if (w >= kExtentWeight * strongest) far = std::max(far, along);
  return far;
}

// Where this frame puts the axis's image across itself, from p's pixel
// along the normal [px]: the midline of the tool's two sides near p. The
// sides are the edges within the window that run along the projected axis
// (within 15 degrees), behind p. Nullopt when the frame does not show two
// sides about a tool's width apart.
std::optional<double> midline(const AxisView& x, const EdgeFrame& f, double* width_px = nullptr) {
  const double r_px = x.v.r_px;
  const double window = std::max(8.0, 3.0 * r_px);
  const double phi = std::atan2(x.d.y(), x.d.x());
  std::vector<std::pair<double, double>> side, left, right;
  for (const auto& m : f.edges) {
    const Eigen::Vector2d e(m.x - x.v.px.x(), m.y - x.v.px.y());
    if (!(m.weight > 0) || e.norm() > window) continue;
    const double along = x.d.dot(e);
    if (along > r_px || along < -window) continue;
    if (std::abs(std::sin(m.theta - phi)) > 0.26) continue;
    side.emplace_back(x.n.dot(e), m.weight);
  }
  // Two sides, one each way of the midline: alternate between splitting
  // them at the midline and putting the midline halfway between their
  // outer weighted quartiles (quantiles, not means, so that a side with
  // stronger contrast does not pull the midline; outer ones, so that
  // texture running along the tool inside its outline counts less).
  if (side.empty()) return std::nullopt;
  double mid = 0, width = 0;
  for (int it = 0; it < 4; ++it) {
    left.clear();
    right.clear();
    double wl = 0, wr = 0;
    for (const auto& s : side) {
      if (s.first < mid) left.push_back(s), wl += s.second;
      else right.push_back(s), wr += s.second;
    }
    if (std::min(wl, wr) < 0.15 * (wl + wr)) return std::nullopt;
    const double l = weighted_quantile(left, 1.0 - kSideQuantile), r = weighted_quantile(right, kSideQuantile);
    mid = 0.5 * (l + r);
    width = r - l;
  }
  // Sides about a tool's width apart (the end's diameter, to twice it where
  // the tool widens behind its end).
  if (width < 0.8 * r_px || width > 5.0 * r_px) return std::nullopt;
  if (width_px) *width_px = width;
  return mid;
}

// The sides' distance apart that midline measured in frame x's pixels, in
// metres at the depth x looks at.
double width_m(const Camera& camera, const AxisView& x, double width_px) { return width_px * x.v.p.z() / camera.K(0, 0); }

// The tool's width near its end [m]: the median over the frames that showed
// both sides, where at least kMinWidthFrames did; 0 (unseen) otherwise.
double tool_width(std::vector<double>& widths) {
  return widths.size() >= kMinWidthFrames ? detail::upper_median(widths) : 0.0;
}

// One frame's measurement for fit_end: how far from the reference's pixel,
// along `dir`, the frame puts the outline's end (along the axis) or the
// sides' midline (across it).
struct EndObservation {
  const EdgeFrame* frame = nullptr;
  Eigen::Vector2d dir;
  View ref;           // the frame's view of the reference: the first linearisation of every solve
  double value = 0;   // [px]
  bool along = false;
};

// The two shapes fit_end knows for an end that is not a point.
enum class EndShape { flat, dome };

struct EndSolution {
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();  // from the reference, {H} [m]
  EndShape shape = EndShape::flat;
  double size = 0;                                  // [m] the face's radius R, or the dome's D
  double cost = std::numeric_limits<double>::infinity();
};

// The end's move from `ref` and its size S >= 0 for one axis a and shape
// (g_i = J_i^T d_i, x_i the projection in frame i, J_i its Jacobian):
//   along:  far_i = d_i . (x_i(ref + delta) - x_i(ref)) + S c_i
//   across: mid_i = n_i . (x_i(ref + delta) - x_i(ref))
// S c_i is the end's reach beyond `end` along the projected axis, where the
// outline ends. A flat face of radius R across a reaches R |(I - a a^T) g_i|
// pixels, about R |sin tilt| f / z beyond its centre. A rounded cap of
// radius D whose apex is the end has its centre D back along a, and its
// outline lies D f / z beyond that centre's image in every direction:
// D (|g_i| - g_i . a), about D (1 - cos tilt) f / z beyond the apex's. A
// pointed end has S = 0; a bottle's mouth is a face of about half its
// width, a brush's tuft a dome of about that. Gauss-Newton, re-linearised
// kGaussNewtonSteps times, each solved by Huber IRLS. S is kept within
// [0, size_max] by a one-way active set: once a solve puts it outside, it is
// held at that bound for the rest of the fit and the other unknowns are
// solved with it fixed. A weak ridge keeps directions that no frame measures
// (across the tool, when no frame shows both sides) where they were. Four
// unknowns and a few hundred rows: Eigen's LDLT, no optimiser library
// needed. An infinite cost: the end went behind a camera.
EndSolution solve_end(const Camera& camera, const std::vector<EndObservation>& obs, const Eigen::Vector3d& ref,
                      const Eigen::Vector3d& a, EndShape shape, double size_max, double radius) {
  using Row = Eigen::Matrix<double, 1, 4>;
  const Eigen::Matrix3d across_a = Eigen::Matrix3d::Identity() - a * a.transpose();
  std::vector<Row> rows(obs.size());
  std::vector<double> offset(obs.size());  // model = row . y + offset
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  bool size_free = size_max > 0;
  double size_fixed = 0;  // S's value while it is not free
  EndSolution s;
  s.shape = shape;
  for (int step = 0; step < kGaussNewtonSteps; ++step) {
    const Eigen::Vector3d at = ref + y.head<3>();
    double information = 0;
    for (std::size_t k = 0; k < obs.size(); ++k) {
      // The first step is linearised at the reference, which every axis
      // tried shares: its view was taken when the frame was measured.
      std::optional<View> moved;
      const View* v = &obs[k].ref;
      if (step > 0) {
        moved = view_at(camera, *obs[k].frame, at, radius);
        if (!moved) return EndSolution{};  // behind a camera: no solution
        v = &*moved;
      }
      const Eigen::Vector2d& dir = obs[k].dir;
      rows[k].head<3>() = dir.transpose() * v->J;
      if (!obs[k].along) {
        rows[k](3) = 0.0;
      } else if (shape == EndShape::flat) {
        rows[k](3) = (across_a * v->J.transpose() * dir).norm();
      } else {
        const Eigen::Vector3d g = v->J.transpose() * dir;
        rows[k](3) = g.norm() - g.dot(a);
      }
      offset[k] = dir.dot(v->px - obs[k].ref.px) - rows[k].head<3>().dot(y.head<3>());
      information += rows[k].head<3>().squaredNorm();
    }
    const double ridge = kEndRidge * information;
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix4d H = ridge * Eigen::Matrix4d::Identity();
      Eigen::Vector4d g = Eigen::Vector4d::Zero();
      double cost = 0;
      for (std::size_t k = 0; k < obs.size(); ++k) {
        const double target = obs[k].value - offset[k];
        const double e = rows[k].dot(y) - target, ae = std::abs(e);
        const double w = ae <= kCentreHuber ? 1.0 : kCentreHuber / ae;
        cost += ae <= kCentreHuber ? 0.5 * e * e : kCentreHuber * (ae - 0.5 * kCentreHuber);
        H += w * rows[k].transpose() * rows[k];
        g += w * rows[k].transpose() * target;
      }
      s.cost = cost;
      if (!size_free) {
        g -= H.col(3) * size_fixed;
        H.row(3).setZero();
        H.col(3).setZero();
        H(3, 3) = 1;
        g(3) = size_fixed;
      }
      y = H.ldlt().solve(g);
      if (size_free && (y(3) < 0 || y(3) > size_max)) {
        size_free = false;
        size_fixed = y(3) < 0 ? 0.0 : size_max;
        y(3) = size_fixed;
      }
    }
  }
  s.delta = y.head<3>();
  s.size = y(3);
  return s;
}

// One round of fit_end: the frames measured along and across axis `a`.
std::optional<EndFit> fit_end_round(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                    const Eigen::Vector3d& end, const Eigen::Vector3d& a, double radius,
                                    std::string* why, double* width_seen) {
  std::vector<EndObservation> obs;
  EndFit out;
  Eigen::Vector3d sight = Eigen::Vector3d::Zero();
  std::vector<double> widths;  // [m] between the sides, near the end
  for (const auto& f : frames) {
    const auto x = axis_view(camera, f, end, a, radius);
    if (!x) continue;
    sight += (f.T_cam_hand.linear().transpose() * x->v.p).normalized();
    if (const auto far = far_edge(*x, f)) obs.push_back({&f, x->d, x->v, *far, true}), ++out.along_frames;
    double width = 0;
    if (const auto mid = midline(*x, f, &width)) {
      obs.push_back({&f, x->n, x->v, *mid, false}), ++out.across_frames;
      widths.push_back(width_m(camera, *x, width));
    }
  }
  if (out.along_frames < std::max<int>(5, static_cast<int>(frames.size()) / 4)) {
    say(why, "only " + std::to_string(out.along_frames) + " frames show where the outline ends");
    return std::nullopt;
  }
  // The tilt turns the axis toward the mean line of sight, the direction its
  // image hardly shows.
  Eigen::Vector3d u = sight - sight.dot(a) * a;
  if (u.norm() < 1e-9) {
    say(why, "the axis lies along the line of sight");
    return std::nullopt;
  }
  u.normalize();
  // A face at most kFaceOfWidth of the tool's width near its end (at most
  // the tip radius where too few frames show both sides).
  double face_max = radius;
  out.width = tool_width(widths);
  if (out.width > 0) {
    face_max = kFaceOfWidth * out.width;
    if (width_seen) *width_seen = out.width;
  }
  // Two models of the end: a flat face (R free, D = 0) and, where the
  // tool's width is seen, a rounded cap (D free, R = 0); for each axis
  // tried, the one that fits the frames better is kept, unless its size
  // says it describes neither end (below) and the other's does not.
  const auto neither = [&](const EndSolution& x) {
    return out.width > 0 && x.size > kPointFace * out.width && x.size < kFlatFace * out.width;
  };
  const auto solve = [&](const Eigen::Vector3d& axis) {
    EndSolution flat = solve_end(camera, obs, end, axis, EndShape::flat, face_max, radius);
    if (out.width <= 0) return flat;
    EndSolution dome = solve_end(camera, obs, end, axis, EndShape::dome, face_max, radius);
    if (neither(flat) != neither(dome)) return neither(flat) ? dome : flat;
    return dome.cost < flat.cost ? dome : flat;
  };
  const EndSolution untilted = solve(a);
  if (!std::isfinite(untilted.cost)) {
    say(why, "the end moved behind a camera");
    return std::nullopt;
  }
  EndSolution best = untilted;
  Eigen::Vector3d best_axis = a;
  double best_tilt = 0;
  for (double deg = -kMaxTilt; deg <= kMaxTilt + 1e-9; deg += 1.0) {
    if (std::abs(deg) < 1e-9) continue;
    const double b = deg * M_PI / 180.0;
    const Eigen::Vector3d t = (std::cos(b) * a + std::sin(b) * u).normalized();
    if (const EndSolution s = solve(t); s.cost < best.cost) best = s, best_axis = t, best_tilt = deg;
  }
  // The tilt is one more unknown: kept only where it explains the frames
  // significantly better than the axis from tool_axis (a chi-square test
  // at 1 %, the noise level from the untilted fit's residuals, at least
  // kMinNoiseCost: edges are not located better than that).
  const double n = static_cast<double>(obs.size());
  const double noise = std::max(untilted.cost / n, kMinNoiseCost);  // per measurement: 0.5 sigma^2
  // A best tilt at the search's bound is no minimum found.
  if ((untilted.cost - best.cost) / noise < kTiltChiSquare || std::abs(best_tilt) >= kMaxTilt)
    best = untilted, best_axis = a, best_tilt = 0;
  // Frames that disagree this much say nothing reliable about the end.
  if (best.cost / n > kMaxFitCost) {
    say(why, "the frames disagree: " + std::to_string(best.cost / n).substr(0, 4) +
                 " of robust cost per measurement, over " + std::to_string(kMaxFitCost).substr(0, 4));
    return std::nullopt;
  }
  // Each model knows two ends: a point (S = 0) and a face or dome as wide
  // as the tool there (S about half its width). An end that fits either as
  // neither (a small flat tip on a narrowing tool, a cap flatter than a
  // hemisphere) has its trade of S against depth worth nothing: with the
  // flat model alone, over 53 sequences, 4 such fits were better and 4
  // worse, points and faces 26 better and 3 worse.
  if (neither(best)) {
    const bool flat = best.shape == EndShape::flat;
    say(why, std::string("the end is neither pointed nor ") + (flat ? "flat: a face of " : "rounded: a dome of ") +
                 std::to_string(best.size * 1000).substr(0, 4) + " mm on a tool " +
                 std::to_string(out.width * 1000).substr(0, 4) + " mm wide");
    return std::nullopt;
  }
  out.end = end + best.delta;
  out.axis = best_axis;
  (best.shape == EndShape::flat ? out.face_radius : out.dome_radius) = best.size;
  out.tilt_deg = best_tilt;
  return out;
}

}  // namespace

std::optional<EndFit> fit_end(const Camera& camera, const std::vector<EdgeFrame>& frames, const Eigen::Vector3d& end,
                              const Eigen::Vector3d& axis, double radius, std::string* why, double* width_seen) {
  const Eigen::Vector3d a = axis.normalized();
  if (width_seen) *width_seen = 0.0;
  auto fit = fit_end_round(camera, frames, end, a, radius, why, width_seen);
  // A tilted axis changes what each frame measures (the band along the
  // axis, the sides' direction): measure again along it, from the same end.
  if (fit && fit->tilt_deg != 0.0) {
    std::string again_why;
    const auto again = fit_end_round(camera, frames, end, fit->axis, radius, &again_why, nullptr);
    const auto angle = [&](const EndFit& f) { return std::acos(std::clamp(f.axis.dot(a), -1.0, 1.0)) * 180.0 / M_PI; };
    if (again && angle(*again) <= kMaxTilt) fit = again;
    fit->tilt_deg = angle(*fit);
  }
  return fit;
}

std::optional<Eigen::Vector3d> centre_across(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                             const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double radius,
                                             int* used, std::string* why, double* width) {
  const Eigen::Vector3d a = axis.normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = a.unitOrthogonal();
  B.col(1) = a.cross(B.col(0));
  std::vector<Eigen::RowVector2d> rows;
  std::vector<double> mids, widths;
  for (const auto& f : frames) {
    const auto x = axis_view(camera, f, c, a, radius);
    if (!x) continue;
    double w = 0;
    const auto mid = midline(*x, f, &w);
    if (!mid) continue;
    rows.push_back(x->n.transpose() * x->v.J * B);
    mids.push_back(*mid);
    widths.push_back(width_m(camera, *x, w));
  }
  const auto n = static_cast<int>(rows.size());
  if (used) *used = n;
  const double seen_width = tool_width(widths);
  if (width) *width = seen_width;
  // The voter's disc took in the fist as well as a thin tool's end: the two
  // "sides" are the fist's, and their midline is not the tool's.
  if (fist_wide(seen_width)) {
    say(why, "the sides near the end lie " + std::to_string(static_cast<int>(std::lround(seen_width * 1000))) +
                 " mm apart, wider than a tool's end (its end and the fist)");
    return std::nullopt;
  }
  if (n < std::max<int>(5, static_cast<int>(frames.size()) / 4)) {
    say(why, "only " + std::to_string(n) + " frames show both sides of the tool near its end");
    return std::nullopt;
  }
  // n_i^T J_i B y = mid_i, robustly (Huber, IRLS), with a weak ridge: across
  // the tool and the line of sight the frames fix y, along the mean line of
  // sight their ~15 degree spread hardly does, and there y stays near zero.
  double scale = 0;
  for (const auto& r : rows) scale += r.squaredNorm();
  const double ridge = kCentreRidge * scale;
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (int it = 0; it < 8; ++it) {
    Eigen::Matrix2d H = ridge * Eigen::Matrix2d::Identity();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (int k = 0; k < n; ++k) {
      const auto& r = rows[static_cast<std::size_t>(k)];
      const double e = r.dot(y) - mids[static_cast<std::size_t>(k)];
      const double w = std::abs(e) <= kCentreHuber ? 1.0 : kCentreHuber / std::abs(e);
      H += w * r.transpose() * r;
      g += w * r.transpose() * mids[static_cast<std::size_t>(k)];
    }
    y = H.ldlt().solve(g);
  }
  const Eigen::Vector3d delta = B * y;
  if (delta.norm() > kMaxCentreShift * radius) {
    say(why, "the sides' midline lies " + std::to_string(static_cast<int>(std::lround(delta.norm() * 1000))) +
                 " mm from the tip, more than " + std::to_string(kMaxCentreShift).substr(0, 3) + " tip radii");
    return std::nullopt;
  }
  return delta;
}

std::optional<Eigen::Vector3d> tool_axis(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                         const Eigen::Vector3d& c, double radius, std::string* why) {
  const auto fit = fit_axis(camera, frames, c, radius, why);
  if (!fit) return std::nullopt;
  return fit->axis;
}

std::optional<double> outline_extent(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                     const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double radius,
                                     int* used) {
  const Eigen::Vector3d a = axis.normalized();
  std::vector<double> shifts;
  for (const auto& f : frames) {
    const auto x = axis_view(camera, f, c, a, radius);
    if (!x) continue;
    if (const auto far = far_edge(*x, f)) shifts.push_back(std::max(0.0, *far) / x->ja.norm());
  }
  if (used) *used = static_cast<int>(shifts.size());
  if (shifts.size() < std::max<std::size_t>(5, frames.size() / 4)) return std::nullopt;
  return detail::upper_median(shifts);
}

std::optional<ToolEnd> tool_end(const Camera& camera, const std::vector<EdgeFrame>& frames, const Estimate& e,
                                double factor, std::string* why, bool centre, bool fit,
                                const std::vector<double>& wider_radii, double retry_angle_deg,
                                bool narrower_when_weak) {
  const Eigen::Vector3d c = e.tip_hand;
  if (!(e.tip_radius > 0)) {
    say(why, "the estimate has no tip radius (a detector without scale)");
    return std::nullopt;
  }
  if (c.norm() < 1e-6 || !(factor > 0)) {
    say(why, "nothing to move");
    return std::nullopt;
  }
  // The radius that sizes every window below: the voter's, or the one a
  // retry (narrower, or wider) found the axis at.
  double radius = e.tip_radius;
  const Eigen::Vector3d from_hand = c.normalized();
  auto axis_fit = fit_axis(camera, frames, c, radius, why);
  const auto within = [&](const AxisFit& f, double deg) {
    return f.axis.dot(from_hand) >= std::cos(deg * M_PI / 180.0);
  };
  const auto across_tool = [&] { return axis_fit && !within(*axis_fit, kMaxAxisAngleDeg); };
  // The first of `radii` whose window shows an axis that `accept` takes
  // replaces the disc's; true when one did.
  const auto retry_axis = [&](const std::vector<double>& radii, const auto& accept) {
    for (const double r : radii)
      if (auto f = fit_axis(camera, frames, c, r, nullptr); f && accept(*f)) {
        axis_fit = std::move(f), radius = r;
        return true;
      }
    return false;
  };
  std::vector<double> narrower;
  for (int k = 1; k <= kAxisRetries; ++k) narrower.push_back(std::ldexp(e.tip_radius, -k));
  if (!axis_fit || across_tool()) {
    // The voter's disc may have taken in more than the tool's end (a thin
    // tool's nib and the fist, as one disc several times the nib's size):
    // its window then holds the fist's edges, which run every way. Narrower
    // windows look at the end alone; an axis found so, on fewer edges, is
    // taken only when it points nearly away from the hand.
    // Then wider ones (a voter's radius at r_min sees only a broad end's rim).
    std::vector<double> wider;
    for (const double w : wider_radii)
      if (w > radius) wider.push_back(w);
    std::sort(wider.begin(), wider.end());
    std::vector<double> retries = narrower;
    retries.insert(retries.end(), wider.begin(), wider.end());
    retry_axis(retries, [&](const AxisFit& f) { return within(f, retry_angle_deg); });
  }
  int disc_axis_frames = -1;
  const int n_frames = static_cast<int>(frames.size());
  if (narrower_when_weak && axis_fit && !across_tool() && radius == e.tip_radius &&
      weak_axis(axis_fit->inliers, n_frames)) {
    const int disc_frames = axis_fit->inliers;
    if (retry_axis(narrower, [&](const AxisFit& f) {
          return !weak_axis(f.inliers, n_frames) && within(f, kMaxAxisAngleDeg);
        }))
      disc_axis_frames = disc_frames;
  }
  if (!axis_fit) return std::nullopt;
  if (across_tool()) {
    say(why, "the axis from the images points across the tool");
    return std::nullopt;
  }
  ToolEnd t;
  t.disc_axis_frames = disc_axis_frames;
  t.disc_centre = c;
  t.window_radius = radius;
  t.axis = axis_fit->axis;
  t.shift = factor * radius;
  t.frames = axis_fit->inliers;
  bool too_wide = false;
  if (centre) {
    std::string centre_why;
    double width = 0;
    const auto d = centre_across(camera, frames, c, t.axis, radius, &t.centred_frames, &centre_why, &width);
    // Sides as wide as the fist (centre_across declined, saying so) also
    // rule out the fit below, which would size the end face from them. The
    // move along the axis still finds the outline's end.
    too_wide = fist_wide(width);
    t.sides_width = width;
    if (d) t.across = *d;
    else t.centre_note = centre_why;
  }
  // The end is where the outline ends along the axis; the disc's radius is
  // the fallback when too few frames show it.
  if (const auto x = outline_extent(camera, frames, c + t.across, t.axis, radius, &t.extent_frames)) {
    t.shift = std::min(factor * *x, kMaxExtent * factor * radius);
  } else if (radius > e.tip_radius) {
    // A wider window's radius is no size of the end: no blind move by it.
    say(why, "the axis was seen through a window wider than the voter's disc, but too few frames show where the "
             "outline ends along it");
    return std::nullopt;
  } else {
    t.extent_frames = 0;
  }
  t.end = c + t.across + t.shift * t.axis;
  t.median_end = t.end;
  // The fit puts the end where the frames show it: with a factor other than
  // 1 (a deliberately shorter or longer move) it would undo that.
  if (fit && too_wide) {
    t.fit_note = "the sides near the end are wider than a tool's end";
  } else if (fit && factor != 1.0) {
    t.fit_note = "the move along the axis is scaled (factor " + std::to_string(factor).substr(0, 4) + ")";
  } else if (fit) {
    std::string fit_why;
    if (auto f = fit_end(camera, frames, t.end, t.axis, radius, &fit_why, &t.width_seen)) {
      // A refinement, not a new answer.
      if (const double moved = (f->end - t.median_end).norm(); moved <= kMaxFitMove * radius) {
        t.end = f->end;
        t.fit = std::move(f);
      } else {
        t.fit_note = "the fit moved the end " + std::to_string(static_cast<int>(std::lround(moved * 1000))) +
                     " mm, more than " + std::to_string(kMaxFitMove).substr(0, 3) + " tip radii";
      }
    } else {
      t.fit_note = fit_why;
    }
  }
  return t;
}

}  // namespace tipflow::estimator
