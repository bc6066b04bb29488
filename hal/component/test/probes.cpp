// Probe components for the component tests: sources of fixed messages and
// logs that write what they receive, one line of numbers per message.
#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/image.hpp"

namespace tipflow::probes {
namespace {

std::ofstream open_log(const Params& p) {
  std::ofstream out(p.get<std::string>("path"));
  if (!out) throw std::runtime_error("cannot write '" + p.get<std::string>("path") + "'");
  out.precision(17);
  return out;
}

template <class Seq>
void write_all(std::ostream& out, const Seq& values) {
  for (double v : values) out << ' ' << v;
}

// A hand turning 0.55 m in front of the camera: frame i of n.
Eigen::Isometry3d turning_pose(int i, int n) {
  const double s = 2.0 * M_PI * i / std::max(n, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.03 * std::sin(s), 0.02 * std::cos(s), 0.55);
  T.linear() = (Eigen::AngleAxisd(M_PI + 0.5 * std::sin(s), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.6 * std::sin(2 * s), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(-1.2 + 0.4 * std::cos(s), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

msg::HandPose pose_message(const Eigen::Isometry3d& T, std::int64_t now, std::uint64_t seq) {
  msg::HandPose m;
  m.stamp(make_time(now));
  m.seq(seq);
  for (int e = 0; e < 16; ++e) m.T_cam_hand()[e] = T.matrix()(e / 4, e % 4);
  return m;
}

const Eigen::Matrix3d kSimK = (Eigen::Matrix3d() << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1).finished();

}  // namespace

// Grey 640x480 frames (pixel value = frame index) and the turning hand's pose.
class FrameSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes `count` grey frames and, with the same stamps, the turning hand's poses.");
    s.output<msg::Image>("image", "frames, K = the simulated camera's");
    s.output<msg::HandPose>("hand_pose", "poses");
    s.output<msg::GroundTruth>("truth", "tip (0.01, -0.02, 0.2) m, radius 0.015 m; not visible in every 4th frame");
    s.param("rate_hz", 15.0, "tick rate").range(0.1, 10000.0);
    s.param("count", 10, "frames").at_least(1);
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override { count_ = p.get<int>("count"); }
  void process(Context& ctx) override {
    auto img = std::make_shared<msg::Image>();
    fill_image(*img, cv::Mat(480, 640, CV_8UC1, cv::Scalar(i_ % 256)));
    for (int e = 0; e < 9; ++e) img->K()[e] = kSimK(e / 3, e % 3);
    img->stamp(make_time(ctx.now_ns()));
    img->seq(i_);
    ctx.publish<msg::Image>("image", std::move(img));
    const Eigen::Isometry3d T = turning_pose(i_, count_);
    ctx.publish("hand_pose", pose_message(T, ctx.now_ns(), i_));
    ctx.publish("truth", truth(T, ctx.now_ns()));
    if (++i_ >= count_) ctx.end_of_stream();
  }

 private:
  msg::GroundTruth truth(const Eigen::Isometry3d& T, std::int64_t now) const {
    const Eigen::Vector3d tip(0.01, -0.02, 0.2), p = T * tip;
    const Eigen::Vector3d uv = kSimK * (p / p.z());
    msg::GroundTruth g;
    g.stamp(make_time(now));
    g.seq(i_);
    for (int k = 0; k < 3; ++k) g.tip_hand()[k] = tip[k];
    g.tip_radius(0.015);
    g.tip_px()[0] = uv.x();
    g.tip_px()[1] = uv.y();
    g.tip_radius_px(525 * 0.015 / p.z());
    g.tip_visible(i_ % 4 != 3);
    return g;
  }
  int count_ = 0, i_ = 0;
};

// Tip detections of a known tip seen by the simulated camera from the turning
// hand: the true pixel with Gaussian noise as the best candidate, a uniform
// outlier ranked first in `outlier_fraction` of the frames (seeded).
class ViewSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes noisy detections of a known tip with the hand pose of the same stamp.");
    s.output<msg::TipDetection>("detection", "candidates, best first");
    s.output<msg::HandPose>("hand_pose", "poses");
    s.param("rate_hz", 15.0, "tick rate").range(0.1, 10000.0);
    s.param("count", 100, "frames").at_least(1);
    s.param("tip_hand", std::vector<double>{0.0, 0.0, 0.2}, "the tip in {H} [m]");
    s.param("noise_px", 1.0, "detection noise sigma [px]").at_least(0.0);
    s.param("outlier_fraction", 0.0, "share of frames whose first candidate is an outlier").range(0.0, 1.0);
    s.param("seed", 7, "random seed");
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    count_ = p.get<int>("count");
    const auto t = p.get<std::vector<double>>("tip_hand");
    if (t.size() != 3) throw std::runtime_error("tip_hand needs 3 numbers");
    tip_ = Eigen::Vector3d(t[0], t[1], t[2]);
    noise_ = p.get<double>("noise_px");
    outliers_ = p.get<double>("outlier_fraction");
    rng_.seed(p.get<std::uint32_t>("seed"));
  }
  void process(Context& ctx) override {
    const Eigen::Isometry3d T = turning_pose(i_, count_);
    const Eigen::Vector3d uv = kSimK * (T * tip_).hnormalized().homogeneous();
    std::normal_distribution<double> noise(0.0, noise_);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    msg::TipDetection d;
    d.stamp(make_time(ctx.now_ns()));
    d.seq(i_);
    if (unit(rng_) < outliers_) d.candidates().push_back(candidate(640 * unit(rng_), 480 * unit(rng_), 2.0));
    d.candidates().push_back(candidate(uv.x() + noise(rng_), uv.y() + noise(rng_), 1.0));
    ctx.publish("detection", std::move(d));
    ctx.publish("hand_pose", pose_message(T, ctx.now_ns(), i_));
    if (++i_ >= count_) ctx.end_of_stream();
  }

 private:
  static msg::TipCandidate candidate(double u, double v, double score) {
    msg::TipCandidate c;
    c.u(u);
    c.v(v);
    c.scale(-1.0);
    c.score(score);
    return c;
  }
  int count_ = 0, i_ = 0;
  Eigen::Vector3d tip_;
  double noise_ = 1.0, outliers_ = 0.0;
  std::mt19937 rng_;
};

class CommandSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes one fixed joint command per tick until graph time until_s, then ends.");
    s.output<msg::JointCommand>("command", "the fixed command");
    s.param("rate_hz", 50.0, "tick rate").range(0.1, 10000.0);
    s.param("position", std::vector<double>{}, "joint angles in the HAL's order");
    s.param("until_s", 1e9, "graph time after which nothing more is sent");
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    position_ = p.get<std::vector<double>>("position");
    until_ns_ = from_seconds(p.get<double>("until_s"));
  }
  void process(Context& ctx) override {
    if (ctx.now_ns() > until_ns_) return ctx.end_of_stream();
    msg::JointCommand c;
    c.stamp(make_time(ctx.now_ns()));
    c.position(position_);
    ctx.publish("command", std::move(c));
  }

