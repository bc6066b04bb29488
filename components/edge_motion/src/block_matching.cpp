#include "block_matching.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

// x86-64 builds target the SSE2 baseline; the AVX2 kernels below are compiled for AVX2 alone
// and chosen at run time, so the binary still runs on older CPUs.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TIPFLOW_EDGE_MOTION_AVX2 1
#include <immintrin.h>
#endif

namespace tipflow::edge_motion {

namespace {

// Margin an SSD surface of this patch and search radius needs: the window, +1 for the
// refinement's gradients; the SIMD rows read 8 px from the window's left side.
int surface_border(int r, int radius) { return std::max(r + radius + 1, radius - r + 8); }

#if TIPFLOW_EDGE_MOTION_AVX2
bool cpu_has_avx2_fma() {
  static const bool ok = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return ok;
}

constexpr int kAvx2MaxWidth = 15;  // patch side 2r + 1
constexpr int kAvx2Lanes = 16;     // offsets of one surface row per register

// The AVX2 kernel loads 16 prev pixels per patch column: the last lies r - radius + 15 px right
// of the point, which the surface's border must cover.
bool avx2_fits(int r, const SsdSurface& s) {
  return cpu_has_avx2_fma() && 2 * r + 1 <= kAvx2MaxWidth && s.side <= kAvx2Lanes &&
         r - s.radius + 15 <= surface_border(r, s.radius);
}

// The same SSD surface with the offsets of one surface row in the 16 lanes of a register instead
// of the patch columns: each prev pixel of the window is widened once and serves every offset,
// and patch columns j, j+1 are interleaved so that vpmaddwd squares and pair-sums them. A third
// of the instructions of fill_ssd's SSE2 loop per offset.
// Returns the surface's smallest value.
__attribute__((target("avx2"))) int fill_ssd_avx2(const cv::Mat& prev, const cv::Mat& cur, int x, int y, int r,
                                                  SsdSurface& s) {
  const int w = 2 * r + 1;
  const int qx = x + s.centre.x - s.radius - r, qy = y + s.centre.y - s.radius - r;
  // p[row][j]: prev(qy + row, qx + j + k) for k = 0..15; c[i][j]: cur patch pixel, broadcast.
  __m256i p[kAvx2Lanes + kAvx2MaxWidth - 1][kAvx2MaxWidth];
  __m256i c[kAvx2MaxWidth][kAvx2MaxWidth];
  for (int row = 0; row < s.side + w - 1; ++row) {
    const uchar* q = prev.ptr<uchar>(qy + row) + qx;
    for (int j = 0; j < w; ++j) p[row][j] = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q + j)));
  }
  for (int i = 0; i < w; ++i) {
    const uchar* q = cur.ptr<uchar>(y - r + i) + (x - r);
    for (int j = 0; j < w; ++j) c[i][j] = _mm256_set1_epi16(q[j]);
  }
  const __m256i zero = _mm256_setzero_si256();
  // Lanes 8.. of the upper register past the surface's side hold offsets outside it.
  const __m256i outside = _mm256_cmpgt_epi32(_mm256_setr_epi32(8, 9, 10, 11, 12, 13, 14, 15), _mm256_set1_epi32(s.side - 1));
  __m256i smallest = _mm256_set1_epi32(std::numeric_limits<int>::max());
  alignas(32) int lanes[kAvx2Lanes];
  for (int row = 0; row < s.side; ++row) {
    // lo: offsets 0-3 and 8-11, hi: 4-7 and 12-15 (vpunpck works within 128-bit halves).
    __m256i lo = zero, hi = zero;
    for (int i = 0; i < w; ++i) {
      const __m256i* pr = p[row + i];
      const __m256i* cr = c[i];
      int j = 0;
      for (; j + 1 < w; j += 2) {
        const __m256i d0 = _mm256_sub_epi16(pr[j], cr[j]);
        const __m256i d1 = _mm256_sub_epi16(pr[j + 1], cr[j + 1]);
        const __m256i a = _mm256_unpacklo_epi16(d0, d1), b = _mm256_unpackhi_epi16(d0, d1);
        lo = _mm256_add_epi32(lo, _mm256_madd_epi16(a, a));
        hi = _mm256_add_epi32(hi, _mm256_madd_epi16(b, b));
      }
      if (j < w) {
        const __m256i d0 = _mm256_sub_epi16(pr[j], cr[j]);
        const __m256i a = _mm256_unpacklo_epi16(d0, zero), b = _mm256_unpackhi_epi16(d0, zero);
        lo = _mm256_add_epi32(lo, _mm256_madd_epi16(a, a));
        hi = _mm256_add_epi32(hi, _mm256_madd_epi16(b, b));
      }
    }
    const __m256i first = _mm256_permute2x128_si256(lo, hi, 0x20), second = _mm256_permute2x128_si256(lo, hi, 0x31);
    smallest = _mm256_min_epi32(smallest, _mm256_min_epi32(first, _mm256_or_si256(second, _mm256_srli_epi32(outside, 1))));
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), first);
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes + 8), second);
    std::copy_n(lanes, s.side, s.values.data() + row * s.side);
  }
  __m128i m = _mm_min_epi32(_mm256_castsi256_si128(smallest), _mm256_extracti128_si256(smallest, 1));
  m = _mm_min_epi32(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_min_epi32(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtsi128_si32(m);
}

// exp(x) for x in [-87, 0] (Cephes' expf: Cody-Waite reduction by ln 2, degree-5 polynomial),
// within 2 ulp of std::exp.
__attribute__((target("avx2,fma"))) __m256 exp_avx2(__m256 x) {
  x = _mm256_max_ps(x, _mm256_set1_ps(-87.0f));
  const __m256 n = _mm256_floor_ps(_mm256_fmadd_ps(x, _mm256_set1_ps(1.44269504088896341f), _mm256_set1_ps(0.5f)));
  x = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
  x = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), x);
  __m256 y = _mm256_set1_ps(1.9875691500e-4f);
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(1.3981999507e-3f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(8.3334519073e-3f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(4.1665795894e-2f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(1.6666665459e-1f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(5.0000001201e-1f));
  y = _mm256_fmadd_ps(y, _mm256_mul_ps(x, x), _mm256_add_ps(x, _mm256_set1_ps(1.0f)));
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(y, _mm256_castsi256_ps(e));
}

float horizontal_sum(__m256 v) __attribute__((target("avx2")));
float horizontal_sum(__m256 v) {
  __m128 h = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  h = _mm_add_ps(h, _mm_movehl_ps(h, h));
  h = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
  return _mm_cvtss_f32(h);
}

// BlockMatcher::second_moments over 8 cells of a surface row at once.
__attribute__((target("avx2,fma"))) cv::Vec4f likelihood_moments_avx2(const SsdSurface& s, cv::Point2f best, int ssd_min,
                                                                     float inv_scale, float cutoff) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 neg_inv_scale = _mm256_set1_ps(-inv_scale), limit = _mm256_set1_ps(cutoff);
  const __m256i min_v = _mm256_set1_epi32(ssd_min);
  __m256 sum = _mm256_setzero_ps(), sxx = sum, sxy = sum, syy = sum;
  for (int row = 0; row < s.side; ++row) {
    const __m256 uy = _mm256_set1_ps(static_cast<float>(s.centre.y - s.radius + row) - best.y);
    const int* values = s.values.data() + row * s.side;
    for (int c = 0; c < s.side; c += 8) {
      const __m256i column = _mm256_add_epi32(lane, _mm256_set1_epi32(c));
      const __m256i inside = _mm256_cmpgt_epi32(_mm256_set1_epi32(s.side), column);
      const __m256 excess = _mm256_cvtepi32_ps(_mm256_sub_epi32(_mm256_maskload_epi32(values + c, inside), min_v));
      // exp(-20) adds nothing measurable; cells past it are skipped as in the scalar loop.
      const __m256 keep = _mm256_and_ps(_mm256_castsi256_ps(inside), _mm256_cmp_ps(excess, limit, _CMP_LE_OQ));
      // Far from the best match whole blocks lie past the cutoff.
      if (_mm256_testz_ps(keep, keep)) continue;
      const __m256 l = _mm256_and_ps(keep, exp_avx2(_mm256_mul_ps(excess, neg_inv_scale)));
      const __m256 ux = _mm256_sub_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(column, _mm256_set1_epi32(s.centre.x - s.radius))),
                                      _mm256_set1_ps(best.x));
      const __m256 lx = _mm256_mul_ps(l, ux), ly = _mm256_mul_ps(l, uy);
      sum = _mm256_add_ps(sum, l);
      sxx = _mm256_fmadd_ps(lx, ux, sxx);
      sxy = _mm256_fmadd_ps(lx, uy, sxy);
      syy = _mm256_fmadd_ps(ly, uy, syy);
    }
  }
  return {horizontal_sum(sum), horizontal_sum(sxx), horizontal_sum(sxy), horizontal_sum(syy)};
}
#endif

