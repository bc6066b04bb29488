// Test probes for the perception components: logs of detections and edge sets.
#include <fstream>
#include <stdexcept>

#include "tipflow/framework/component.hpp"

namespace tipflow::perception_probes {

// One line per detection: seq stamp_ns n_candidates, then u v scale score of each.
class DetectionLog : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes every TipDetection as a line of numbers.");
    s.input<msg::TipDetection>("detection", "detections");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override {
    out_.open(p.get<std::string>("path"));
    if (!out_) throw std::runtime_error("cannot write " + p.get<std::string>("path"));
    out_.precision(10);
  }
  void process(Context& ctx) override {
    const auto d = ctx.input<msg::TipDetection>("detection");
    out_ << d->seq() << ' ' << d->stamp().nanosec() << ' ' << d->candidates().size();
    for (const auto& c : d->candidates()) out_ << ' ' << c.u() << ' ' << c.v() << ' ' << c.scale() << ' ' << c.score();
    out_ << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
};

// One line per edge set: seq stamp_ns n_edges mean_weight.
class EdgeLog : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes a summary line per EdgeSet.");
    s.input<msg::EdgeSet>("edges", "edge sets");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override { out_.open(p.get<std::string>("path")); }
  void process(Context& ctx) override {
    const auto e = ctx.input<msg::EdgeSet>("edges");
    double sum = 0;
    for (const auto& x : e->edges()) sum += x.weight();
    out_ << e->seq() << ' ' << e->stamp().nanosec() << ' ' << e->edges().size() << ' '
         << (e->edges().empty() ? 0.0 : sum / e->edges().size()) << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
};

}  // namespace tipflow::perception_probes

TIPFLOW_COMPONENT(tipflow::perception_probes::DetectionLog, "probe_detection_log")
TIPFLOW_COMPONENT(tipflow::perception_probes::EdgeLog, "probe_edge_log")
