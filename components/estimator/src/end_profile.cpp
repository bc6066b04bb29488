#include "tipflow/estimator/end_profile.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "tipflow/estimator/estimator.hpp"
#include "median.hpp"

namespace tipflow::estimator {

namespace {

constexpr double kStep = 0.25;          // [px] between profile samples
constexpr double kAxisProbe = 0.005;    // [m] of axis projected to find its image direction
constexpr double kMinAxisPx = 1.0;      // [px] that probe's least image length (else foreshortened)
constexpr int kFaceSamples = 72;        // points of the face's rim for its reach
constexpr double kBand = 1.0;           // [px] each profile averages this far to either side
constexpr double kMinBack = 2.0;        // [px] the sides are read at least this far behind the end
constexpr double kMinSideSearch = 4.0;  // [px] and searched at least this far to either side
constexpr double kMinSides = 0.5, kMaxSides = 1.6;  // sides' distance over the model's width, kept
constexpr double kThinBack = 4.0;       // [px] a thin tool's sides are read this far behind the model's end
constexpr double kMinThinPx = 1.0;      // [px] and must lie at least this far apart

// A blurred float crop of the image and bilinear reads from it in image pixels.
class Crop {
 public:
  Crop(const cv::Mat& image, const cv::Rect& r, double sigma) : origin_(r.x, r.y) {
    cv::Mat grey;
    if (image.channels() == 3) cv::cvtColor(image(r), grey, cv::COLOR_BGR2GRAY);
    else grey = image(r);
    grey.convertTo(f_, CV_32F);
    if (sigma > 0) cv::GaussianBlur(f_, f_, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  }
  double at(const Eigen::Vector2d& p) const {
    const double x = p.x() - origin_.x(), y = p.y() - origin_.y();
    const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, f_.cols - 2);
    const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, f_.rows - 2);
    const double ax = std::clamp(x - x0, 0.0, 1.0), ay = std::clamp(y - y0, 0.0, 1.0);
    const float* r0 = f_.ptr<float>(y0);
    const float* r1 = f_.ptr<float>(y0 + 1);
    return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
  }

 private:
  Eigen::Vector2d origin_;
  cv::Mat f_;
};

// The grey-level steps along `dir` through `from`: one every kStep for s in
// [lo, hi], each the difference of two reads a pixel apart (at s + 0.5 and
// s - 0.5), each read averaged over +-kBand along `band`.
std::vector<double> steps_along(const Crop& c, const Eigen::Vector2d& from, const Eigen::Vector2d& dir,
                                const Eigen::Vector2d& band, double lo, double hi) {
  auto mean_at = [&](double s) {
    double sum = 0;
    int k = 0;
    for (double b = -kBand; b <= kBand + 1e-9; b += 0.5, ++k) sum += c.at(from + s * dir + b * band);
    return sum / k;
  };
  std::vector<double> g;
  for (double s = lo; s <= hi + 1e-9; s += kStep) g.push_back(mean_at(s + 0.5) - mean_at(s - 0.5));
  return g;
}

// Where the largest of `v` (sampled every kStep from lo) lies, to a
// fraction of kStep by a parabola through its peak. Nullopt when it is
// under `least` or at either end (the peak lies beyond the samples).
std::optional<double> peak_at(const std::vector<double>& v, double lo, double least) {
  if (v.size() < 3) return std::nullopt;
  const auto i = static_cast<std::size_t>(std::max_element(v.begin(), v.end()) - v.begin());
  if (v[i] < least || i == 0 || i + 1 == v.size()) return std::nullopt;
  const double curvature = v[i - 1] - 2 * v[i] + v[i + 1];
  const double offset = curvature < 0 ? 0.5 * (v[i - 1] - v[i + 1]) / curvature : 0.0;
  return lo + (static_cast<double>(i) + offset) * kStep;
}

// The strongest step either way along `dir` for s in [lo, hi].
std::optional<double> strongest_step(const Crop& c, const Eigen::Vector2d& from, const Eigen::Vector2d& dir,
                                     const Eigen::Vector2d& band, double lo, double hi, double min_step) {
  std::vector<double> g = steps_along(c, from, dir, band, lo, hi);
  for (double& x : g) x = std::abs(x);
  return peak_at(g, lo, min_step);
}

// A thin tool's two sides across `dir` through `from` (s in [-reach, reach]):
// the strongest rising and the strongest falling step, a tool darker or
// lighter than what lies behind it, at least min_px apart. Returns their
// midline and distance.
std::optional<std::pair<double, double>> opposite_steps(const Crop& c, const Eigen::Vector2d& from,
                                                        const Eigen::Vector2d& dir, const Eigen::Vector2d& band,
                                                        double reach, double min_step, double min_px) {
  std::vector<double> g = steps_along(c, from, dir, band, -reach, reach);
  const auto rise = peak_at(g, -reach, min_step);
  for (double& x : g) x = -x;
  const auto fall = peak_at(g, -reach, min_step);
  if (!rise || !fall || std::abs(*rise - *fall) < min_px) return std::nullopt;
  return std::make_pair(0.5 * (*rise + *fall), std::abs(*rise - *fall));
}

}  // namespace

