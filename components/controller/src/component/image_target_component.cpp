// image_target: a source of ImageTargets for demos, fixed or moving on a circle.
#include <cmath>

#include "tipflow/framework/component.hpp"

namespace tipflow::controller {

class ImageTargetComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes an image target for the tool: (u, v, theta), optionally circling (u, v) at amplitude_px.");
    s.output<msg::ImageTarget>("target", "tip pixel and tool image angle");
    s.param("rate_hz", 30.0, "publish rate [Hz]").range(0.01, 10000.0);
    s.param("u", 319.5, "tip target column [px] (the circle's centre when moving)");
    s.param("v", 239.5, "tip target row [px]");
    s.param("theta", 0.0, "tool image angle atan2(dv, du) of palm to tip [rad]; 0 = tip right of the palm");
    s.param("amplitude_px", 0.0, "radius of the circular motion [px]; 0: fixed target").at_least(0.0);
    s.param("period_s", 10.0, "time for one circle [s]").range(1e-3, 1e6);
    s.timer("rate_hz");
  }

  void configure(const Params& p, Context&) override {
    u_ = p.get<double>("u");
    v_ = p.get<double>("v");
    theta_ = p.get<double>("theta");
    amplitude_ = p.get<double>("amplitude_px");
    period_ = p.get<double>("period_s");
  }

  void process(Context& ctx) override {
    const double phase = 2.0 * M_PI * ctx.now() / period_;
    msg::ImageTarget t;
    t.stamp(make_time(ctx.now_ns()));
    t.u(u_ + amplitude_ * std::cos(phase));
    t.v(v_ + amplitude_ * std::sin(phase));
    t.theta(theta_);
    ctx.publish("target", std::move(t));
  }

 private:
  double u_ = 0, v_ = 0, theta_ = 0, amplitude_ = 0, period_ = 10;
};

}  // namespace tipflow::controller

TIPFLOW_COMPONENT(tipflow::controller::ImageTargetComponent, "image_target")
