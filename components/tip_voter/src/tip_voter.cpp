#include <tipflow/tip_voter/tip_voter.hpp>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <string>

namespace tipflow::tip_voter {
namespace {

constexpr double kPi = std::numbers::pi;

bool empty(int x0, int x1) { return x1 < x0; }

}  // namespace

TipVoter::TipVoter(const Params& params, cv::Size image_size) : params_(params), image_size_(image_size) {
  validate(params_);
  n_s_.assign(tip_voter::plane_count(params_), 1.0);
  build_angle_table({});
  configure();
}

TipVoter::TipVoter(const Params& params, cv::Size image_size, const Calibration& calibration)
    : TipVoter(params, image_size) {
  set_calibration(calibration);
}

void TipVoter::set_calibration(const Calibration& calibration) {
  if (!same_voting_geometry(calibration.params, params_))
    throw TipVoterError("calibration was made for other Params (r_min, r_max, c, beta or blur differ)");
  if (calibration.n_s.size() != radii_.size())
    throw TipVoterError("calibration has " + std::to_string(calibration.n_s.size()) + " n_s values for " +
                        std::to_string(radii_.size()) + " planes");
  if (calibration.n_theta.empty()) throw TipVoterError("calibration has an empty n_theta table");
  for (double v : calibration.n_s)
    if (!std::isfinite(v) || v <= 0.0) throw TipVoterError("calibration n_s values must be positive");
  for (double v : calibration.n_theta)
    if (!std::isfinite(v) || v <= 0.0) throw TipVoterError("calibration n_theta values must be positive");
  n_s_ = calibration.n_s;
  build_angle_table(calibration.n_theta);
}

void TipVoter::set_image_size(cv::Size image_size) {
  image_size_ = image_size;
  configure();
}

void TipVoter::configure() {
  if (image_size_.width < 1 || image_size_.height < 1)
    throw TipVoterError("image size must be positive, got " + std::to_string(image_size_.width) + "x" +
                        std::to_string(image_size_.height));
  radii_ = scale_radii(params_);
  bin_lengths_ = bin_lengths(params_);
  const int c = plane_count();
  plane_sizes_.resize(c);
  votes_.resize(c);
  blurred_.resize(c);
  dirty_.assign(c, Region{});
  active_.assign(c, Region{});
  int widest = 1;
  for (int s = 0; s < c; ++s) {
    const int l = bin_lengths_[s];
    // Bins whose centre b l lies within half a bin of a pixel of the image (eq 6 rounding).
    const cv::Size size((image_size_.width - 1 + l / 2) / l + 1, (image_size_.height - 1 + l / 2) / l + 1);
    plane_sizes_[s] = size;
    votes_[s] = cv::Mat1f::zeros(size.height + 2, size.width + 2);
    blurred_[s] = cv::Mat1f::zeros(size.height + 2, size.width + 2);
    widest = std::max(widest, size.width);
  }
  prior_gx_.assign(widest, 1.0f);
  prior_dx2_.assign(widest, 0.0f);
  const int half = params_.blur_sigma > 0.0
                       ? static_cast<int>(std::ceil(params_.blur_truncation * params_.blur_sigma - 1e-9))
                       : 0;
  kernel_.assign(2 * half + 1, 0.0f);
  double sum = 0.0;
  for (int i = -half; i <= half; ++i) {
    const double g = half == 0 ? 1.0 : std::exp(-0.5 * i * i / (params_.blur_sigma * params_.blur_sigma));
    kernel_[i + half] = static_cast<float>(g);
    sum += g;
  }
  // Unit gain keeps a vote's mass (eq 8 with a normalised G).
  for (float& k : kernel_) k = static_cast<float>(k / sum);
  maxima_.reserve(4096);
  candidates_.reserve(params_.top_k);
}

void TipVoter::build_angle_table(const std::vector<double>& n_theta) {
  angle_nx_.resize(kAngleBins);
  angle_ny_.resize(kAngleBins);
  angle_n_theta_.resize(kAngleBins);
  for (int i = 0; i < kAngleBins; ++i) {
    const double theta = -kPi / 2 + kPi * i / kAngleBins;
    // The direction of eq 6, orthogonal to the edge: [cos(theta + pi/2), sin(theta + pi/2)].
    angle_nx_[i] = static_cast<float>(std::cos(theta + kPi / 2));
    angle_ny_[i] = static_cast<float>(std::sin(theta + kPi / 2));
    angle_n_theta_[i] = n_theta.empty() ? 1.0f : static_cast<float>(interpolate_n_theta(n_theta, theta));
  }
}

cv::Mat1f TipVoter::inner(const cv::Mat1f& padded, int s) const {
  return padded(cv::Rect(1, 1, plane_sizes_[s].width, plane_sizes_[s].height));
}

cv::Mat1f TipVoter::plane(int plane) const { return inner(blurred_.at(plane), plane); }

void TipVoter::prepare_edges(std::span<const VotingEdge> edges) {
  constexpr int kBandShift = 4;
  const int bands = (image_size_.height >> kBandShift) + 1;
  staged_.clear();
  band_of_.clear();
  band_start_.assign(bands + 1, 0);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const VotingEdge& e = edges[i];
    if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.theta) || !std::isfinite(e.weight))
      throw TipVoterError("edge " + std::to_string(i) + " has a non-finite x, y, theta or weight");
    if (e.weight < 0.0f) throw TipVoterError("edge " + std::to_string(i) + " has a negative weight");
    if (e.weight == 0.0f) continue;
    double theta = e.theta;
    if (theta < -kPi / 2 || theta > kPi / 2) theta = std::remainder(theta, kPi);
    // theta = pi/2 lands on index kAngleBins, the same line as -pi/2: the mask wraps it.
    const int a = static_cast<int>((theta + kPi / 2) * (kAngleBins / kPi) + 0.5) & (kAngleBins - 1);
    // n_theta of eq 9 multiplies the edge's weight w_i.
    staged_.push_back({e.x, e.y, angle_nx_[a], angle_ny_[a], e.weight * angle_n_theta_[a]});
    const int band = std::clamp(static_cast<int>(std::max(e.y, 0.0f)) >> kBandShift, 0, bands - 1);
    band_of_.push_back(band);
    ++band_start_[band + 1];
  }
  // Counting sort by image band: the votes then sweep the planes top to bottom, which
  // keeps the scattered writes in cache whatever order the edges came in.
  for (int b = 0; b < bands; ++b) band_start_[b + 1] += band_start_[b];
  edges_.resize(staged_.size());
  for (std::size_t i = 0; i < staged_.size(); ++i) edges_[band_start_[band_of_[i]]++] = staged_[i];
}

