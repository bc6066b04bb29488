// Edge motion + tip voter per 640x480 frame on one core, beside OpenCV's Canny
// alone on the same frames: rendered frames of a bottle turned by the hand with
// people walking behind. Paper mode (no gate, one candidate) and the robust
// per-frame configuration (gate, five candidates, sub-pixel maxima, radii to
// 64 px weighted by (r_s/r_1)^0.85, a prior around the predicted tip).
#include <tipflow/camera/hand_sweep.hpp>
#include <tipflow/camera/sim_renderer.hpp>
#include <tipflow/edge_motion/edge_motion.hpp>
#include <tipflow/tip_voter/calibration.hpp>
#include <tipflow/tip_voter/tip_voter.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <vector>

namespace tv = tipflow::tip_voter;
namespace em = tipflow::edge_motion;
namespace cam = tipflow::camera;

namespace {

// Thread CPU time: the machine is shared, and this thread's time is the one-core budget.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Frame {
  cv::Mat gray;
  Eigen::Isometry3d pose;
};

// Mean per-frame time over the sequence, for each step, in rounds that run every step in turn:
// a load change on the shared machine then hits the steps alike instead of one of them. The
// median over rounds of each.
std::vector<double> per_frame_ms(const std::vector<Frame>& frames, int rounds,
                                 const std::vector<std::function<void(std::size_t)>>& steps) {
  std::vector<std::vector<double>> ms(steps.size());
  for (int r = 0; r < rounds; ++r)
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const double t0 = thread_cpu_ms();
      for (std::size_t i = 1; i < frames.size(); ++i) steps[k](i);
      ms[k].push_back((thread_cpu_ms() - t0) / (frames.size() - 1));
    }
  std::vector<double> median;
  for (auto& m : ms) {
    std::nth_element(m.begin(), m.begin() + rounds / 2, m.end());
    median.push_back(m[rounds / 2]);
  }
  return median;
}

std::vector<tv::VotingEdge> voting(const em::Result& r) {
  std::vector<tv::VotingEdge> v;
  v.reserve(r.edges.size());
  for (const auto& e : r.edges) v.push_back({e.p.x, e.p.y, e.theta, e.weight});
  return v;
}

}  // namespace

int main() {
  cv::setNumThreads(1);
  cam::RenderConfig rc;
  rc.tool = "bottle";
  cam::SimRenderer renderer(rc);
  std::vector<Frame> frames;
  for (int i = 0; i < 40; ++i) {
    cam::RenderInput in;
    in.t = i / 13.3;
    in.T_cam_hand = cam::hand_sweep_pose(in.t);
    cv::Mat gray;
    cv::cvtColor(renderer.render(in).bgr, gray, cv::COLOR_BGR2GRAY);
    frames.push_back({gray, in.T_cam_hand});
  }
  const cv::Size size(640, 480);
  const em::Params ep;
  const em::EdgeMotion motion(ep);

  tv::Params paper;
  paper.top_k = 1;
  tv::TipVoter paper_voter(paper, size, tv::load_calibration(tv::default_calibration_file(), paper));
  tv::Params robust;
  robust.top_k = 5;
  robust.refine = true;
  robust.r_max = 64;
  tv::Calibration cal = tv::calibrate(robust);
  const auto radii = tv::scale_radii(robust);
  for (std::size_t s = 0; s < cal.n_s.size(); ++s) cal.n_s[s] *= std::pow(radii[s] / radii[0], 0.85);
  tv::TipVoter robust_voter(robust, size, cal);

  const int rounds = 7;
  cv::Mat canny_out;
  std::size_t edge_count = 0;
  auto canny_step = [&](std::size_t i) {
    cv::Canny(frames[i].gray, canny_out, ep.canny_low, ep.canny_high, ep.canny_aperture, ep.canny_l2_gradient);
  };
  auto paper_step = [&](std::size_t i) {
    const em::Result r = motion.process(frames[i - 1].gray, frames[i].gray);
    edge_count += r.edges.size();
    paper_voter.detect(voting(r));
  };
  auto robust_step = [&](std::size_t i) {
    const em::Gate gate{frames[i - 1].pose, frames[i].pose, rc.K};
    const em::Result r = motion.process(frames[i - 1].gray, frames[i].gray, &gate);
    const Eigen::Vector3d p = rc.K * (frames[i].pose * Eigen::Vector3d(0, 0, 0.21));
    tv::SpatialPrior prior;
    prior.u = p.x() / p.z();
    prior.v = p.y() / p.z();
    prior.radius = 40;
    prior.sigma = 10;
    robust_voter.detect(voting(r), &prior);
  };
  const std::vector<double> ms = per_frame_ms(frames, rounds, {canny_step, paper_step, robust_step});
  const double canny = ms[0], paper_ms = ms[1], robust_ms = ms[2];
  std::printf("640x480, %zu frames, one core, thread CPU time per frame (median of %d rounds)\n", frames.size() - 1,
              rounds);
  std::printf("mean edges per frame           %8.0f\n", static_cast<double>(edge_count) / (rounds * (frames.size() - 1)));
  std::printf("OpenCV Canny alone             %8.3f ms\n", canny);
  std::printf("paper: edge motion + voter     %8.3f ms  (%.0f frames/s, %.2fx Canny)\n", paper_ms, 1e3 / paper_ms,
              paper_ms / canny);
  std::printf("robust: gated motion + voter   %8.3f ms  (%.0f frames/s, %.2fx Canny; tipflow detect runs 3 passes)\n",
              robust_ms, 1e3 / robust_ms, robust_ms / canny);
  return 0;
}
