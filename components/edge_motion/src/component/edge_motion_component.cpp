// edge_motion: Canny edges of each frame with their motion since the previous
// frame and its significance (Kemp & Edsinger 2005, paper §3.1), optionally
// gated by the hand's own motion (tipflow's kinematic gate).
#include <memory>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "tipflow/edge_motion/edge_motion.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/framework/image.hpp"

namespace tipflow::edge_motion {
namespace {

}  // namespace

class EdgeMotionComponent : public Component {
 public:
  static void declare(Spec& s) {
    const Params d;
    s.doc("Canny edges with block-matched motion, a robust global affine motion and Mahalanobis weights (§3.1).");
    s.input<msg::Image>("image", "camera frames (grey or BGR)").sync("frame");
    s.input<msg::HandPose>("hand_pose", "T_cam_hand of each frame, for the kinematic gate").optional().sync("frame");
    s.output<msg::EdgeSet>("edges", "edges of each frame (the first frame's set is empty), with the frame's affine motion");
    s.param("gate", true, "weight edges by the kinematic gate when hand_pose is connected (tipflow; false = paper)");
    s.param("blur_sigma", d.blur_sigma, "Gaussian pre-blur [px]; 0 = off").at_least(0.0);
    s.param("canny_low", d.canny_low, "Canny low threshold [gradient magnitude]").at_least(0.0);
    s.param("canny_high", d.canny_high, "Canny high threshold [gradient magnitude]").at_least(0.0);
    s.param("canny_aperture", d.canny_aperture, "Sobel aperture: 3, 5 or 7").range(3, 7);
    s.param("canny_l2_gradient", d.canny_l2_gradient, "L2 (true) or L1 gradient magnitude");
    s.param("max_edges", d.max_edges, "edges kept per frame (even raster subsampling above)").at_least(1);
    s.param("patch_radius", d.patch_radius, "block-matching patch radius r, patch (2r+1)^2 [px]").range(1, 15);
    s.param("search_radius", d.search_radius, "block-matching search radius [px]").range(1, 40);
    s.param("coarse_search_radius", d.coarse_search_radius, "half-resolution search radius first; 0 = off").range(0, 20);
    s.param("match_noise_sigma", d.match_noise_sigma, "grey-level noise floor of the matching likelihood").at_least(0.0);
    s.param("cov_floor_sigma", d.cov_floor_sigma, "isotropic covariance floor [px]").at_least(0.0);
    s.param("affine_iterations", d.affine_iterations, "IRLS iterations of the affine fit").range(1, 200);
    s.param("huber_k", d.huber_k, "Huber constant [Mahalanobis]").at_least(0.0);
    s.param("tukey_c", d.tukey_c, "Tukey constant [Mahalanobis]").at_least(0.0);
    s.param("gate_reach", d.gate_reach, "gate: hand-attached points lie this close to the hand origin [m]").at_least(0.0);
    s.param("gate_sigma_px", d.gate_sigma_px, "gate: uncertainty of the predicted motion [px]").at_least(0.0);
  }

  void configure(const tipflow::Params& p, Context&) override {
    Params q;
    q.blur_sigma = p.get<double>("blur_sigma");
    q.canny_low = p.get<double>("canny_low");
    q.canny_high = p.get<double>("canny_high");
    q.canny_aperture = p.get<int>("canny_aperture");
    q.canny_l2_gradient = p.get<bool>("canny_l2_gradient");
    q.max_edges = p.get<int>("max_edges");
    q.patch_radius = p.get<int>("patch_radius");
    q.search_radius = p.get<int>("search_radius");
    q.coarse_search_radius = p.get<int>("coarse_search_radius");
    q.match_noise_sigma = p.get<double>("match_noise_sigma");
    q.cov_floor_sigma = p.get<double>("cov_floor_sigma");
    q.affine_iterations = p.get<int>("affine_iterations");
    q.huber_k = p.get<double>("huber_k");
    q.tukey_c = p.get<double>("tukey_c");
    q.gate_reach = p.get<double>("gate_reach");
    q.gate_sigma_px = p.get<double>("gate_sigma_px");
    if (q.canny_aperture % 2 == 0) throw std::runtime_error("canny_aperture must be 3, 5 or 7");
    if (q.canny_low > q.canny_high) throw std::runtime_error("canny_low is above canny_high");
    gate_ = p.get<bool>("gate");
    motion_ = std::make_unique<EdgeMotion>(q);
  }

  void process(Context& ctx) override {
    const auto image = ctx.input<msg::Image>("image");
    const auto pose = ctx.input<msg::HandPose>("hand_pose");
    cv::Mat gray;
    const cv::Mat view = image_view(*image);
    if (view.channels() == 3) cv::cvtColor(view, gray, cv::COLOR_BGR2GRAY);
    else gray = view;  // the message is immutable and held in prev_image_ below

    auto out = std::make_shared<msg::EdgeSet>();
    out->stamp(image->stamp());
    out->seq(image->seq());
    out->width(image->width());
    out->height(image->height());
    for (int e = 0; e < 9; ++e) out->K()[e] = image->K()[e];
    const double identity[6] = {1, 0, 0, 0, 1, 0};
    for (int e = 0; e < 6; ++e) out->affine()[e] = identity[e];
    if (!prev_gray_.empty() && prev_gray_.size() == gray.size()) measure(*out, gray, pose.get());
    ctx.publish<msg::EdgeSet>("edges", std::move(out));
    prev_gray_ = gray;
    prev_image_ = image;
    prev_pose_ = pose;
  }

 private:
  void measure(msg::EdgeSet& out, const cv::Mat& gray, const msg::HandPose* pose) {
    Gate g;
    const bool use_gate = gate_ && pose && prev_pose_;
    if (use_gate) {
      g.T_cam_hand_prev = hand_pose(*prev_pose_);
      g.T_cam_hand_cur = hand_pose(*pose);
      for (int e = 0; e < 9; ++e) g.K(e / 3, e % 3) = out.K()[e];
    }
    const Result r = motion_->process(prev_gray_, gray, use_gate ? &g : nullptr);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j) out.affine()[3 * i + j] = r.affine(i, j);
    out.edges().reserve(r.edges.size());
    for (const MotionEdge& e : r.edges) {
      msg::Edge m;
      m.x(e.p.x);
      m.y(e.p.y);
      m.theta(e.theta);
      m.weight(e.weight);
      m.dx(e.d.x);
      m.dy(e.d.y);
      m.cov({e.cov(0, 0), e.cov(0, 1), e.cov(1, 1)});
      out.edges().push_back(m);
    }
  }

  bool gate_ = true;
  std::unique_ptr<EdgeMotion> motion_;
  cv::Mat prev_gray_;
  std::shared_ptr<const msg::Image> prev_image_;
  std::shared_ptr<const msg::HandPose> prev_pose_;
};

}  // namespace tipflow::edge_motion

TIPFLOW_COMPONENT(tipflow::edge_motion::EdgeMotionComponent, "edge_motion")