// Lists this plane's votes in band_of_, free once prepare_edges has sorted the edges, as
// (bx, by, weight bits) triples, and their bounding box in dirty_; blur_plane adds them up.
void TipVoter::vote_plane(int s) {
  const float inv_l = 1.0f / static_cast<float>(bin_lengths_[s]);
  const float reach = static_cast<float>(radii_[s]) * inv_l;
  const float n_s = static_cast<float>(n_s_[s]);
  const float cols = static_cast<float>(plane_sizes_[s].width);
  const float rows = static_cast<float>(plane_sizes_[s].height);
  std::vector<int>& votes = band_of_;
  votes.clear();
  int x0 = plane_sizes_[s].width, y0 = plane_sizes_[s].height, x1 = -1, y1 = -1;
  auto add = [&](float fx, float fy, float w) {
    // fx, fy already carry the +0.5 of round(): truncation of a non-negative value is floor.
    if (fx < 0.0f || fy < 0.0f || fx >= cols || fy >= rows) return;
    const int bx = static_cast<int>(fx), by = static_cast<int>(fy);
    votes.push_back(bx);
    votes.push_back(by);
    votes.push_back(std::bit_cast<int>(w));
    x0 = std::min(x0, bx);
    x1 = std::max(x1, bx);
    y0 = std::min(y0, by);
    y1 = std::max(y1, by);
  };
  for (const PreparedEdge& e : edges_) {
    // Eq 6: b_s = round((x +- r_s [cos(theta+pi/2), sin(theta+pi/2)]) / l_s); eq 7: both votes.
    const float cx = e.x * inv_l + 0.5f, cy = e.y * inv_l + 0.5f;
    const float dx = reach * e.nx, dy = reach * e.ny;
    const float w = e.w * n_s;
    add(cx + dx, cy + dy, w);
    add(cx - dx, cy - dy, w);
  }
  dirty_[s] = Region{x0, y0, x1, y1};
}

