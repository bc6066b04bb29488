// 2D tip detection on a recorded sequence (default: the shared brush sample): edges and
// motion from tipflow_edge_motion, then the multi-scale voter and the edge-max baseline,
// each compared with the labelled tip of every frame (the 2D part of paper Figure 8).
// Then estimate-guided re-detection: both again with a SpatialPrior (hard disc of 30 px)
// around the tip predicted from the sequence's 3D tip in the hand frame, as a converged
// estimator would supply it.
#include <tipflow/edge_max/edge_max.hpp>
#include <tipflow/edge_motion/edge_motion.hpp>
#include <tipflow/sequence_io/sequence.hpp>
#include <tipflow/tip_voter/tip_voter.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace tv = tipflow::tip_voter;

namespace {

struct Errors {
  std::vector<double> px;
  std::vector<double> scale_ratio;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

double fraction_within(const std::vector<double>& v, double limit) {
  return v.empty() ? NAN : static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; })) / v.size();
}

void print(const char* name, const Errors& e) {
  std::printf("%-22s frames %3zu  mean %6.2f px  median %6.2f px  within 5 px %5.1f %%", name, e.px.size(), mean(e.px),
              median(e.px), 100.0 * fraction_within(e.px, 5.0));
  if (!e.scale_ratio.empty()) std::printf("  median scale / truth radius %.2f", median(e.scale_ratio));
  std::printf("\n");
}

Eigen::Isometry3d isometry(const Eigen::Matrix4d& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = m;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "/work/shared/samples/brush-320x240";
  tipflow::sequence_io::ReadOptions options;
  options.load_truth = true;
  const auto seq = tipflow::sequence_io::read_sequence(dir, options);
  const cv::Size size(seq.camera.width, seq.camera.height);
  tv::Params paper;
  const tv::Calibration cal = tv::load_calibration(tv::default_calibration_file(), paper);
  tv::Params refined = paper;
  refined.refine = true;
  tv::TipVoter voter(paper, size, cal), refined_voter(refined, size, cal);
  tipflow::edge_max::EdgeMaxDetector edge_max;
  tipflow::edge_motion::EdgeMotion motion;
  Errors voter_errors, refined_errors, edge_max_errors, voter_prior_errors, edge_max_prior_errors;
  std::vector<tv::VotingEdge> edges;
  cv::Mat prev, cur;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    cv::Mat image = seq.load_image(i);
    if (image.channels() == 3) cv::cvtColor(image, cur, cv::COLOR_BGR2GRAY);
    else cur = image.clone();
    if (i > 0 && seq.frames[i].truth_tip_px) {
      tipflow::edge_motion::Gate gate{isometry(seq.frames[i - 1].T_cam_hand), isometry(seq.frames[i].T_cam_hand),
                                      seq.camera.K};
      const auto result = motion.process(prev, cur, &gate);
      edges.clear();
      for (const auto& e : result.edges) edges.push_back({e.p.x, e.p.y, e.theta, e.weight});
      const Eigen::Vector2d truth = *seq.frames[i].truth_tip_px;
      auto score = [&](const std::vector<tv::Candidate>& c, Errors& errors) {
        if (c.empty()) return;
        errors.px.push_back(std::hypot(c[0].u - truth.x(), c[0].v - truth.y()));
        if (c[0].scale > 0.0 && seq.frames[i].truth_tip_radius_px)
          errors.scale_ratio.push_back(c[0].scale / *seq.frames[i].truth_tip_radius_px);
      };
      score(voter.detect(edges), voter_errors);
      score(refined_voter.detect(edges), refined_errors);
      score(edge_max.detect(edges), edge_max_errors);
      if (seq.truth.tip_hand) {
        const Eigen::Vector4d tip(seq.truth.tip_hand->x(), seq.truth.tip_hand->y(), seq.truth.tip_hand->z(), 1.0);
        const Eigen::Vector3d p = seq.camera.K * (seq.frames[i].T_cam_hand * tip).head<3>();
        tv::SpatialPrior prior;
        prior.u = p.x() / p.z();
        prior.v = p.y() / p.z();
        prior.radius = 30.0;
        score(voter.detect(edges, &prior), voter_prior_errors);
        score(edge_max.detect(edges, &prior), edge_max_prior_errors);
      }
    }
    std::swap(prev, cur);
  }
  std::printf("sequence %s: %zu frames, %dx%d\n", dir.c_str(), seq.frames.size(), size.width, size.height);
  print("multi-scale (paper)", voter_errors);
  print("multi-scale (refine)", refined_errors);
  print("edge max (2005)", edge_max_errors);
  if (!voter_prior_errors.px.empty()) {
    print("multi-scale + prior", voter_prior_errors);
    print("edge max + prior", edge_max_prior_errors);
  }
  return 0;
}
