// estimator: the MAP tool-tip estimate of paper §3.2 (eq 1-2) from tip
// detections paired with the hand pose of the same frame.
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "tipflow/estimator/estimate_file.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/estimator/robot_body.hpp"
#include "tipflow/estimator/rim.hpp"
#include "tipflow/estimator/tool_end.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/sequence_io/estimate.hpp"

namespace tipflow::estimator {
namespace {

Observation observation(const msg::TipDetection& d, const msg::HandPose& p) {
  Observation o;
  o.T_cam_hand = hand_pose(p);
  for (const auto& c : d.candidates()) o.candidates.push_back(Candidate{c.u(), c.v(), c.scale(), c.score()});
  return o;
}

std::string joined(const std::vector<std::string>& texts) {
  std::string s;
  for (const auto& t : texts) s += (s.empty() ? "" : "; ") + t;
  return s;
}

msg::TipEstimate message(const Estimate& e, std::int64_t stamp) {
  msg::TipEstimate m;
  m.stamp(make_time(stamp));
  for (int i = 0; i < 3; ++i) m.tip_hand()[i] = e.tip_hand[i];
  for (int k = 0; k < 9; ++k) m.covariance()[k] = e.covariance(k / 3, k % 3);
  m.detections_used(e.detections_used);
  m.detections_total(e.detections_total);
  m.reprojection_rms_px(e.reprojection_rms_px);
  m.valid(true);
  m.note(joined(e.warnings));
  return m;
}

}  // namespace

class EstimatorComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("MAP estimate of the tool tip in the hand frame (paper §3.2, eq 1-2) from detections and hand poses.");
    s.input<msg::TipDetection>("detection", "2D tip candidates of a frame, best first").sync("frame");
    s.input<msg::HandPose>("hand_pose", "T_cam_hand of the same frame").sync("frame");
    s.input<msg::EdgeSet>("edges",
                          "tipflow, batch: the motion-weighted edges of the same frame, for the tool-end correction")
        .optional()
        .sync("frame");
    s.input<msg::TipDetection>("detection_alt",
                               "tipflow, batch: a second detector's candidates of the same frame (e.g. edge-max); its "
                               "estimate replaces the main one when clearly more distal (alt_margin)")
        .optional()
        .sync("frame");
    s.output<msg::TipEstimate>("estimate", "tip in {H}; valid = false with the reason in note if none");
    s.param("mode", "batch", "batch: estimate once after `samples` frames; online: re-estimate every publish_every")
        .one_of({"batch", "online"});
    s.param("samples", 200, "batch: frames collected before the estimate (paper: about 200)").at_least(1);
    s.param("publish_every", 10, "online: frames between re-estimates").at_least(1);
    s.param("passes", 1,
            "batch: estimates, each from its own `samples` frames (the paper: 1). tipflow: with the estimate "
            "connected back to the detectors, each later batch is of detections made near the tip the last one "
            "predicts (estimate-guided re-detection, as the behaviour's `sweeps`)")
        .range(1, 10);
    s.param("sigma_t", 3.0, "sigma_t of N_t, detection noise [px] (eq 1)").range(1e-3, 1e4);
    s.param("sigma_f", -1.0, "sigma_f of N_f, false detections [px] (eq 1); < 0: max(width, height) / 2");
    s.param("m", 0.3, "mixing parameter m, probability of a false detection (eq 1)").range(1e-6, 1.0 - 1e-6);
    s.param("max_distance", 1.0, "prior support: tip at most this far from the hand [m] (eq 2)").range(1e-3, 100.0);
    s.param("max_candidates", 5, "candidates used per frame").at_least(1);
    s.param("min_detections", 5, "frames with detections needed for an estimate").at_least(2);
    s.param("robot_yaml", "", "robot file whose hand-frame body volumes join the prior (eq 2); empty: none");
    s.param("K", std::vector<double>{525, 0, 319.5, 0, 525, 239.5, 0, 0, 1}, "camera intrinsics, row-major [px]");
    s.param("width", 640, "image width [px]").at_least(1);
    s.param("height", 480, "image height [px]").at_least(1);
    s.param("out", "", "also write each estimate as an estimate YAML here (spec format); empty: no file");
    s.param("end_correction", 0.0,
            "batch, with edges: move the multi-scale voter's disc centre onto the tool's axis line and along it, "
            "this many times the outline's extent beyond it (tip radii where unseen), to its end (tool_end.hpp); "
            "0 = off")
        .range(0.0, 3.0);
    s.param("end_fit", true,
            "batch, with end_correction: then refine the end from every frame's edges at once, with a flat end "
            "face's reach and the axis's tilt toward the camera (tool_end.hpp, fit_end)");
    s.param("end_rim", true,
            "batch, with end_correction: when the edges show no axis along the tool (a broad end whose rim outvotes "
            "its sides, as a cup's), move to the centre of the end's rim instead, a circle fitted in the hand frame "
            "(rim.hpp)");
    s.param("rim_radii", std::vector<double>{0.01, 0.02, 0.04, 0.08},
            "batch, with end_rim: radii [m] the rim is also fitted from, besides the voter's first candidates' "
            "(each start covers 0.6-1.4 times its radius; the best fit wins)");
    s.param("axis_radii", EndOptions{}.axis_radii,
            "batch, with end_correction: wider windows [m] the tool's axis is looked for through when the voter's "
            "disc, and narrower ones, show none along the tool (a live voter's radius at r_min sees only a broad "
            "end's rim; tool_end.hpp)");
    s.param("alt_margin", kDistalMargin, "batch: the second detector's estimate wins when this much farther from the hand [m]")
        .at_least(0.0);
  }

  static std::vector<double> positive_radii(const Params& p, const char* name) {
    auto radii = p.get<std::vector<double>>(name);
    for (const double r : radii)
      if (!(r > 0)) throw std::invalid_argument(std::string(name) + ": every radius must be positive [m]");
    return radii;
  }

  void configure(const Params& p, Context& ctx) override {
    const Camera camera = read_camera(p);
    const Config config = read_config(p, ctx);
    validate(camera, config);
    online_ = p.get<std::string>("mode") == "online";
    samples_ = p.get<std::size_t>("samples");
    min_detections_ = static_cast<std::size_t>(config.min_detections);
    every_ = p.get<std::size_t>("publish_every");
    passes_ = p.get<int>("passes");
    out_ = p.get<std::string>("out");
    alt_margin_ = p.get<double>("alt_margin");
    end_.factor = p.get<double>("end_correction");
    end_.fit = p.get<bool>("end_fit");
    end_.rim = p.get<bool>("end_rim");
    end_.rim_radii = positive_radii(p, "rim_radii");
    end_.axis_radii = positive_radii(p, "axis_radii");
    camera_ = camera;
    config_ = config;
    if (online_) tracker_ = std::make_unique<OnlineEstimator>(camera, config, static_cast<int>(every_));
  }

  void process(Context& ctx) override {
    if (done_) return;
    Observation o = observation(*ctx.input<msg::TipDetection>("detection"), *ctx.input<msg::HandPose>("hand_pose"));
    last_stamp_ = ctx.input<msg::TipDetection>("detection")->stamp().nanosec();
    if (online_) return add_online(std::move(o), ctx);
    if (const auto alt = ctx.input<msg::TipDetection>("detection_alt"))
      batch_alt_.push_back(observation(*alt, *ctx.input<msg::HandPose>("hand_pose")));
    if (const auto edges = ctx.input<msg::EdgeSet>("edges"); edges && end_.factor > 0) {
      EdgeFrame f;
      f.T_cam_hand = o.T_cam_hand;
      f.edges.reserve(edges->edges().size());
      for (const auto& m : edges->edges()) f.edges.push_back({m.x(), m.y(), m.theta(), m.weight()});
      edge_frames_.push_back(std::move(f));
    }
    batch_.push_back(std::move(o));
    if (batch_.size() < samples_) return;
    estimate_batch(ctx, true);
    if (++pass_ >= passes_) {
      done_ = true;
      return;
    }
    ctx.info("pass " + std::to_string(pass_) + " of " + std::to_string(passes_) + " estimated; collecting " +
             std::to_string(samples_) + " more frames for the next");
    batch_.clear();
    batch_alt_.clear();
    edge_frames_.clear();
  }

  // A batch cut short keeps what it has: estimate from it if it can.
  void stop(Context& ctx) override {
    if (online_ && tracker_->size() >= min_detections_ && tracker_->size() % every_ != 0) {
      if (const auto e = tracker_->refit()) finish(*e, ctx, false);
    } else if (!online_ && !done_ && batch_.size() >= min_detections_) {
      estimate_batch(ctx, false);
    }
  }

 private:
  static Camera read_camera(const Params& p) {
    const auto k = p.get<std::vector<double>>("K");
    if (k.size() != 9) throw std::runtime_error("parameter 'K' needs 9 numbers, has " + std::to_string(k.size()));
    Camera c;
    for (int e = 0; e < 9; ++e) c.K(e / 3, e % 3) = k[e];
    c.width = p.get<int>("width");
    c.height = p.get<int>("height");
    return c;
  }

  static Config read_config(const Params& p, Context& ctx) {
    Config c;
    c.sigma_t_px = p.get<double>("sigma_t");
    c.sigma_f_px = p.get<double>("sigma_f");
    c.false_detection_prob = p.get<double>("m");
    c.max_distance_from_hand = p.get<double>("max_distance");
    c.max_candidates_per_frame = p.get<int>("max_candidates");
    c.min_detections = p.get<int>("min_detections");
    if (const auto robot = p.get<std::string>("robot_yaml"); !robot.empty()) {
      const RobotBody body = read_robot_body(robot);
      c.body = body.hand;
      if (!body.skipped.empty())
        ctx.info("body volumes not in the hand frame are left out of the prior: " + joined(body.skipped));
    }
    return c;
  }

  void add_online(Observation o, Context& ctx) {
    const std::size_t before = tracker_->size();
    tracker_->add(std::move(o));
    if ((before + 1) % every_ != 0) return;
    if (const auto e = tracker_->current(); e && tracker_->last_error().empty()) finish(*e, ctx, true);
    else ctx.info("no estimate yet from " + std::to_string(tracker_->size()) + " frames: " + tracker_->last_error());
  }

  // The paper assumes the tip is the most distal moving part. A sharp tip is a
  // poor disc for the multi-scale voter, which then finds the tool's handle;
  // the edge with the most significant motion (edge-max) finds the blade's
  // end. With a second detector connected, both are estimated and the second
  // is kept when it lies clearly farther from the hand, out along the same
  // tool (farther_along_same_tool), and not only deeper along the first's
  // lines of sight (only_deeper_along_sight; tipflow detect does the same).
  std::optional<Estimate> alternative(const std::optional<Estimate>& main, Context& ctx) const {
    if (batch_alt_.size() < min_detections_) return std::nullopt;
    try {
      Estimate alt = estimate_tip(camera_, batch_alt_, config_);
      if (main && !farther_along_same_tool(alt, *main, alt_margin_)) return std::nullopt;
      // Farther only along the main estimate's lines of sight: the same
      // place at another depth, no farther end (only_deeper_along_sight).
      if (main) {
        std::vector<Eigen::Isometry3d> poses;
        for (const Observation& o : batch_alt_) poses.push_back(o.T_cam_hand);
        if (double sight = 0; only_deeper_along_sight(poses, alt.tip_hand, main->tip_hand, &sight)) {
          std::ostringstream why;
          why << "the second detector's estimate (" << alt.tip_hand.transpose() << ") lies "
              << std::lround(1000 * (alt.tip_hand - main->tip_hand).norm()) << " mm from the first's, "
              << std::lround(sight) << " deg from its line of sight: the same place at another depth; not used";
          ctx.info(why.str());
          return std::nullopt;
        }
      }
      std::ostringstream why;
      why << "the second detector's estimate (" << alt.tip_hand.transpose() << ") is "
          << (main ? "the more distal; using it" : "the only one; using it");
      alt.warnings.push_back(why.str());  // finish() reports it with the estimate
      return alt;
    } catch (const EstimatorError& e) {
      ctx.info(std::string("no estimate from the second detector: ") + e.what());
      return std::nullopt;
    }
  }

  void estimate_batch(Context& ctx, bool publish) {
    std::optional<Estimate> main;
    std::string main_error;
    try {
      main = estimate_tip(camera_, batch_, config_);
    } catch (const EstimatorError& e) {
      main_error = e.what();
    }
    if (auto alt = alternative(main, ctx)) {
      main = std::move(alt);  // edge-max's points lie on the tool's outline, not inside its end
    } else if (main && !edge_frames_.empty()) {
      std::string why;
      // The live voter's scale may be no guide (its first candidates at
      // r_min): the rim is also tried from each of rim_radii.
      EndOptions options = end_;
      options.rim_radii.insert(options.rim_radii.begin(), first_candidate_radius(camera_, batch_, main->tip_hand));
      if (const auto end = correct_end(camera_, edge_frames_, *main, options, &why)) {
        main->tip_hand = end->to;
        main->warnings.push_back("tool end: " + end->note);
      } else {
        ctx.info("no tool-end correction: " + why);
      }
    }
    try {
      if (!main) throw EstimatorError(main_error);
      finish(*main, ctx, publish);
    } catch (const EstimatorError& e) {
      ctx.warn(std::string("no estimate from ") + std::to_string(batch_.size()) + " frames: " + e.what());
      if (!publish) return;
      msg::TipEstimate m;
      m.stamp(make_time(last_stamp_));
      m.valid(false);
      m.note(e.what());
      ctx.publish("estimate", std::move(m));
    }
  }

  void finish(const Estimate& e, Context& ctx, bool publish) {
    for (const auto& w : e.warnings) ctx.warn(w);
    if (publish) ctx.publish("estimate", message(e, last_stamp_));
    if (out_.empty()) return;
    sequence_io::write_estimate(out_, to_estimate_file(e));
  }

  Camera camera_;
  Config config_;
  bool online_ = false, done_ = false;
  std::size_t samples_ = 200, min_detections_ = 5, every_ = 10;
  int passes_ = 1, pass_ = 0;  // batch passes asked for, and done
  std::string out_;
  std::vector<Observation> batch_, batch_alt_;
  double alt_margin_ = kDistalMargin;
  EndOptions end_;  // from the end_* and rim_radii params; factor 0: no move to the tool's end
  std::vector<EdgeFrame> edge_frames_;
  std::unique_ptr<OnlineEstimator> tracker_;
  std::int64_t last_stamp_ = 0;
};

}  // namespace tipflow::estimator

TIPFLOW_COMPONENT(tipflow::estimator::EstimatorComponent, "estimator")