// SSD(e) = sum over the patch of (cur(p + k) - prev(p + e + k))^2 over the surface's offsets.
// Hand-written because cv::matchTemplate allocates per call and computes far more than a
// (2R+1)^2 window. Patches up to 8 px wide take one 128-bit register per row: the differences are
// squared and pair-summed by v_dotprod (pmaddwd), the eighth lane masked off for a 7-px patch.
// Returns the surface's smallest value.
int fill_ssd(const cv::Mat& prev, const cv::Mat& cur, int x, int y, int r, SsdSurface& s) {
  const int w = 2 * r + 1;
  // Top-left pixel of the prev window for the first offset, centre - (radius, radius).
  const int qx = x + s.centre.x - s.radius - r, qy = y + s.centre.y - s.radius - r;
#if TIPFLOW_EDGE_MOTION_AVX2
  if (avx2_fits(r, s)) return fill_ssd_avx2(prev, cur, x, y, r, s);
#endif
#if CV_SIMD128
  if (w <= 8) {
    cv::v_int16x8 rows[8];
    alignas(16) short mask_lanes[8];
    for (int j = 0; j < 8; ++j) mask_lanes[j] = j < w ? -1 : 0;
    const cv::v_int16x8 mask = cv::v_load_aligned(mask_lanes);
    for (int i = 0; i < w; ++i) rows[i] = cv::v_reinterpret_as_s16(cv::v_load_expand(cur.ptr<uchar>(y - r + i) + (x - r)));
    for (int row = 0; row < s.side; ++row) {
      int* out = s.values.data() + row * s.side;
      const uchar* q0 = prev.ptr<uchar>(qy + row) + qx;
      for (int k = 0; k < s.side; ++k) {
        cv::v_int32x4 acc = cv::v_setzero_s32();
        const uchar* q = q0 + k;
        for (int i = 0; i < w; ++i, q += prev.step) {
          const cv::v_int16x8 diff = (rows[i] - cv::v_reinterpret_as_s16(cv::v_load_expand(q))) & mask;
          acc += cv::v_dotprod(diff, diff);
        }
        out[k] = cv::v_reduce_sum(acc);
      }
    }
    return *std::min_element(s.values.begin(), s.values.end());
  }
#endif
  std::fill(s.values.begin(), s.values.end(), 0);
  for (int row = 0; row < s.side; ++row) {
    int* acc = s.values.data() + row * s.side;
    for (int i = 0; i < w; ++i) {
      const uchar* c = cur.ptr<uchar>(y - r + i) + (x - r);
      const uchar* q = prev.ptr<uchar>(qy + row + i) + qx;
      for (int j = 0; j < w; ++j)
        for (int k = 0; k < s.side; ++k) {
          const int diff = c[j] - q[j + k];
          acc[k] += diff * diff;
        }
    }
  }
  return *std::min_element(s.values.begin(), s.values.end());
}

