// Section 4.2: selecting interest points, the scale-space maxima of the planes.
#include <tipflow/tip_voter/tip_voter.hpp>

#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <cmath>

namespace tipflow::tip_voter {
namespace {

// Vertex of the parabola through (-1, a), (0, b), (1, c), clamped to half a sample.
double parabola_peak(double a, double b, double c) {
  const double curvature = a - 2.0 * b + c;
  if (!(curvature < 0.0)) return 0.0;
  return std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

bool better(const Candidate& a, const Candidate& b) { return a.score < b.score; }

// Largest value of a float region. Hand-written with OpenCV's portable SIMD because
// cv::minMaxLoc also tracks locations and runs scalar.
float region_max(const cv::Mat1f& region) {
  float best = 0.0f;
  for (int y = 0; y < region.rows; ++y) {
    const float* row = region.ptr<float>(y);
    int x = 0;
#if CV_SIMD
    cv::v_float32 m = cv::vx_setzero_f32();
    for (; x + cv::v_float32::nlanes <= region.cols; x += cv::v_float32::nlanes) m = cv::v_max(m, cv::vx_load(row + x));
    best = std::max(best, cv::v_reduce_max(m));
#endif
    for (; x < region.cols; ++x) best = std::max(best, row[x]);
  }
  return best;
}

}  // namespace

const std::vector<Candidate>& TipVoter::find_candidates(const SpatialPrior* prior) {
  if (prior) validate(*prior, image_size_);
  double global = 0.0;
  for (int s = 0; s < plane_count(); ++s) {
    if (prior) apply_prior(s, *prior);
    const Region& a = active_[s];
    if (a.x1 >= a.x0)
      global = std::max(global, static_cast<double>(region_max(plane(s)(cv::Rect(a.x0, a.y0, a.x1 - a.x0 + 1,
                                                                                 a.y1 - a.y0 + 1)))));
  }
  // Empty bins are never interest points, whatever min_score says.
  const double floor_score = std::max(0.0, params_.min_score);
  candidates_.clear();
  // Scanning only bins above a fraction of the best is fast, and exact once top_k
  // candidates survive: every maximum below the threshold would rank after them.
  for (double fraction = 0.5; global > floor_score; fraction /= 8.0) {
    const double threshold = std::max(floor_score, fraction * global);
    maxima_.clear();
    for (int s = 0; s < plane_count(); ++s) collect_maxima(s, static_cast<float>(threshold));
    suppress_non_maxima();
    if (static_cast<int>(candidates_.size()) == params_.top_k || threshold == floor_score) break;
  }
  if (params_.refine)
    for (Candidate& c : candidates_) refine(c);
  return candidates_;
}

void TipVoter::apply_prior(int s, const SpatialPrior& prior) {
  Region& a = active_[s];
  if (a.x1 < a.x0) return;
  const double l = bin_lengths_[s];
  const bool disc = prior.radius > 0.0, gauss = prior.sigma > 0.0, map = !prior.weight.empty();
  if (disc) {
    // The disc zeroes every bin more than its radius from the centre: those outside its bounding
    // box (widened by a bin against rounding) are cleared outright, and the plane's active box
    // shrinks to the rest, so the maxima search below scans the disc alone.
    auto bound = [&](double pixel, int lo, int hi) {
      return static_cast<int>(std::clamp(std::floor(pixel / l), lo - 1.0, hi + 1.0));
    };
    const Region d{std::max(a.x0, bound(prior.u - prior.radius, a.x0, a.x1) - 1),
                   std::max(a.y0, bound(prior.v - prior.radius, a.y0, a.y1) - 1),
                   std::min(a.x1, bound(prior.u + prior.radius, a.x0, a.x1) + 2),
                   std::min(a.y1, bound(prior.v + prior.radius, a.y0, a.y1) + 2)};
    const bool none = d.x1 < d.x0 || d.y1 < d.y0;
    for (int by = a.y0; by <= a.y1; ++by) {
      float* row = blurred_[s].ptr<float>(by + 1) + 1;
      if (none || by < d.y0 || by > d.y1) {
        std::fill(row + a.x0, row + a.x1 + 1, 0.0f);
      } else {
        std::fill(row + a.x0, row + d.x0, 0.0f);
        std::fill(row + d.x1 + 1, row + a.x1 + 1, 0.0f);
      }
    }
    a = none ? Region{} : d;
    if (none) return;
  }
  const double r2 = prior.radius * prior.radius, k = gauss ? -0.5 / (prior.sigma * prior.sigma) : 0.0;
  // The Gaussian factorises over x and y, so one exp per column and per row suffices.
  for (int bx = a.x0; bx <= a.x1; ++bx) {
    const double dx = bx * l - prior.u;
    prior_dx2_[bx] = static_cast<float>(dx * dx);
    prior_gx_[bx] = static_cast<float>(std::exp(k * dx * dx));
  }
  const int max_x = image_size_.width - 1, max_y = image_size_.height - 1;
  for (int by = a.y0; by <= a.y1; ++by) {
    const double dy = by * l - prior.v;
    const float gy = static_cast<float>(std::exp(k * dy * dy)), dy2 = static_cast<float>(dy * dy);
    float* row = blurred_[s].ptr<float>(by + 1) + 1;
    const float* weights = map ? prior.weight.ptr<float>(std::min(by * bin_lengths_[s], max_y)) : nullptr;
    for (int bx = a.x0; bx <= a.x1; ++bx) {
      float w = gy * prior_gx_[bx];
      if (disc && prior_dx2_[bx] + dy2 > r2) w = 0.0f;
      if (map) w *= weights[std::min(bx * bin_lengths_[s], max_x)];
      row[bx] *= w;
    }
  }
}

void TipVoter::collect_maxima(int s, float threshold) {
  const Region& a = active_[s];
  const cv::Mat1f& p = blurred_[s];
  for (int by = a.y0; by <= a.y1; ++by) {
    const float* up = p.ptr<float>(by) + 1;
    const float* mid = p.ptr<float>(by + 1) + 1;
    const float* down = p.ptr<float>(by + 2) + 1;
    for (int bx = a.x0; bx <= a.x1; ++bx) {
#if CV_SIMD
      // Skip a whole vector of bins at or below the threshold, most of them in practice.
      constexpr int lanes = cv::v_float32::nlanes;
      if (bx + lanes - 1 <= a.x1 && !cv::v_check_any(cv::vx_load(mid + bx) > cv::vx_setall_f32(threshold))) {
        bx += lanes - 1;
        continue;
      }
#endif
      const float v = mid[bx];
      if (!(v > threshold)) continue;
      if (v < mid[bx - 1] || v < mid[bx + 1] || v < up[bx - 1] || v < up[bx] || v < up[bx + 1] ||
          v < down[bx - 1] || v < down[bx] || v < down[bx + 1])
        continue;
      if (!is_scale_maximum(s, bx, by, v)) continue;
      const double l = bin_lengths_[s];
      maxima_.push_back(Candidate{bx * l, by * l, radii_[s], v, s});
    }
  }
}

bool TipVoter::is_scale_maximum(int s, int bx, int by, float value) const {
  const double u = bx * bin_lengths_[s], v = by * bin_lengths_[s];
  if (s > 0 && value < neighbourhood_max(s - 1, u, v)) return false;
  if (s + 1 < plane_count() && value < neighbourhood_max(s + 1, u, v)) return false;
  return true;
}

float TipVoter::neighbourhood_max(int s, double u, double v) const {
  const int l = bin_lengths_[s];
  // u, v are non-negative bin centres, so integer division rounds like eq 6.
  const int bx = std::min((static_cast<int>(u) + l / 2) / l, plane_sizes_[s].width - 1);
  const int by = std::min((static_cast<int>(v) + l / 2) / l, plane_sizes_[s].height - 1);
  float best = 0.0f;
  for (int y = by; y <= by + 2; ++y) {
    const float* row = blurred_[s].ptr<float>(y);
    best = std::max({best, row[bx], row[bx + 1], row[bx + 2]});
  }
  return best;
}

void TipVoter::suppress_non_maxima() {
  candidates_.clear();
  // A heap pops the best maxima first without sorting the (possibly many) weak ones.
  std::make_heap(maxima_.begin(), maxima_.end(), better);
  const double r2 = params_.nms_radius * params_.nms_radius;
  auto end = maxima_.end();
  while (end != maxima_.begin() && static_cast<int>(candidates_.size()) < params_.top_k) {
    std::pop_heap(maxima_.begin(), end, better);
    --end;
    const Candidate& m = *end;
    const bool near = std::any_of(candidates_.begin(), candidates_.end(), [&](const Candidate& c) {
      return (c.u - m.u) * (c.u - m.u) + (c.v - m.v) * (c.v - m.v) < r2;
    });
    if (!near) candidates_.push_back(m);
  }
}

double TipVoter::sample(int plane, double u, double v) const {
  const double l = bin_lengths_.at(plane);
  const cv::Size size = plane_sizes_[plane];
  // Padded coordinates: bin b sits at b + 1; the zero padding covers one bin outside.
  const double fx = std::clamp(u / l + 1.0, 0.0, size.width + 1.0);
  const double fy = std::clamp(v / l + 1.0, 0.0, size.height + 1.0);
  const int x = std::min(static_cast<int>(fx), size.width), y = std::min(static_cast<int>(fy), size.height);
  const double ax = fx - x, ay = fy - y;
  const cv::Mat1f& p = blurred_[plane];
  return (1 - ay) * ((1 - ax) * p(y, x) + ax * p(y, x + 1)) + ay * ((1 - ax) * p(y + 1, x) + ax * p(y + 1, x + 1));
}

void TipVoter::refine(Candidate& c) const {
  const int s = c.plane;
  const double l = bin_lengths_[s];
  const int bx = static_cast<int>(std::lround(c.u / l)) + 1, by = static_cast<int>(std::lround(c.v / l)) + 1;
  const cv::Mat1f& p = blurred_[s];
  const double centre = p(by, bx);
  c.u = (bx - 1 + parabola_peak(p(by, bx - 1), centre, p(by, bx + 1))) * l;
  c.v = (by - 1 + parabola_peak(p(by - 1, bx), centre, p(by + 1, bx))) * l;
  if (s == 0 || s + 1 == plane_count()) return;
  // Planes are evenly spaced in log r (eq 3), so the fit over s interpolates log-scale.
  const double ds = parabola_peak(sample(s - 1, c.u, c.v), sample(s, c.u, c.v), sample(s + 1, c.u, c.v));
  c.scale = scale_radius(params_, s + 1 + ds);
}

}  // namespace tipflow::tip_voter
