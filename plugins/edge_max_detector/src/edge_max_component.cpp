// edge_max_detector: the 2005 baseline (the edge with the most significant
// motion) behind the same ports as tip_voter, so a graph swaps them in one line.
#include <memory>
#include <stdexcept>

#include "detector_ports.hpp"
#include "tipflow/edge_max/edge_max.hpp"

namespace tipflow::edge_max {

class EdgeMaxComponent : public Component {
 public:
  static void declare(Spec& s) {
    const Params d;
    s.doc("Kemp & Edsinger 2005 baseline: the tip is the edge with the most significant motion (no scale).");
    detector_ports::declare_ports(s);
    s.param("top_k", d.top_k, "candidates reported, best first").range(1, 100);
    s.param("nms_radius", d.nms_radius, "candidates closer than this to a better one are dropped [px]").at_least(0.0);
    s.param("min_score", d.min_score, "candidates must score above this").at_least(0.0);
    detector_ports::declare_prior_params(s);
  }

  void configure(const tipflow::Params& p, Context&) override {
    Params q;
    q.top_k = p.get<int>("top_k");
    q.nms_radius = p.get<double>("nms_radius");
    q.min_score = p.get<double>("min_score");
    detector_ = std::make_unique<EdgeMaxDetector>(q);
    prior_ = detector_ports::PriorSettings::from(p);
  }

  void process(Context& ctx) override {
    const auto set = ctx.input<msg::EdgeSet>("edges");
    const auto edges = detector_ports::voting_edges(*set);
    const auto prior = detector_ports::prior_from(*set, ctx.input<msg::HandPose>("pose").get(),
                                                  ctx.input<msg::TipEstimate>("estimate").get(), prior_);
    std::vector<Candidate> cands = detector_->detect(edges, prior ? &*prior : nullptr);
    detector_ports::prefer_distal(cands, *set, ctx.input<msg::HandPose>("pose").get(), prior_.distal_exponent);
    ctx.publish("detection", detector_ports::detection_message(*set, cands));
  }

 private:
  std::unique_ptr<EdgeMaxDetector> detector_;
  detector_ports::PriorSettings prior_;
};

}  // namespace tipflow::edge_max

TIPFLOW_COMPONENT(tipflow::edge_max::EdgeMaxComponent, "edge_max_detector")
