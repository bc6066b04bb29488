// The rim of a broad tool's end (see rim.hpp).
#include "tipflow/estimator/rim.hpp"

#include "tipflow/estimator/estimator.hpp"
#include "median.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <future>
#include <sstream>
#include <nlopt.hpp>

namespace tipflow::estimator {
namespace {

constexpr int kRimPoints = 32;        // image points per circle
constexpr int kMaxFrames = 80;        // frames the fit uses, spread over the sequence
constexpr double kStrongEdge = 0.3;   // of a frame's 95th-percentile edge weight: weaker ones are clutter
constexpr double kTruncation = 0.08;  // [radii in pixels] distance beyond which a point counts as off the edges
constexpr double kMinTruncation = 2.0;   // [px]
constexpr double kMinRadius = 0.6, kMaxRadius = 1.4;  // of the voter's radius
constexpr double kMinOnEdges = 0.3;   // a rim lies on the edges in at least this share of its points
constexpr double kLipJudged = 0.8;    // a thin circle with this share of kMinOnEdges is judged with its lip
constexpr double kDistalSlack = 1.25; // a circle farther out is kept when its cost is within this of the best
constexpr double kWindow = 3.0;       // [radii in pixels] around the disc centre, the edges that set "strong"
constexpr double kCoarse = 4.0;       // the first fits truncate this many times farther: a wider basin
constexpr double kMaxTurn = 0.5;      // |sin| of the angle between an edge and the circle's image there
constexpr double kSearch = 1.5;       // [radii] how far from the disc centre the rim's centre may lie
// [tangent] the rim's normal from the hand's ray at most, in each of two
// directions across it: 45 deg (RimNormal::near_ray), or 59.5 deg
// (RimNormal::wide; the ray is the tool's only where the tool points from
// {H}'s origin: held 8.8 cm beside it, as on the shared sample, a 12 cm
// cup's axis lies 45 deg from the ray through its mouth).
constexpr double kTilt = 1.0;
constexpr double kWideTilt = 1.7;
constexpr double kStartTilt = 0.36;     // [tangent] the coarse starts' tilts about the ray (20 deg)
constexpr double kWideStartTilt = 1.0;  // [tangent] and, for RimNormal::wide, a second ring of them (45 deg)
constexpr double kMaxTube = 0.08;     // [radii] a rolled lip's tube radius at most
constexpr int kTubeSteps = 16;        // the lip's grid: tube radii kMaxTube * i / kTubeSteps, i = 1..kTubeSteps,
constexpr int kLipRadiusSteps = 4;    // with circle radii (1 + kLipRadiusStep * j) times the thin circle's,
constexpr double kLipRadiusStep = 0.01;  // |j| <= kLipRadiusSteps
constexpr int kCoarseEvals = 250, kFineEvals = 600, kFineStarts = 8;
// Of the voter's radius: where the rim fitted from it beside a doubtful
// axis is the fist's, the rim is looked for from these too (the voter's
// disc takes in the fist with a cup's end, 58-81 mm on a cup of 40 mm held
// beside {H}'s origin, and fit_rim keeps within 0.6-1.4 of its start).
constexpr std::array<double, 2> kSmallerRimStarts = {0.75, 0.6};
// And where the circle from the voter's radius ends at the top of the range
// fit_rim allows it (within kRangeTop of kMaxRadius times its start: held
// back by the range, not by the edges), from these: the voter's disc on a
// cup's body can be half the rim's radius (a 20 mm disc on a 40 mm cup at
// 640x480, its circle held at 28 mm). Each start's range begins where the
// last one's ends.
constexpr std::array<double, 2> kLargerRimStarts = {kMaxRadius, kMaxRadius * kMaxRadius};
constexpr double kRangeTop = 0.97;
// [m] A clear rim this narrow is a thin tool's end, fitted from larger
// starts no more (wider_rim): markers' nibs and screwdrivers' blades fit
// circles of 3-9 mm, a bottle's mouth 10-14 mm, a cup's rim 40 mm.
constexpr double kMinWidenedRim = 0.010;

// Strong edges of one frame, bucketed at a few cell sizes for nearest-edge
// queries: a query within distance tau uses the smallest cell of at least
// tau, so that the fine stages of the fit look at few edges per point.
class EdgeGrid {
 public:
  // "Strong" is relative to the edges within `window` px of `near` (where
  // the tool's end is), so that clutter elsewhere does not set the bar.
  EdgeGrid(const EdgeFrame& f, const Eigen::Vector2d& near, double window, std::vector<double> cells) {
    std::vector<float> w;
    for (const auto& e : f.edges)
      if (e.weight > 0 && std::hypot(e.x - near.x(), e.y - near.y()) < window) w.push_back(e.weight);
    if (w.empty()) return;
    const auto q = w.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(w.size() - 1));
    std::nth_element(w.begin(), q, w.end());
    const double threshold = kStrongEdge * *q;
    std::sort(cells.begin(), cells.end());
    std::vector<Edge> strong;
    Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
    for (const auto& e : f.edges) {
      if (e.weight < threshold) continue;
      strong.push_back({Eigen::Vector2d(e.x, e.y), Eigen::Vector2d(std::cos(e.theta), std::sin(e.theta))});
      lo = lo.cwiseMin(strong.back().at);
      hi = hi.cwiseMax(strong.back().at);
    }
    count_ = strong.size();
    if (strong.empty()) return;
    // Each level: a dense grid over the edges' bounding box, its cells' edges
    // stored contiguously (offsets into one array).
    for (const double cell : cells) {
      Level l;
      l.cell = cell;
      l.origin = lo;
      l.nx = static_cast<int>((hi.x() - lo.x()) / cell) + 1;
      l.ny = static_cast<int>((hi.y() - lo.y()) / cell) + 1;
      std::vector<int> counts(static_cast<std::size_t>(l.nx) * l.ny + 1, 0);
      for (const auto& e : strong) ++counts[l.index(e.at) + 1];
      for (std::size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
      l.start = counts;
      l.edges.resize(strong.size());
      for (const auto& e : strong) l.edges[static_cast<std::size_t>(counts[l.index(e.at)]++)] = e;
      levels_.push_back(std::move(l));
    }
  }
  // Squared distance to the nearest strong edge that runs along unit
  // tangent t (within kMaxTurn); tau^2 or more when none is within tau.
  double d2(const Eigen::Vector2d& p, const Eigen::Vector2d& t, double tau) const {
    if (levels_.empty()) return tau * tau;
    const Level* l = &levels_.back();
    for (const auto& x : levels_)
      if (x.cell >= tau) {
        l = &x;
        break;
      }
    double best = std::max(tau, l->cell) * std::max(tau, l->cell);
    const int cx = static_cast<int>(std::floor((p.x() - l->origin.x()) / l->cell));
    const int cy = static_cast<int>(std::floor((p.y() - l->origin.y()) / l->cell));
    for (int y = std::max(0, cy - 1); y <= std::min(l->ny - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(l->nx - 1, cx + 1); ++x) {
        const std::size_t c = static_cast<std::size_t>(y) * l->nx + x;
        for (int i = l->start[c]; i < l->start[c + 1]; ++i) {
          const Edge& e = l->edges[static_cast<std::size_t>(i)];
          if (std::abs(e.dir.x() * t.y() - e.dir.y() * t.x()) < kMaxTurn) best = std::min(best, (e.at - p).squaredNorm());
        }
      }
    return best;
  }
  bool empty() const { return count_ == 0; }

 private:
  struct Edge {
    Eigen::Vector2d at, dir;  // position, unit direction along the edge
  };
  struct Level {
    double cell = 1;
    Eigen::Vector2d origin;
    int nx = 0, ny = 0;
    std::vector<int> start;  // cell c's edges are edges[start[c], start[c + 1])
    std::vector<Edge> edges;
    std::size_t index(const Eigen::Vector2d& p) const {
      const int x = std::clamp(static_cast<int>((p.x() - origin.x()) / cell), 0, nx - 1);
      const int y = std::clamp(static_cast<int>((p.y() - origin.y()) / cell), 0, ny - 1);
      return static_cast<std::size_t>(y) * nx + x;
    }
  };
  std::vector<Level> levels_;
  std::size_t count_ = 0;
};

struct FrameData {
  const EdgeFrame* f;
  EdgeGrid grid;
};

// A unit vector perpendicular to unit n. (Eigen's unitOrthogonal() picks
// another one: the same circles, sampled at other points, which moved the
// cups' estimates by up to 0.3 mm; this one is what was measured.)
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& n) {
  const Eigen::Vector3d t = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(t).normalized();
}

// Mean truncated, normalised squared distance, and the share of points on
// edges; the truncation is `trunc_radii` times the radius in pixels. With a
// tube (a rolled lip of that radius [m] about the circle), each point is
// looked for on the lip's two outlines instead, the circle's image moved out
// and in across itself by the tube's image radius: the edges of the band
// that the projected tube sweeps (its outer outline always, its inner one
// when the end is seen from its open side).
std::pair<double, double> cost_of(const Camera& camera, const std::vector<const FrameData*>& data, double trunc_radii,
                                  const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius,
                                  double tube = 0.0) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d u = any_perpendicular(n), w = n.cross(u);
  const double fx = camera.K(0, 0), fy = camera.K(1, 1), cx = camera.K(0, 2), cy = camera.K(1, 2);
  double sum = 0, on = 0;
  int count = 0;
  // The circle's points' angles, once.
  static const auto kAngles = [] {
    std::array<std::pair<double, double>, kRimPoints> a{};
    for (int k = 0; k < kRimPoints; ++k) a[k] = {std::cos(2.0 * M_PI * k / kRimPoints), std::sin(2.0 * M_PI * k / kRimPoints)};
    return a;
  }();
  for (const FrameData* d : data) {
    const Eigen::Vector3d pc = d->f->T_cam_hand * centre;
    if (pc.z() < kMinViewDepth) continue;
    const double tau = std::max(kMinTruncation, trunc_radii * radius * fx / pc.z());
    // In the camera frame: the circle's in-plane axes, scaled by its radius.
    const Eigen::Vector3d ru = radius * (d->f->T_cam_hand.linear() * u), rw = radius * (d->f->T_cam_hand.linear() * w);
    for (const auto& [co, si] : kAngles) {
      const Eigen::Vector3d p = pc + co * ru + si * rw;
      const Eigen::Vector3d dp = -si * ru + co * rw;  // the tangent, up to the radius
      if (p.z() < kMinViewDepth) continue;
      const Eigen::Vector2d px(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy);
      Eigen::Vector2d t(fx * (dp.x() - p.x() * dp.z() / p.z()) / p.z(), fy * (dp.y() - p.y() * dp.z() / p.z()) / p.z());
      if (t.norm() < 1e-9) continue;
      t.normalize();
      double e2 = 0;
      if (tube > 0) {  // the nearer of the two outlines, either way across the circle's image
        const Eigen::Vector2d step = (tube * fx / p.z()) * Eigen::Vector2d(-t.y(), t.x());
        e2 = std::min(d->grid.d2(px + step, t, tau), d->grid.d2(px - step, t, tau));
      } else {
        e2 = d->grid.d2(px, t, tau);
      }
      e2 = std::min(e2, tau * tau);
      sum += e2 / (tau * tau);
      on += e2 < tau * tau;
      ++count;
    }
  }
  if (count == 0) return {1.0, 0.0};
  return {sum / count, on / count};
}

// Pointers to every k-th of `data`, from the first.
std::vector<const FrameData*> every(const std::vector<FrameData>& data, std::size_t k) {
  std::vector<const FrameData*> out;
  for (std::size_t i = 0; i < data.size(); i += k) out.push_back(&data[i]);
  return out;
}

}  // namespace