 private:
  std::vector<double> position_;
  std::int64_t until_ns_ = 0;
};

class EstimateSource : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Publishes one tip estimate at its first tick, then ends.");
    s.output<msg::TipEstimate>("estimate", "the fixed estimate");
    s.param("rate_hz", 10.0, "tick rate").range(0.1, 10000.0);
    s.param("tip_hand", std::vector<double>{0, 0, 0.2}, "tip in {H} [m]");
    s.param("valid", true, "the estimate's valid flag");
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    tip_ = p.get<std::vector<double>>("tip_hand");
    if (tip_.size() != 3) throw std::runtime_error("tip_hand needs 3 numbers");
    valid_ = p.get<bool>("valid");
  }
  void process(Context& ctx) override {
    msg::TipEstimate e;
    e.stamp(make_time(ctx.now_ns()));
    for (int i = 0; i < 3; ++i) e.tip_hand()[i] = tip_[i];
    e.valid(valid_);
    ctx.publish("estimate", std::move(e));
    ctx.end_of_stream();
  }

 private:
  std::vector<double> tip_;
  bool valid_ = true;
};

class StateLog : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes 'stamp_ns watchdog q...' per joint state.");
    s.input<msg::JointState>("state", "joint states");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override { out_ = open_log(p); }
  void process(Context& ctx) override {
    auto m = ctx.input<msg::JointState>("state");
    out_ << m->stamp().nanosec() << ' ' << m->watchdog_tripped();
    write_all(out_, m->position());
    out_ << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
};

class PoseLog : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes 'stamp_ns seq T_cam_hand[16]' per hand pose.");
    s.input<msg::HandPose>("pose", "hand poses");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override { out_ = open_log(p); }
  void process(Context& ctx) override {
    auto m = ctx.input<msg::HandPose>("pose");
    out_ << m->stamp().nanosec() << ' ' << m->seq();
    write_all(out_, m->T_cam_hand());
    out_ << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
};

class CommandLog : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes 'stamp_ns n_names q...' per joint command.");
    s.input<msg::JointCommand>("command", "joint commands");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override { out_ = open_log(p); }
  void process(Context& ctx) override {
    auto m = ctx.input<msg::JointCommand>("command");
    out_ << m->stamp().nanosec() << ' ' << m->names().size();
    write_all(out_, m->position());
    out_ << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
};

class EstimateLog : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes 'stamp_ns valid used total rms x y z' per tip estimate.");
    s.input<msg::TipEstimate>("estimate", "tip estimates");
    s.param("path", "", "output file");
  }
  void configure(const Params& p, Context&) override { out_ = open_log(p); }
  void process(Context& ctx) override {
    auto m = ctx.input<msg::TipEstimate>("estimate");
    out_ << m->stamp().nanosec() << ' ' << m->valid() << ' ' << m->detections_used() << ' ' << m->detections_total()
         << ' ' << m->reprojection_rms_px();
    write_all(out_, m->tip_hand());
    out_ << '\n' << std::flush;
  }

 private:
  std::ofstream out_;
};

}  // namespace tipflow::probes

TIPFLOW_COMPONENT(tipflow::probes::FrameSource, "probe_frame_source")
TIPFLOW_COMPONENT(tipflow::probes::ViewSource, "probe_view_source")
TIPFLOW_COMPONENT(tipflow::probes::CommandSource, "probe_command_source")
TIPFLOW_COMPONENT(tipflow::probes::EstimateSource, "probe_estimate_source")
TIPFLOW_COMPONENT(tipflow::probes::StateLog, "probe_state_log")
TIPFLOW_COMPONENT(tipflow::probes::PoseLog, "probe_pose_log")
TIPFLOW_COMPONENT(tipflow::probes::CommandLog, "probe_command_log")
TIPFLOW_COMPONENT(tipflow::probes::EstimateLog, "probe_estimate_log")