std::optional<FrameProfile> profile_end(const cv::Mat& image, const Camera& camera,
                                        const Eigen::Isometry3d& T_cam_hand, const EndModel& model,
                                        const EndProfileOptions& options) {
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_8UC3)) return std::nullopt;
  const Eigen::Vector3d a = model.axis.normalized();
  Eigen::Vector2d p, q;
  try {
    p = predict(camera, T_cam_hand, model.end);
    q = predict(camera, T_cam_hand, model.end + kAxisProbe * a);
  } catch (const EstimatorError&) {
    return std::nullopt;  // behind the camera
  }
  if ((q - p).norm() < kMinAxisPx) return std::nullopt;
  FrameProfile out;
  out.d = (q - p).normalized();
  out.n = Eigen::Vector2d(-out.d.y(), out.d.x());
  // A flat face's outline ends at its farthest rim point along d.
  double reach = 0;
  if (model.face_radius > 0) {
    const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);
    for (int k = 0; k < kFaceSamples; ++k) {
      const double phi = 2.0 * M_PI * k / kFaceSamples;
      try {
        const Eigen::Vector3d rim = model.end + model.face_radius * (std::cos(phi) * u + std::sin(phi) * v);
        reach = std::max(reach, out.d.dot(predict(camera, T_cam_hand, rim) - p));
      } catch (const EstimatorError&) {
        return std::nullopt;
      }
    }
  }
  // A rounded end's outline is its cap's: the sphere of radius D whose
  // centre lies D back from the apex shows a disc of about f D / z about
  // that centre's image (as fit_end's model, added to the face's reach).
  if (model.dome_radius > 0) {
    const Eigen::Vector3d centre = model.end - model.dome_radius * a;
    const double zc = (T_cam_hand * centre).z();
    if (zc <= model.dome_radius) return std::nullopt;
    try {
      reach += out.d.dot(predict(camera, T_cam_hand, centre) - p) + camera.K(0, 0) * model.dome_radius / zc;
    } catch (const EstimatorError&) {
      return std::nullopt;
    }
  }
  const double scale = std::max(1.0, camera.width / 640.0);
  const double search = options.along_px * scale;
  const double z = (T_cam_hand * model.end).z();
  const double width_px = model.width > 0 ? model.width * camera.K(0, 0) / z : 0.0;
  const bool thin = width_px <= 0;
  const double back = thin ? kThinBack : std::max(kMinBack, 0.5 * width_px);
  const double side_search = thin ? options.thin_side_px * scale : std::max(kMinSideSearch, width_px);
  // Everything read lies within this of the end's pixel (plus the blur's reach).
  const double extent = reach + search + back + side_search + kBand + 1.0 + 3.0 * options.blur_sigma;
  const cv::Rect roi(static_cast<int>(std::floor(p.x() - extent)), static_cast<int>(std::floor(p.y() - extent)),
                     static_cast<int>(std::ceil(2 * extent)) + 2, static_cast<int>(std::ceil(2 * extent)) + 2);
  if ((roi & cv::Rect(0, 0, image.cols, image.rows)) != roi) return std::nullopt;
  const Crop crop(image, roi, options.blur_sigma);

  if (thin) {
    // No width known: a thin tool, whose sides few frames' edges showed. The
    // model's axis may then pass beside it, so the sides come first, looked
    // for farther out, and the end is read along the midline they give.
    const auto sides = opposite_steps(crop, p + (reach - back) * out.d, out.n, out.d, side_search,
                                      options.min_step, kMinThinPx);
    const Eigen::Vector2d line = p + (sides ? sides->first : 0.0) * out.n;
    const auto along = strongest_step(crop, line + reach * out.d, out.d, out.n, -search, search, options.min_step);
    if (!along) return std::nullopt;
    out.along = *along;
    if (sides) out.sides = true, out.mid = sides->first, out.width = sides->second;
    return out;
  }
  const auto along = strongest_step(crop, p + reach * out.d, out.d, out.n, -search, search, options.min_step);
  if (!along) return std::nullopt;
  out.along = *along;
  // Across, behind the end just found: one step each side of the axis.
  const Eigen::Vector2d at = p + (reach + out.along - back) * out.d;
  const auto left = strongest_step(crop, at, out.n, out.d, -side_search, 0.0, options.min_step);
  const auto right = strongest_step(crop, at, out.n, out.d, 0.0, side_search, options.min_step);
  if (left && right) {
    const double ratio = (*right - *left) / width_px;
    if (ratio > kMinSides && ratio < kMaxSides) {
      out.sides = true;
      out.mid = 0.5 * (*left + *right);
      out.width = ratio;
    }
  }
  return out;
}

std::map<std::uint64_t, Eigen::Vector2d> profile_moves(const std::map<std::uint64_t, FrameProfile>& profiles,
                                                       const EndProfileOptions& options, int* sided) {
  std::vector<double> ratios;
  for (const auto& [frame, f] : profiles)
    if (f.sides) ratios.push_back(f.width);
  double median = 0;
  if (!ratios.empty()) {
    median = detail::upper_median(ratios);
  }
  std::map<std::uint64_t, Eigen::Vector2d> moves;
  int across = 0;
  for (const auto& [frame, f] : profiles) {
    Eigen::Vector2d m = f.along * f.d;
    if (f.sides && std::abs(f.width - median) < options.width_tolerance * median) m += f.mid * f.n, ++across;
    moves[frame] = m;
  }
  if (sided) *sided = across;
  return moves;
}

}  // namespace tipflow::estimator