// Clears the plane's previous frame and writes G * m_s (eq 8).
void TipVoter::blur_plane(int s) {
  const Region old = active_[s];
  const Region& d = dirty_[s];
  const int half = static_cast<int>(kernel_.size() / 2);
  const int cols = plane_sizes_[s].width, rows = plane_sizes_[s].height;
  const Region a = empty(d.x0, d.x1) ? Region{}
                                     : Region{std::max(0, d.x0 - half), std::max(0, d.y0 - half),
                                              std::min(cols - 1, d.x1 + half), std::min(rows - 1, d.y1 + half)};
  active_[s] = a;
  float* blurred = blurred_[s].ptr<float>(1) + 1;
  const std::size_t stride = blurred_[s].step1();
  // Rows of the previous frame's box below `cleared` are zero (or hold this frame's votes).
  int cleared = old.y0;
  auto clear_rows_to = [&](int y) {
    for (const int end = std::min(y, old.y1); cleared <= end; ++cleared)
      std::fill_n(blurred + cleared * stride + old.x0, old.x1 - old.x0 + 1, 0.0f);
  };
  if (empty(a.x0, a.x1)) {
    clear_rows_to(old.y1);
    return;
  }
  const cv::Rect roi(a.x0, a.y0, a.x1 - a.x0 + 1, a.y1 - a.y0 + 1);
  const std::vector<int>& votes = band_of_;
  const std::size_t n_votes = votes.size() / 3;
  const int taps = static_cast<int>(kernel_.size());
  // Eq 8 is linear, so the blurred plane is the sum of one kernel footprint per vote. A frame's
  // votes lie on a few curves, so on the fine planes (up to 640x480 bins) most bins of the voted
  // box stay empty: adding taps^2 values per vote is then far cheaper than a separable pass over
  // the whole box, and never touches m_s. Equal up to float rounding.
  if (static_cast<double>(n_votes) * taps < 2.0 * roi.area()) {
    const float* k = kernel_.data() + half;
#if CV_SIMD128
    // The default 5-tap kernel: a footprint row is one 4-lane add and one scalar add, with the
    // kernel's outer product k_j k_i precomputed.
    cv::v_float32x4 outer4[5];
    float outer1[5] = {};
    if (taps == 5)
      for (int j = 0; j < 5; ++j) {
        outer4[j] = cv::v_setall_f32(k[j - 2]) * cv::v_load(k - 2);
        outer1[j] = k[j - 2] * k[2];
      }
#endif
    for (std::size_t t = 0; t < votes.size(); t += 3) {
      const int bx = votes[t], by = votes[t + 1];
      const float w = std::bit_cast<float>(votes[t + 2]);
#if CV_SIMD128
      if (taps == 5 && bx >= 2 && by >= 2 && bx + 2 < cols && by + 2 < rows) {
        clear_rows_to(by + 2);
        const cv::v_float32x4 wv = cv::v_setall_f32(w);
        float* row = blurred + (by - 2) * stride + (bx - 2);
        for (int j = 0; j < 5; ++j, row += stride) {
          cv::v_store(row, cv::v_load(row) + wv * outer4[j]);
          row[4] += w * outer1[j];
        }
        continue;
      }
#endif
      // The footprint is cut at the plane's sides, like the zero border of the dense pass.
      const int i0 = std::max(-half, -bx), i1 = std::min(half, cols - 1 - bx);
      const int j0 = std::max(-half, -by), j1 = std::min(half, rows - 1 - by);
      // The votes come roughly top to bottom (prepare_edges sorts the edges by band), so the
      // previous frame is cleared just ahead of them: a plane of up to 640x480 bins outgrows
      // the cache, and clearing it all first would evict its top before the votes arrive.
      clear_rows_to(by + j1);
      for (int j = j0; j <= j1; ++j) {
        const float wj = w * k[j];
        float* row = blurred + (by + j) * stride + bx;
        int i = i0;
#if CV_SIMD128
        const cv::v_float32x4 wv = cv::v_setall_f32(wj);
        for (; i + 3 <= i1; i += 4) cv::v_store(row + i, cv::v_load(row + i) + wv * cv::v_load(k + i));
#endif
        for (; i <= i1; ++i) row[i] += wj * k[i];
      }
    }
    clear_rows_to(old.y1);
    return;
  }
  clear_rows_to(old.y1);
  // Dense: eq 7's m_s, then the separable truncated FIR Gaussian of eq 8. Bins outside the ROI
  // are zero, so the zero border is exact. m_s is emptied again for the next frame.
  float* m = votes_[s].ptr<float>(1) + 1;
  const std::size_t m_stride = votes_[s].step1();
  for (std::size_t t = 0; t < votes.size(); t += 3) m[votes[t + 1] * m_stride + votes[t]] += std::bit_cast<float>(votes[t + 2]);
  const cv::Mat1f src = inner(votes_[s], s)(roi);
  cv::Mat1f dst = inner(blurred_[s], s)(roi);
  if (half == 0) {
    src.copyTo(dst);
  } else {
    const cv::Mat1f k(1, taps, const_cast<float*>(kernel_.data()));
    cv::sepFilter2D(src, dst, CV_32F, k, k, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  }
  inner(votes_[s], s)(cv::Rect(d.x0, d.y0, d.x1 - d.x0 + 1, d.y1 - d.y0 + 1)) = 0.0f;
}

void TipVoter::accumulate(std::span<const VotingEdge> edges) {
  prepare_edges(edges);
  for (int s = 0; s < plane_count(); ++s) {
    vote_plane(s);
    blur_plane(s);
  }
}

const std::vector<Candidate>& TipVoter::detect(std::span<const VotingEdge> edges, const SpatialPrior* prior) {
  accumulate(edges);
  return find_candidates(prior);
}

const std::vector<Candidate>& TipVoter::detect(std::span<const VotingEdge> edges, cv::Size image_size,
                                               const SpatialPrior* prior) {
  if (image_size != image_size_) set_image_size(image_size);
  return detect(edges, prior);
}

}  // namespace tipflow::tip_voter