// Offset of the surface's smallest SSD, `smallest`; the first one in raster order on ties.
cv::Point best_offset(const SsdSurface& s, int smallest) {
  const auto i = static_cast<int>(std::find(s.values.begin(), s.values.end(), smallest) - s.values.begin());
  return s.centre + cv::Point(i % s.side - s.radius, i / s.side - s.radius);
}

}  // namespace

MatchImage prepare_match_image(const cv::Mat& blurred, const Params& params) {
  MatchImage m{blurred, {}};
  if (params.coarse_search_radius > 0) cv::pyrDown(blurred, m.half);
  return m;
}

BlockMatcher::BlockMatcher(const Params& params)
    : r_(params.patch_radius),
      border_(surface_border(r_, params.search_radius)),
      noise_var_(static_cast<float>(params.match_noise_sigma * params.match_noise_sigma)),
      floor_var_(static_cast<float>(params.cov_floor_sigma * params.cov_floor_sigma)),
      coarse_(params.coarse_search_radius),
      fine_(params.search_radius) {
  if (coarse_.radius > 0)
    border_ = std::max(border_ + 2 * coarse_.radius, 2 * (surface_border(r_, coarse_.radius) + 1));
}

// One Lucas-Kanade step from the best integer offset, with the gradient averaged over both
// patches: a parabola through the SSD samples is biased toward the integer grid by up to 0.2 px
// on our test textures. The Tikhonov term keeps the step along a straight edge, where the
// gradients carry no information, near zero.
BlockMatcher::Refined BlockMatcher::refine(const cv::Mat& prev, const cv::Mat& cur, int x, int y, cv::Point best) const {
  const int bx = best.x, by = best.y;
  double gxx = 0.0, gxy = 0.0, gyy = 0.0, bxr = 0.0, byr = 0.0;
  bool summed = false;
#if CV_SIMD128
  if (2 * r_ + 1 <= 8) {
    // The same sums in integers, 8 patch columns a register: 4 gx, 4 gy and the difference are
    // small integers, so the double sums below are exact and these equal them bit for bit.
    // The loads reach 8 - r px right of the point (plus the offset), within surface_border.
    alignas(16) short mask_lanes[8];
    for (int j = 0; j < 8; ++j) mask_lanes[j] = j < 2 * r_ + 1 ? -1 : 0;
    const cv::v_int16x8 mask = cv::v_load_aligned(mask_lanes);
    auto row = [](const cv::Mat& m, int y, int x) { return cv::v_reinterpret_as_s16(cv::v_load_expand(m.ptr<uchar>(y) + x)); };
    cv::v_int32x4 sxx = cv::v_setzero_s32(), sxy = sxx, syy = sxx, sxd = sxx, syd = sxx;
    for (int i = -r_; i <= r_; ++i) {
      const int cy = y + i, cx = x - r_, qy = y + i + by, qx = x + bx - r_;
      const cv::v_int16x8 c = row(cur, cy, cx), q = row(prev, qy, qx);
      const cv::v_int16x8 gx = ((row(cur, cy, cx + 1) - row(cur, cy, cx - 1)) + (row(prev, qy, qx + 1) - row(prev, qy, qx - 1))) & mask;
      const cv::v_int16x8 gy = ((row(cur, cy + 1, cx) - row(cur, cy - 1, cx)) + (row(prev, qy + 1, qx) - row(prev, qy - 1, qx))) & mask;
      const cv::v_int16x8 diff = c - q;
      sxx += cv::v_dotprod(gx, gx);
      sxy += cv::v_dotprod(gx, gy);
      syy += cv::v_dotprod(gy, gy);
      sxd += cv::v_dotprod(gx, diff);
      syd += cv::v_dotprod(gy, diff);
    }
    gxx = 0.0625 * cv::v_reduce_sum(sxx);
    gxy = 0.0625 * cv::v_reduce_sum(sxy);
    gyy = 0.0625 * cv::v_reduce_sum(syy);
    bxr = 0.25 * cv::v_reduce_sum(sxd);
    byr = 0.25 * cv::v_reduce_sum(syd);
    summed = true;
  }
#endif
  for (int i = -r_; i <= r_ && !summed; ++i) {
    const uchar* c = cur.ptr<uchar>(y + i) + x;
    const uchar* c_up = cur.ptr<uchar>(y + i - 1) + x;
    const uchar* c_down = cur.ptr<uchar>(y + i + 1) + x;
    const uchar* q = prev.ptr<uchar>(y + i + by) + x + bx;
    const uchar* q_up = prev.ptr<uchar>(y + i + by - 1) + x + bx;
    const uchar* q_down = prev.ptr<uchar>(y + i + by + 1) + x + bx;
    for (int j = -r_; j <= r_; ++j) {
      const double gx = 0.25 * (c[j + 1] - c[j - 1] + q[j + 1] - q[j - 1]);
      const double gy = 0.25 * (c_down[j] - c_up[j] + q_down[j] - q_up[j]);
      const double diff = c[j] - q[j];
      gxx += gx * gx;
      gxy += gx * gy;
      gyy += gy * gy;
      bxr += gx * diff;
      byr += gy * diff;
    }
  }
  const double half_trace = 0.5 * (gxx + gyy);
  const double lambda_max = half_trace + std::sqrt(0.25 * (gxx - gyy) * (gxx - gyy) + gxy * gxy);
  const double lambda = 1e-3 * (gxx + gyy) + 1e-6;
  gxx += lambda;
  gyy += lambda;
  const double det = gxx * gyy - gxy * gxy;
  const double sx = std::clamp((gyy * bxr - gxy * byr) / det, -1.0, 1.0);
  const double sy = std::clamp((gxx * byr - gxy * bxr) / det, -1.0, 1.0);
  return {{static_cast<float>(bx + sx), static_cast<float>(by + sy)}, lambda_max};
}

