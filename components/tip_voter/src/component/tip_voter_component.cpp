// tip_voter: the multi-scale tip detector of paper §4 (eq 3-9) behind the
// detector ports that edge_max_detector shares.
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "detector_ports.hpp"
#include "tipflow/framework/image.hpp"
#include "tipflow/tip_voter/calibration.hpp"
#include "tipflow/tip_voter/tip_voter.hpp"

namespace tipflow::tip_voter {
namespace {

namespace fs = std::filesystem;

// The repository's default calibration: the source tree's file (compiled in),
// else the one installed beside the executable (share/tipflow).
std::string find_default_calibration() {
  std::vector<fs::path> places{default_calibration_file()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) places.push_back(exe.parent_path().parent_path() / "share/tipflow/default_calibration.yaml");
  for (const auto& p : places)
    if (fs::exists(p, ec)) return p.string();
  throw std::runtime_error("the default voter calibration is in none of: " + places.front().string() + ", " +
                           places.back().string() + " (give parameter 'calibration', or run tipflow calibrate-voter)");
}

}  // namespace

class TipVoterComponent : public Component {
 public:
  static void declare(Spec& s) {
    const Params d;
    s.doc("Multi-scale tip detector (paper §4): edges vote for circle centres at every scale r_s.");
    detector_ports::declare_ports(s);
    s.output<msg::Image>("planes", "Figure 4: the scale-space planes as a mosaic (published only when connected)");
    s.param("r_min", d.r_min, "smallest tip radius r_1 [px] (eq 3)").at_least(0.5);
    s.param("r_max", d.r_max, "largest tip radius r_c [px] (eq 3)").at_least(0.5);
    s.param("c", d.c, "number of planes; 0 = from ratio (eq 5)").range(0, 64);
    s.param("ratio", d.ratio, "desired r_{s+1}/r_s when c = 0 (eq 5)").at_least(1.01);
    s.param("beta", d.beta, "bin length factor of l_s").at_least(0.01);
    s.param("blur_sigma", d.blur_sigma, "Gaussian low-pass of eq 8 [bins]; 0 = none").at_least(0.0);
    s.param("blur_truncation", d.blur_truncation, "FIR half-width [sigmas]").at_least(0.5);
    s.param("top_k", 1, "candidates reported, best first (1 = the paper's single tip)").range(1, 100);
    s.param("nms_radius", d.nms_radius, "candidates closer than this to a better one are dropped [px]").at_least(0.0);
    s.param("min_score", d.min_score, "candidates must score above this").at_least(0.0);
    s.param("refine", false, "sub-pixel, sub-scale quadratic refinement of each maximum (tipflow; false = paper)");
    s.param("scale_exponent", 0.0,
            "tipflow: plane s's response times (r_s/r_1)^exponent, against the pull of small bright fragments "
            "toward r_min; 0 = paper")
        .range(-2.0, 2.0);
    s.param("calibration", "", "n_theta/n_s file (eq 9); empty: the repository default, recomputed if made for other radii");
    s.param("planes_per_plane", true, "planes output: normalise each plane by its own maximum");
    detector_ports::declare_prior_params(s);
  }

  void configure(const tipflow::Params& p, Context& ctx) override {
    params_.r_min = p.get<double>("r_min");
    params_.r_max = p.get<double>("r_max");
    params_.c = p.get<int>("c");
    params_.ratio = p.get<double>("ratio");
    params_.beta = p.get<double>("beta");
    params_.blur_sigma = p.get<double>("blur_sigma");
    params_.blur_truncation = p.get<double>("blur_truncation");
    params_.top_k = p.get<int>("top_k");
    params_.nms_radius = p.get<double>("nms_radius");
    params_.min_score = p.get<double>("min_score");
    params_.refine = p.get<bool>("refine");
    validate(params_);
    calibration_ = load(p.get<std::string>("calibration"), ctx);
    apply_scale_exponent(p.get<double>("scale_exponent"));
    prior_ = detector_ports::PriorSettings::from(p);
    per_plane_ = p.get<bool>("planes_per_plane");
  }

  void process(Context& ctx) override {
    const auto set = ctx.input<msg::EdgeSet>("edges");
    const cv::Size size(static_cast<int>(set->width()), static_cast<int>(set->height()));
    if (size.width <= 0 || size.height <= 0) throw std::runtime_error("edge set has an empty image size");
    if (!voter_) voter_ = std::make_unique<TipVoter>(params_, size, calibration_);
    const auto edges = detector_ports::voting_edges(*set);
    const auto prior = detector_ports::prior_from(*set, ctx.input<msg::HandPose>("pose").get(),
                                                  ctx.input<msg::TipEstimate>("estimate").get(), prior_);
    std::vector<Candidate> cands = voter_->detect(edges, size, prior ? &*prior : nullptr);
    detector_ports::prefer_distal(cands, *set, ctx.input<msg::HandPose>("pose").get(), prior_.distal_exponent);
    ctx.publish("detection", detector_ports::detection_message(*set, cands));
    if (ctx.connected("planes")) publish_planes(ctx, *set);
  }

 private:
  Calibration load(const std::string& path, Context& ctx) const {
    if (!path.empty()) return load_calibration(path, params_);
    const std::string def = find_default_calibration();
    Calibration cal = load_calibration(def);
    if (same_voting_geometry(cal.params, params_)) return cal;
    ctx.info("the default calibration was made for other radii or blur; calibrating for these (section 4.1)");
    return calibrate(params_, calibration_settings_for(params_));
  }

  // Folds the exponent into n_s (eq 9), so that voting stays one multiply per vote.
  void apply_scale_exponent(double exponent) {
    if (exponent == 0.0) return;
    const std::vector<double> r = scale_radii(params_);
    for (std::size_t s = 0; s < calibration_.n_s.size() && s < r.size(); ++s)
      calibration_.n_s[s] *= std::pow(r[s] / r.front(), exponent);
  }

  void publish_planes(Context& ctx, const msg::EdgeSet& set) {
    auto m = std::make_shared<msg::Image>();
    fill_image(*m, voter_->render_planes(per_plane_));
    m->stamp(set.stamp());
    m->seq(set.seq());
    ctx.publish<msg::Image>("planes", std::move(m));
  }

  Params params_;
  Calibration calibration_;
  detector_ports::PriorSettings prior_;
  bool per_plane_ = true;
  std::unique_ptr<TipVoter> voter_;
};

}  // namespace tipflow::tip_voter

TIPFLOW_COMPONENT(tipflow::tip_voter::TipVoterComponent, "tip_voter")