std::pair<double, double> rim_cost(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                   const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius) {
  std::vector<FrameData> data;
  for (const auto& f : frames) {
    const Eigen::Vector3d pc = f.T_cam_hand * centre;
    if (pc.z() < kMinViewDepth) continue;
    const double r_px = radius * camera.K(0, 0) / pc.z();
    data.push_back({&f, EdgeGrid(f, predict(camera, f.T_cam_hand, centre), kWindow * r_px,
                                 {std::max(kMinTruncation, kTruncation * r_px)})});
  }
  return cost_of(camera, every(data, 1), kTruncation, centre, normal, radius);
}

std::optional<Rim> fit_rim(const Camera& camera, const std::vector<EdgeFrame>& frames, const Eigen::Vector3d& c,
                           double radius, std::string* why, RimNormal normal_range) {
  const bool wide = normal_range == RimNormal::wide;
  const double tilt = wide ? kWideTilt : kTilt;
  auto say = [&](const std::string& s) {
    if (why) *why = s;
  };
  if (!(radius > 0) || c.norm() < 1e-6) {
    say("no radius or no distance from the hand to start from");
    return std::nullopt;
  }
  std::vector<FrameData> data;
  const std::size_t stride = std::max<std::size_t>(1, frames.size() / kMaxFrames);
  for (std::size_t i = 0; i < frames.size(); i += stride) {
    const Eigen::Vector3d pc = frames[i].T_cam_hand * c;
    if (pc.z() < kMinViewDepth) continue;
    const double r_px = radius * camera.K(0, 0) / pc.z();
    // One level per truncation scale of the fit, with room for the circle
    // to grow and come nearer.
    std::vector<double> cells;
    for (const double scale : {1.0, 2.0, kCoarse})
      cells.push_back(std::max(kMinTruncation, 1.25 * scale * kTruncation * kMaxRadius * r_px));
    FrameData d{&frames[i], EdgeGrid(frames[i], predict(camera, frames[i].T_cam_hand, c), kWindow * r_px, cells)};
    if (!d.grid.empty()) data.push_back(std::move(d));
  }
  if (data.size() < 10) {
    say("only " + std::to_string(data.size()) + " frames have strong edges");
    return std::nullopt;
  }
  // The tool points away from the hand: the rim's normal starts along the
  // ray from the hand frame's origin through c, the circle somewhere along it.
  const Eigen::Vector3d n0 = c.normalized();
  const Eigen::Vector3d e1 = any_perpendicular(n0), e2 = n0.cross(e1);
  auto unpack = [&](const std::vector<double>& x, Eigen::Vector3d& centre, Eigen::Vector3d& normal, double& r) {
    centre = Eigen::Vector3d(x[0], x[1], x[2]);
    normal = (n0 + x[3] * e1 + x[4] * e2).normalized();
    r = radius * std::exp(x[5]);
  };
  const double box = kSearch * radius;
  const std::vector<double> lo = {c.x() - box, c.y() - box, c.z() - box, -tilt, -tilt, std::log(kMinRadius)};
  const std::vector<double> hi = {c.x() + box, c.y() + box, c.z() + box, tilt, tilt, std::log(kMaxRadius)};
  // Nelder-Mead (NLopt) on the truncated cost, from x, on `on` frames, at
  // truncation scales `scales` in turn; returns the cost at the end.
  auto descend = [&](std::vector<double>& x, const std::vector<const FrameData*>& on,
                     std::initializer_list<double> scales, int evals) {
    struct Ctx {
      const Camera* cam;
      const std::vector<const FrameData*>* data;
      decltype(unpack)* un;
      double trunc;
    } ctx{&camera, &on, &unpack, 0.0};
    nlopt::opt opt(nlopt::LN_NELDERMEAD, 6);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_xtol_rel(1e-4);
    opt.set_maxeval(evals);
    opt.set_min_objective(
        [](const std::vector<double>& v, std::vector<double>&, void* p) -> double {
          auto* k = static_cast<Ctx*>(p);
          Eigen::Vector3d centre, normal;
          double r;
          (*k->un)(v, centre, normal, r);
          return cost_of(*k->cam, *k->data, k->trunc, centre, normal, r).first;
        },
        &ctx);
    double f = 1.0;
    for (const double scale : scales) {
      ctx.trunc = scale * kTruncation;
      opt.set_initial_step(std::vector<double>{0.1 * scale * radius, 0.1 * scale * radius, 0.1 * scale * radius,
                                               0.05 * scale, 0.05 * scale, 0.03 * scale});
      try {
        opt.optimize(x, f);
      } catch (const std::exception&) {
        // roundoff or the evaluation limit: x holds the best point so far
      }
    }
    return f;
  };
  // Coarse: many starts (normals tilted about n0, centres along it) on a
  // third of the frames, truncated wide, where the cost is not flat.
  const auto all = every(data, 1), few = every(data, 3);
  std::vector<std::pair<double, std::vector<double>>> starts;
  std::vector<std::pair<double, double>> tilts = {{0, 0}};
  std::vector<double> rings = {kStartTilt};
  if (wide) rings.push_back(kWideStartTilt);
  for (const double a : rings) {
    const double h = a / std::sqrt(2.0);
    for (const auto& t : std::initializer_list<std::pair<double, double>>{
             {a, 0}, {-a, 0}, {0, a}, {0, -a}, {h, h}, {h, -h}, {-h, h}, {-h, -h}})
      tilts.push_back(t);
  }
  for (const auto& [tx, ty] : tilts)
    for (const double t : {0.0, 0.5, 1.0}) {
      const Eigen::Vector3d s0 = c + t * radius * n0;
      std::vector<double> x = {s0.x(), s0.y(), s0.z(), tx, ty, 0.0};
      for (int i = 0; i < 3; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
      const double f = descend(x, few, {kCoarse}, kCoarseEvals);
      starts.emplace_back(f, std::move(x));
    }
  std::sort(starts.begin(), starts.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
  // The lip. A rolled lip is a tube about the circle, and the thin circle
  // settles between its outer and inner outlines, at the tube's mid-height,
  // below the lip's top (on the simulated cups by 1.1-2.1 mm). With the
  // circle's centre and normal kept, a grid over the tube's radius and the
  // circle's finds the pair that puts the lip's outlines on the edges best;
  // the thin circle stays when no lip fits better, or when the best lip has
  // fewer points on edges than the acceptance asks (a sharp edge: tube 0).
  // Tried and dropped, on 21 simulated cups: a free fit of all seven
  // parameters (it traded the centre across the tool for the tube: 12 came
  // out worse), and a fit that also moved the centre along the normal (the
  // height is weakly seen: on 19 cups a mean error of 0.93 mm against this
  // grid's 0.63 mm, and 1.5 mm with no lip).
  const auto with_lip = [&](const Rim& thin) {
    Rim out = thin;
    for (int i = 1; i <= kTubeSteps; ++i)
      for (int j = -kLipRadiusSteps; j <= kLipRadiusSteps; ++j) {
        const double tube = kMaxTube * i / kTubeSteps * thin.radius, r = thin.radius * (1.0 + kLipRadiusStep * j);
        const auto [cost, on] = cost_of(camera, all, kTruncation, thin.centre, thin.normal, r, tube);
        if (cost < out.cost && on >= std::min(thin.on_edges, kMinOnEdges)) {
          out.tube = tube;
          out.radius = r;
          out.cost = cost;
          out.on_edges = on;
        }
      }
    return out;
  };
  // Fine: the best few on every frame, truncated ever tighter. A thin
  // circle a little short of the share on edges is judged with its lip: a
  // cup seen from below shows only its rim's near half, and a lip's two
  // outlines lie off the thin circle's image (a 640x480 cup: 29 % thin, 31 %
  // with its lip). The circles are ranked by their thin costs, as before the
  // lip (a lip only lowers a cost).
  struct Found {
    Rim thin;
    std::optional<Rim> lipped;  // when it was judged with its lip
  };
  std::vector<Found> found;
  double best_on = 0;
  for (std::size_t k = 0; k < std::min<std::size_t>(kFineStarts, starts.size()); ++k) {
    std::vector<double> x = starts[k].second;
    descend(x, all, {2.0, 1.0}, kFineEvals);
    Found f;
    Rim& r = f.thin;
    unpack(x, r.centre, r.normal, r.radius);
    std::tie(r.cost, r.on_edges) = cost_of(camera, all, kTruncation, r.centre, r.normal, r.radius);
    r.frames = static_cast<int>(data.size());
    if (r.on_edges < kMinOnEdges && r.on_edges >= kLipJudged * kMinOnEdges) f.lipped = with_lip(r);
    const double on = f.lipped ? f.lipped->on_edges : r.on_edges;
    best_on = std::max(best_on, on);
    if (on >= kMinOnEdges) found.push_back(std::move(f));
  }
  if (found.empty()) {
    say("no circle of about the tip's radius lies on the edges: at best " +
        std::to_string(static_cast<int>(std::lround(100 * best_on))) + " % of its points, under " +
        std::to_string(static_cast<int>(std::lround(100 * kMinOnEdges))) + " %");
    return std::nullopt;
  }
  const double best = std::min_element(found.begin(), found.end(), [](const Found& a, const Found& b) {
                        return a.thin.cost < b.thin.cost;
                      })->thin.cost;
  // Of the circles that fit about as well, the one farthest from the hand.
  const Found* pick = nullptr;
  for (const auto& f : found)
    if (f.thin.cost <= kDistalSlack * best && (!pick || f.thin.centre.dot(n0) > pick->thin.centre.dot(n0))) pick = &f;
  return pick->lipped ? *pick->lipped : with_lip(pick->thin);
}

double first_candidate_radius(const Camera& camera, const std::vector<Observation>& observations,
                              const Eigen::Vector3d& c) {
  std::vector<double> radii;
  const double focal = 0.5 * (camera.K(0, 0) + camera.K(1, 1));
  for (const auto& o : observations) {
    if (o.candidates.empty() || !(o.candidates.front().scale > 0)) continue;
    const double z = (o.T_cam_hand * c).z();
    if (z > kMinViewDepth) radii.push_back(o.candidates.front().scale * z / focal);
  }
  if (radii.empty()) return 0.0;
  return detail::upper_median(radii);
}

namespace {
// fit_rim about c from each of `radii`, one thread each (the fits are
// independent): each one's circle, or why there is none.
std::vector<std::pair<std::optional<Rim>, std::string>> fit_rims(const Camera& camera,
                                                                 const std::vector<EdgeFrame>& frames,
                                                                 const Eigen::Vector3d& c,
                                                                 const std::vector<double>& radii, RimNormal normal) {
  std::vector<std::future<std::pair<std::optional<Rim>, std::string>>> fits;
  for (const double radius : radii)
    fits.push_back(std::async(std::launch::async, [&, radius] {
      std::string why;
      auto fit = fit_rim(camera, frames, c, radius, &why, normal);
      return std::make_pair(std::move(fit), why);
    }));
  std::vector<std::pair<std::optional<Rim>, std::string>> out;
  for (auto& f : fits) out.push_back(f.get());
  return out;
}

// The note on a clear rim that a wider one replaced.
std::string smaller_circle(const Rim& r) {
  return "; the first circle, " + std::to_string(std::lround(r.radius * 1000)) + " mm at " +
         std::to_string(std::lround(100 * r.on_edges)) +
         " % of its points, is a smaller one than the widest clear rim from larger starts";
}

// A clear rim may be a smaller circle than the end's rim, which fit_rim's
// range (kMinRadius-kMaxRadius of its start) leaves no way out of when the
// voter's disc was a part of the end (a 24 mm disc on a 40 mm cup: a 29 mm
// circle 14 mm off the rim's centre). The rim is fitted from
// kLargerRimStarts of `start` too (one thread each), and the widest of
// those that is wider_clear_rim than `rim` is the end's. Asked only where
// the fit was not free: its circle grew past its start (the disc was
// smaller than the end, which may be wider still) or ended at the bottom
// of its range (held there by the range, not by the edges). On 211 rim
// fits of 163 simulated cups that was 49, the six that gained among them;
// the other fits ended 0.62-1.0 of their starts, and the two larger fits
// would cost every cup's detect 40-60 % more time. Nor about a circle
// under kMinWidenedRim, a thin end's (a marker's nib: the wider circle
// found about a 3 mm one was a 16 mm circle tilted 50 deg from the marker,
// 19 mm off where the nib's had been 7). Tipflow's robust mode, beyond the
// paper (docs/results-perception.md, twenty-sixth session).
std::optional<Rim> wider_rim(const Camera& camera, const std::vector<EdgeFrame>& frames, const Eigen::Vector3d& c,
                             double start, RimNormal normal, const Rim& rim) {
  const bool grew = rim.radius > start, at_bottom = rim.radius <= kMinRadius * start / kRangeTop;
  if (rim.radius < kMinWidenedRim || !(grew || at_bottom)) return std::nullopt;
  // A circle over kWiderRim times this one would be wider than any clear rim.
  if (kWiderRim * rim.radius >= kFistRimRadius) return std::nullopt;
  std::vector<double> radii;
  for (const double f : kLargerRimStarts) radii.push_back(f * start);
  std::optional<Rim> widest;
  for (auto& [fit, why] : fit_rims(camera, frames, c, radii, normal))
    if (fit && wider_clear_rim(fit->radius, fit->on_edges, rim.radius, rim.on_edges) &&
        (!widest || fit->radius > widest->radius))
      widest = std::move(fit);
  return widest;
}

// The rim looked for widely about the ray from the hand, where the axis
// that ray stands for is in doubt and the acceptance is strict (beside a
// doubtful axis; or where the images show no axis and the rim near the ray
// falls short): fitted from the voter's radius, and where that one is as
// wide as a fist, from kSmallerRimStarts of it, or where it is held at the
// top of fit_rim's range, from kLargerRimStarts (one thread each), the best
// of those that are clear rims (clear_rim). A clear rim from the voter's
// radius gives way to a wider one (wider_rim), and `how` then says so.
std::optional<Rim> wide_rim(const Camera& camera, const std::vector<EdgeFrame>& frames, const Estimate& estimate,
                            std::string& how) {
  auto rim = fit_rim(camera, frames, estimate.tip_hand, estimate.tip_radius, nullptr, RimNormal::wide);
  if (rim && clear_rim(*rim)) {
    if (auto wider = wider_rim(camera, frames, estimate.tip_hand, estimate.tip_radius, RimNormal::wide, *rim)) {
      how = smaller_circle(*rim);
      return wider;
    }
    return rim;
  }
  // Smaller starts only where the circle from the voter's radius is the
  // fist's: the sign that the disc took the fist in. Elsewhere they found a
  // 9 mm circle on a marker, its normal 68 deg from the ray. Larger ones
  // only where that circle was held at the top of its range.
  if (!rim) return std::nullopt;
  const bool fist = fist_wide(*rim);
  if (!fist && rim->radius < kRangeTop * kMaxRadius * estimate.tip_radius) return std::nullopt;
  std::vector<double> radii;
  for (const double f : fist ? kSmallerRimStarts : kLargerRimStarts) radii.push_back(f * estimate.tip_radius);
  std::optional<Rim> best;
  for (auto& [r, why] : fit_rims(camera, frames, estimate.tip_hand, radii, RimNormal::wide))
    if (r && clear_rim(*r) && (!best || r->cost < best->cost)) best = std::move(r);
  return best;
}

// v as an Eigen stream writes it (the notes' format).
std::string vector_text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << v.transpose();
  return s.str();
}
}  // namespace

std::optional<EndCorrection> correct_end(const Camera& camera, const std::vector<EdgeFrame>& frames,
                                         const Estimate& estimate, const EndOptions& options, std::string* why) {
  const double factor = options.factor;
  std::string end_why;
  // The move to rim r's top, its note led by `why` (what sent it there).
  const auto to_rim = [&](Rim&& r, const std::string& why_rim) {
    EndCorrection c;
    c.from = estimate.tip_hand;
    c.to = r.top();
    std::ostringstream note;
    note << why_rim << "; the end's rim instead: a circle of radius " << r.radius * 1000 << " mm about ["
         << r.normal.transpose() << "] lies on the edges at " << static_cast<int>(std::lround(100 * r.on_edges))
         << " % of its points over " << r.frames << " frames, its lip a tube of radius " << r.tube * 1000
         << " mm; disc centre [" << c.from.transpose() << "] m -> its centre [" << r.centre.transpose()
         << "] m -> the lip's top [" << c.to.transpose() << "] m";
    c.note = note.str();
    c.rim = std::move(r);
    return c;
  };
  const auto along = [&](ToolEnd&& found) {
    EndCorrection c;
    c.from = found.disc_centre;
    c.to = found.end;
    std::ostringstream note;
    note << "disc centre [" << c.from.transpose() << "] m + [" << found.across.transpose() << "] m across the tool ("
         << found.centred_frames << " frames show both sides) + " << found.shift << " m along its axis ["
         << found.axis.transpose() << "] (" << found.frames << " frames agree; "
         << (found.extent_frames > 0 ? std::to_string(found.extent_frames) + " show where the outline ends"
                                    : std::string("the radius, no outline's end seen"))
         << ")";
    if (found.fit) {
      const bool rounded = found.fit->dome_radius > 0;
      note << " -> [" << found.median_end.transpose() << "] m; fitted to every frame ("
           << found.fit->along_frames << " show the outline's end, " << found.fit->across_frames
           << " both sides"
           << (found.fit->width > 0 ? "; the tool " + std::to_string(static_cast<int>(std::lround(found.fit->width * 1000))) + " mm wide there" : std::string())
           << "): "
           << (rounded ? "a rounded end of radius " : "an end face of radius ")
           << (rounded ? found.fit->dome_radius : found.fit->face_radius) * 1000 << " mm, the axis tilted "
           << found.fit->tilt_deg << " deg toward the line of sight";
    }
    note << " -> [" << c.to.transpose() << "] m";
    if (found.window_radius != estimate.tip_radius)
      note << "; the axis seen through a window of " << std::lround(found.window_radius * 1000)
           << " mm radius: the voter's disc of " << std::lround(estimate.tip_radius * 1000) << " mm showed "
           << (found.disc_axis_frames >= 0 ? "one that only " + std::to_string(found.disc_axis_frames) + " of " +
                                                 std::to_string(frames.size()) + " frames agree on"
                                           : std::string("none along the tool"));
    if (options.centre && !found.centre_note.empty()) note << "; no move across the tool: " << found.centre_note;
    if (options.fit && !found.fit && !found.fit_note.empty()) note << "; no fit to every frame: " << found.fit_note;
    c.note = note.str();
    c.end = std::move(found);
    return c;
  };
  auto found = tool_end(camera, frames, estimate, factor, &end_why, options.centre, options.fit,
                        options.axis_radii);
  // An axis that fewer than half the frames agree on, or whose two sides
  // near the end lie as far apart as the fist and a tool's end, may run
  // across a broad end (a cup's rim seen from the side; a bottle's mouth):
  // where the rim fit finds a circle no wider than a tool's with well over
  // the share of its points on edges that it needs (kClearRimShare), the rim
  // is the end; fitted from the voter's radius and, where that circle is
  // the fist's, from smaller starts (wide_rim). Tipflow's robust
  // mode, beyond the paper; measured in docs/results-perception.md,
  // twentieth and twenty-first sessions.
  if (found && options.rim && doubtful_axis(*found, static_cast<int>(frames.size()))) {
    std::string how;
    if (auto rim = wide_rim(camera, frames, estimate, how))
      return to_rim(std::move(*rim), "the axis from the images [" + vector_text(found->axis) + "] is doubtful (" +
                                         std::to_string(found->frames) + " of " + std::to_string(frames.size()) +
                                         " frames agree; the sides near the end " +
                                         std::to_string(std::lround(found->sides_width * 1000)) + " mm apart)" +
                                         how);
  }
  // No rim, and an axis that fewer than half the frames agree on: the
  // voter's disc may have taken in the fist with a thin tool's end, as
  // below, but the fist's edges gave it a direction near enough the ray to
  // pass. Narrower windows are asked for an axis that most frames agree on
  // (held to the 45 deg bound every axis is), taken when it is no doubtful
  // axis either: with {H}'s origin 9 cm beside a marker, its own axis lay
  // 41 deg from the ray, where the disc's (11 of 59 frames agreeing; its
  // sides 129 mm apart) lay 20 deg from it. From a start beside the tool,
  // on the hand, a narrower window saw edges along the tool with sides
  // 55-64 mm apart, the fist's: that end is left doubtful.
  // Tipflow's robust mode, beyond the paper (docs/results-perception.md,
  // twenty-fourth session).
  if (found && weak_axis(found->frames, static_cast<int>(frames.size())) &&
      found->window_radius == estimate.tip_radius) {
    if (auto narrow = tool_end(camera, frames, estimate, factor, nullptr, options.centre, options.fit,
                               options.axis_radii, kRetryAxisAngleDeg, true);
        narrow && narrow->disc_axis_frames >= 0 && !doubtful_axis(*narrow, static_cast<int>(frames.size())))
      found = std::move(narrow);
  }
  if (found) return along(std::move(*found));
  // Without an axis along the tool, a broad end may still show its rim;
  // unless tool_end declined for want of something to move (its own first
  // checks: a radius, a distance from the hand, a factor).
  const bool movable = estimate.tip_radius > 0 && estimate.tip_hand.norm() > 1e-6 && factor > 0;
  if (!options.rim || !movable) {
    if (why) *why = end_why;
    return std::nullopt;
  }
  // Each radius to start from; the circle that fits best.
  std::vector<double> radii;
  for (const double r : options.rim_radii)
    if (r > 0) radii.push_back(r);
  if (radii.empty()) radii.push_back(estimate.tip_radius);
  auto fits = fit_rims(camera, frames, estimate.tip_hand, radii, RimNormal::near_ray);
  std::string rim_why;
  std::optional<Rim> r;
  double r_start = 0;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    auto& [fit, w] = fits[i];
    const double radius = radii[i];
    if (fit && (!r || fit->cost < r->cost)) {
      r_start = radius;
      r = std::move(fit);
    }
    if (!fit) rim_why += (rim_why.empty() ? "" : "; ") + w + (radii.size() > 1 ? " (from " + std::to_string(static_cast<int>(std::lround(radius * 1000))) + " mm)" : std::string());
  }
  // A rim as wide as a fist is the fist's: the voter's disc took it in
  // with a thin tool's end, and no narrower window's axis lay within 15 deg
  // of the ray from the hand. That ray is the tool's only where the tool
  // points from {H}'s origin; with a hand frame whose origin lies 4-10 cm
  // beside a 13.5 cm marker, the marker's axis lies 17-42 deg from it, and
  // the rim fit then takes an 80-86 mm circle about the fist. The narrower
  // windows are asked once more (a disc that wide has no wider ones), their
  // axis held only to the 45 deg bound that every axis is. Tipflow's robust
  // mode, beyond the paper (docs/results-perception.md, nineteenth session).
  if (r && fist_wide(*r)) {
    std::string loose_why;
    if (auto end = tool_end(camera, frames, estimate, factor, &loose_why, options.centre, options.fit,
                            options.axis_radii, kMaxAxisAngleDeg)) {
      auto c = along(std::move(*end));
      c.note = end_why + "; the rim found, a circle of radius " +
               std::to_string(static_cast<int>(std::lround(r->radius * 1000))) +
               " mm, is as wide as a fist: the narrower windows' axis taken up to " +
               std::to_string(static_cast<int>(kMaxAxisAngleDeg)) + " deg from the ray from the hand: " +
               c.note;
      return c;
    }
  }
  // The ray from {H}'s origin through the disc centre is the cup's axis
  // only where the tool points from that origin: held as the shared
  // sample's renderer holds its brush, 10 cm beside it, the cups' rim
  // normals lay 46-49 deg from the ray, out of the near-ray search, whose
  // best circles (31-37 % on edges) were tilted 30 deg and 50-78 mm off.
  // Where the near-ray rim is no clear rim (clear_rim), the normal is
  // looked for widely too, and that rim taken only when it reaches it: the
  // wide search accepted at fit_rim's own 30 % found wrong circles
  // (twenty-first session). Tipflow's robust mode, beyond the paper
  // (docs/results-perception.md, twenty-second session).
  std::string how;
  if (!r || !clear_rim(*r))
    if (auto wide = wide_rim(camera, frames, estimate, how)) {
      std::string near_ray = "no rim near the ray";
      if (r && fist_wide(*r))
        near_ray = "the rim near the ray, " + std::to_string(std::lround(r->radius * 1000)) +
                   " mm in radius, is as wide as a fist";
      else if (r)
        near_ray = "the rim near the ray lies on the edges at only " +
                   std::to_string(static_cast<int>(std::floor(100 * r->on_edges))) + " % of its points";
      return to_rim(std::move(*wide), end_why + "; " + near_ray + ", its normal looked for widely" + how);
    }
  if (!r) {
    if (why) *why = end_why + "; no rim either: " + rim_why;
    return std::nullopt;
  }
  // The rim near the ray may be a smaller circle than the end's rim
  // (wider_rim), from the start that found it. Asked here, after the
  // branches above, of a clear rim (which none of them takes: it is no
  // fist's, and the wide search is not made about it) and of an unclear
  // one that the wide search found no clear rim for: a 24 mm circle at 44 %
  // of its points, 20 mm off, where the cup's rim from larger starts lay on
  // the edges at more (twenty-sixth session: of the 101 sequences that
  // ended on such an unclear rim, 5 changed, 3 of them by 3-18 mm closer,
  // none worse).
  if (auto wider = wider_rim(camera, frames, estimate.tip_hand, r_start, RimNormal::near_ray, *r))
    return to_rim(std::move(*wider), end_why + smaller_circle(*r));
  return to_rim(std::move(*r), end_why);
}

}  // namespace tipflow::estimator