// The matching error is read as a likelihood L(e) = exp(-(SSD(e) - SSD_min) / (2 s^2)), the
// Gaussian likelihood of per-pixel residuals of variance s^2; its second moments about the best
// match are the covariance, which grows along a straight edge (aperture problem) and splits over
// repeated texture. s^2 = max(noise^2, SSD_min / N, lambda_max / 16): a poor best match
// (occlusion, deformation) flattens L; the last term tempers L to the integer search grid, whose
// cells lie up to ~0.35 px off the true motion and so raise SSD by ~lambda_max * 0.35^2 = 2 s^2
// (lambda_max the gradient structure tensor's larger eigenvalue); without it a sharp straight
// edge would keep only the few cells that happen to sit on its valley.
cv::Matx22f BlockMatcher::second_moments(cv::Point2f best, int ssd_min, double lambda_max) const {
  const float n_pixels = static_cast<float>((2 * r_ + 1) * (2 * r_ + 1));
  const float s2 = std::max({noise_var_, static_cast<float>(ssd_min) / n_pixels, static_cast<float>(lambda_max / 16.0)});
  const float inv_scale = 1.0f / (2.0f * s2);
  const float cutoff = 20.0f / inv_scale;  // exp(-20) adds nothing measurable
  float sum = 0.0f, sxx = 0.0f, sxy = 0.0f, syy = 0.0f;
  const SsdSurface& s = fine_;
#if TIPFLOW_EDGE_MOTION_AVX2
  if (cpu_has_avx2_fma()) {
    const cv::Vec4f m = likelihood_moments_avx2(s, best, ssd_min, inv_scale, cutoff);
    return {m[1] / m[0] + floor_var_, m[2] / m[0], m[2] / m[0], m[3] / m[0] + floor_var_};
  }
#endif
  for (int ey = s.centre.y - s.radius; ey <= s.centre.y + s.radius; ++ey) {
    for (int ex = s.centre.x - s.radius; ex <= s.centre.x + s.radius; ++ex) {
      const float excess = static_cast<float>(s.at(ex, ey) - ssd_min);
      if (excess > cutoff) continue;
      const float l = std::exp(-excess * inv_scale);
      const float ux = ex - best.x, uy = ey - best.y;
      sum += l;
      sxx += l * ux * ux;
      sxy += l * ux * uy;
      syy += l * uy * uy;
    }
  }
  return {sxx / sum + floor_var_, sxy / sum, sxy / sum, syy / sum + floor_var_};
}

BlockMatch BlockMatcher::match(const MatchImage& prev, const MatchImage& cur, int x, int y) {
  // The half-resolution pixel (x/2, y/2) sits at (x, y) or one px up-left of it; the fine search
  // around twice the coarse offset absorbs that.
  fine_.centre = {0, 0};
  if (coarse_.radius > 0) {
    fine_.centre = 2 * best_offset(coarse_, fill_ssd(prev.half, cur.half, x / 2, y / 2, r_, coarse_));
  }
  const cv::Point best = best_offset(fine_, fill_ssd(prev.full, cur.full, x, y, r_, fine_));
  const Refined e = refine(prev.full, cur.full, x, y, best);
  // e is where the cur patch sits in prev, so the motion prev -> cur is -e.
  return {-e.offset, second_moments(e.offset, fine_.at(best.x, best.y), e.lambda_max)};
}

}  // namespace tipflow::edge_motion
