// Median time of TipVoter::detect on a 640x480 frame for 1000 / 3000 / 10000 edges,
// scattered over the whole image (worst case) and clustered in a 200x200 region.
// Times are this thread's CPU time, so a loaded shared machine does not inflate them.
// A second table compares eq 8's blur by cv::sepFilter2D (what the library uses) with a
// plain hand-written separable loop, over full planes of every scale.
#include <tipflow/tip_voter/tip_voter.hpp>

#include "synthetic_edges.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <random>

#include <time.h>

namespace tv = tipflow::tip_voter;

namespace {

struct Timing {
  double accumulate_ms, search_ms, total_ms;
};

double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Timing measure(tv::TipVoter& voter, const std::vector<std::vector<tv::VotingEdge>>& frames, int repeats) {
  std::vector<double> acc, search, total;
  for (int i = 0; i < repeats; ++i) {
    const auto& edges = frames[i % frames.size()];
    const double t0 = cpu_ms();
    voter.accumulate(edges);
    const double t1 = cpu_ms();
    voter.find_candidates();
    const double t2 = cpu_ms();
    acc.push_back(t1 - t0);
    search.push_back(t2 - t1);
    total.push_back(t2 - t0);
  }
  return {median(acc), median(search), median(total)};
}

// Zero-border separable FIR: rows into tmp, then columns into dst, inner loops over x.
void hand_blur(const cv::Mat1f& src, cv::Mat1f& tmp, cv::Mat1f& dst, const std::vector<float>& k) {
  const int h = static_cast<int>(k.size() / 2);
  for (int y = 0; y < src.rows; ++y) {
    const float* in = src.ptr<float>(y);
    float* out = tmp.ptr<float>(y);
    std::fill(out, out + src.cols, 0.0f);
    for (int i = -h; i <= h; ++i) {
      const float w = k[i + h];
      for (int x = std::max(0, -i); x < std::min(src.cols, src.cols - i); ++x) out[x] += w * in[x + i];
    }
  }
  for (int y = 0; y < src.rows; ++y) {
    float* out = dst.ptr<float>(y);
    std::fill(out, out + src.cols, 0.0f);
    for (int i = -h; i <= h; ++i) {
      if (y + i < 0 || y + i >= src.rows) continue;
      const float* in = tmp.ptr<float>(y + i);
      const float w = k[i + h];
      for (int x = 0; x < src.cols; ++x) out[x] += w * in[x];
    }
  }
}

void compare_blur(const tv::TipVoter& voter) {
  const std::vector<float> k{0.054f, 0.242f, 0.399f, 0.242f, 0.054f};
  const cv::Mat1f kernel(1, 5, const_cast<float*>(k.data()));
  double opencv_ms = 0.0, hand_ms = 0.0;
  for (int s = 0; s < voter.plane_count(); ++s) {
    const cv::Size size = voter.plane(s).size();
    cv::Mat1f src(size), tmp(size), a(size), b(size);
    cv::randu(src, 0.0f, 1.0f);
    std::vector<double> t_cv, t_hand;
    for (int i = 0; i < 200; ++i) {
      const double t0 = cpu_ms();
      cv::sepFilter2D(src, a, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
      const double t1 = cpu_ms();
      hand_blur(src, tmp, b, k);
      const double t2 = cpu_ms();
      t_cv.push_back(t1 - t0);
      t_hand.push_back(t2 - t1);
    }
    if (cv::norm(a, b, cv::NORM_INF) > 1e-4) std::printf("plane %d: the two blurs disagree\n", s);
    opencv_ms += median(t_cv);
    hand_ms += median(t_hand);
  }
  std::printf("\nblur of all %d full planes (5 taps): cv::sepFilter2D %.3f ms, hand loop %.3f ms\n",
              voter.plane_count(), opencv_ms, hand_ms);
}

}  // namespace

int main() {
  const cv::Size size(640, 480);
  tv::Params params;
  tv::TipVoter voter(params, size, tv::load_calibration(tv::default_calibration_file(), params));
  std::printf("planes %d, r %.1f..%.1f px, bins:", voter.plane_count(), params.r_min, params.r_max);
  for (int s = 0; s < voter.plane_count(); ++s) std::printf(" %d", voter.bin_length(s));
  std::printf("\n%-10s %7s %14s %12s %14s\n", "layout", "edges", "vote+blur ms", "search ms", "total CPU ms");
  std::mt19937 rng(7);
  for (const bool clustered : {false, true}) {
    for (const int n : {1000, 3000, 10000}) {
      std::vector<std::vector<tv::VotingEdge>> frames;
      for (int f = 0; f < 8; ++f) {
        auto edges = tv::testing::random_edges(rng, n, clustered ? 200 : size.width, clustered ? 200 : size.height);
        if (clustered)
          for (auto& e : edges) e.x += 220.0f, e.y += 140.0f;
        frames.push_back(std::move(edges));
      }
      measure(voter, frames, 20);
      const Timing t = measure(voter, frames, 300);
      std::printf("%-10s %7d %14.3f %12.3f %14.3f\n", clustered ? "clustered" : "scattered", n, t.accumulate_ms,
                  t.search_ms, t.total_ms);
    }
  }
  compare_blur(voter);
  return 0;
}
