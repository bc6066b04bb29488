// Median time per frame of the edge-motion step on a 640x480 textured pair, on one core, beside
// OpenCV's Canny alone on the same frame.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "synthetic_frames.hpp"
#include "tipflow/edge_motion/edge_motion.hpp"

namespace em = tipflow::edge_motion;
using tipflow::edge_motion::testing::textured_frame;

namespace {

// Thread CPU time rather than wall time: the build machine is shared, and CPU time of this thread
// is what the one-core budget is about.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median_ms(int runs, const std::function<void()>& step) {
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const double t0 = thread_cpu_ms();
    step();
    ms.push_back(thread_cpu_ms() - t0);
  }
  std::nth_element(ms.begin(), ms.begin() + runs / 2, ms.end());
  return ms[runs / 2];
}

}  // namespace

int main() {
  cv::setNumThreads(1);
  const cv::Size size(640, 480);
  const cv::Mat prev = textured_frame(size, 7);
  cv::Mat cur = em::testing::warped(prev, cv::Matx23d(1, 0, 2.4, 0, 1, -1.3));
  // An independently moving square, as a person behind the tool would be.
  prev(cv::Rect(300, 200, 80, 80)).copyTo(cur(cv::Rect(306, 196, 80, 80)));

  em::Gate gate;
  gate.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  gate.T_cam_hand_prev.translation() << 0.0, 0.05, 0.55;
  gate.T_cam_hand_cur = gate.T_cam_hand_prev * Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitY());
  gate.T_cam_hand_cur.translation() += Eigen::Vector3d(0.004, 0.0, 0.0);

  const em::Params params;
  const em::EdgeMotion motion(params);
  const int runs = 200;
  cv::Mat edges;
  const double canny = median_ms(runs, [&] {
    cv::Canny(cur, edges, params.canny_low, params.canny_high, params.canny_aperture, params.canny_l2_gradient);
  });
  em::Result result;
  const double plain = median_ms(runs, [&] { result = motion.process(prev, cur); });
  const double gated = median_ms(runs, [&] { result = motion.process(prev, cur, &gate); });
  em::Params coarse_params = params;
  coarse_params.coarse_search_radius = 6;
  coarse_params.search_radius = 3;
  const em::EdgeMotion coarse(coarse_params);
  em::Result coarse_result;
  const double two_level = median_ms(runs, [&] { coarse_result = coarse.process(prev, cur); });

  std::printf("frame 640x480, one core, median thread CPU time of %d runs\n", runs);
  std::printf("canny edges detected %d, matched %zu (max_edges %d), affine inliers %d\n", result.edges_detected,
              result.edges.size(), params.max_edges, result.inliers);
  std::printf("opencv Canny alone      %7.3f ms\n", canny);
  std::printf("edge motion, no gate    %7.3f ms  (%.2fx Canny)\n", plain, plain / canny);
  std::printf("edge motion, with gate  %7.3f ms  (%.2fx Canny)\n", gated, gated / canny);
  std::printf("coarse-to-fine (+-12 px), no gate %7.3f ms  (%.2fx Canny)\n", two_level, two_level / canny);
  return 0;
}
