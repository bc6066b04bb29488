// camera: the head camera as a graph source. Backends: the simulated renderer
// (sim), a recorded sequence (sequence), a video file (video) or a capture
// device (device). Publishes each frame with K and, where the pose is known,
// the HandPose it was taken at (same stamp).
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tipflow/camera/hand_sweep.hpp"
#include "tipflow/camera/sim_renderer.hpp"
#include "tipflow/camera/tools.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/framework/image.hpp"
#include "tipflow/sequence_io/sequence.hpp"

namespace tipflow::camera {
namespace {


msg::HandPose pose_message(const Eigen::Isometry3d& T, std::int64_t stamp, std::uint64_t seq) {
  msg::HandPose m;
  m.stamp(make_time(stamp));
  m.seq(seq);
  set_hand_pose(m, T);
  return m;
}

// Fills the frame in a buffer from ctx.loan(): the DDS writer's own when
// the frame's only readers are other processes of this host (no copy into
// the transport), else an ordinary message.
void publish_image(Context& ctx, const cv::Mat& pixels, const Eigen::Matrix3d& K, std::int64_t stamp,
                   std::uint64_t seq) {
  Loaned<msg::Image> m = ctx.loan<msg::Image>("image");
  fill_image(*m, pixels);
  for (int e = 0; e < 9; ++e) m->K()[e] = K(e / 3, e % 3);
  m->stamp(make_time(stamp));
  m->seq(seq);
  ctx.publish<msg::Image>("image", std::move(m));
}

// A kinematic calibration error on the reported pose: a constant bias and a
// per-frame jitter (seeded), both applied in the hand frame.
class PoseError {
 public:
  PoseError(double bias_deg, double bias_m, double jitter_deg, double jitter_m, std::uint64_t seed)
      : jitter_rad_(jitter_deg * M_PI / 180.0), jitter_m_(jitter_m), rng_(seed) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -0.6, 0.4).normalized();
    bias_ = Eigen::Translation3d(bias_m * Eigen::Vector3d(0.6, 0.3, -0.74).normalized()) *
            Eigen::AngleAxisd(bias_deg * M_PI / 180.0, axis);
  }
  Eigen::Isometry3d apply(const Eigen::Isometry3d& T) {
    if (jitter_rad_ <= 0.0 && jitter_m_ <= 0.0) return T * bias_;
    std::normal_distribution<double> n(0.0, 1.0);
    const Eigen::Vector3d w(n(rng_), n(rng_), n(rng_)), d(n(rng_), n(rng_), n(rng_));
    Eigen::Isometry3d J = Eigen::Isometry3d::Identity();
    if (w.norm() > 0) J.linear() = Eigen::AngleAxisd(jitter_rad_ * w.norm(), w.normalized()).toRotationMatrix();
    J.translation() = jitter_m_ * d;
    return T * bias_ * J;
  }

 private:
  Eigen::Isometry3d bias_;
  double jitter_rad_, jitter_m_;
  std::mt19937_64 rng_;
};

Eigen::Matrix3d default_K(int width, int height) {
  const double f = 525.0 * width / 640.0;
  Eigen::Matrix3d K;
  K << f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1;
  return K;
}

}  // namespace

class CameraComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("The head camera: simulated (sim), a recorded sequence, a video file or a capture device.");
    s.input<msg::HandPose>("hand_pose", "sim: the pose to render at (e.g. sea_hal's T_cam_hand); unconnected: hand_sweep_pose(t)")
        .optional()
        .latched();
    s.output<msg::Image>("image", "frames with K; seq = frame index");
    s.output<msg::HandPose>("pose", "sim and sequence: T_cam_hand of the frame, same stamp as the image");
    s.output<msg::GroundTruth>("truth", "sim: the exact tip of the frame, for evaluation only (never for detection)");
    s.param("backend", "sim", "where frames come from").one_of({"sim", "sequence", "video", "device"});
    s.param("rate_hz", 15.0, "frames per second (one frame per tick)").range(0.01, 10000.0);
    s.param("path", "", "sequence: the sequence directory; video: the video file");
    s.param("max_width", 0, "sequence: publish frames wider than this resized to it, K alike (0: only what msg::Image cannot hold)")
        .at_least(0);
    s.param("upscale", 1.0,
            "sequence: publish frames enlarged by this factor (bilinear), K alike, before max_width applies "
            "(tipflow detect's second look at small frames)")
        .range(1.0, 4.0);
    s.param("realtime", false, "sequence: publish at the recorded timing (threaded runs) instead of one frame per tick");
    s.param("device", 0, "device: the capture device index").at_least(0);
    s.param("width", 640, "sim/device: image width [px]").range(16, 1280);
    s.param("height", 480, "sim/device: image height [px]").range(16, 960);
    s.param("K", std::vector<double>{}, "sim/video/device intrinsics, 9 numbers row-major; empty: f = 525 px at 640 wide, centred");
    s.param("tool", "screwdriver", "sim: the tool in the hand (bottle, brush, cup, marker, screwdriver)");
    s.param("background", "video", "sim: background").one_of({"video", "procedural", "none"});
    s.param("noise", 2.0, "sim: sensor noise sigma [grey levels]").at_least(0.0);
    s.param("seed", 1, "sim: seed of the sensor noise and of the pose jitter").at_least(0);
    s.param("pose_bias_deg", 0.0, "sim: constant rotation error of the reported pose [deg]");
    s.param("pose_bias_m", 0.0, "sim: constant translation error of the reported pose [m]");
    s.param("pose_jitter_deg", 0.0, "sim: per-frame rotation jitter (sigma per axis) of the reported pose [deg]").at_least(0.0);
    s.param("pose_jitter_m", 0.0, "sim: per-frame translation jitter (sigma per axis) of the reported pose [m]").at_least(0.0);
    s.param("max_frames", 0, "end the stream after this many frames; 0: sim never, others at their end").at_least(0);
    s.timer("rate_hz");
  }

  void configure(const Params& p, Context&) override {
    backend_ = p.get<std::string>("backend");
    max_frames_ = p.get<std::uint64_t>("max_frames");
    const auto k = p.get<std::vector<double>>("K");
    if (!k.empty() && k.size() != 9) throw std::runtime_error("parameter 'K' needs 9 numbers, has " + std::to_string(k.size()));
    k_given_ = k.size() == 9;
    if (k_given_)
      for (int e = 0; e < 9; ++e) K_(e / 3, e % 3) = k[e];
    else
      K_ = default_K(p.get<int>("width"), p.get<int>("height"));
    if (backend_ == "sim") configure_sim(p);
    else if (backend_ == "sequence") configure_sequence(p);
    else configure_capture(p);
  }

  void process(Context& ctx) override {
    if (!ctx.timer_fired()) return;
    if (backend_ == "sim") sim_frame(ctx);
    else if (backend_ == "sequence") sequence_frame(ctx);
    else capture_frame(ctx);
    if (max_frames_ && index_ >= max_frames_) ctx.end_of_stream();
  }

 private:
  void configure_sim(const Params& p) {
    RenderConfig c;
    c.width = p.get<int>("width");
    c.height = p.get<int>("height");
    c.K = K_;
    c.tool = tool_name_ = p.get<std::string>("tool");
    c.background = parse_background_mode(p.get<std::string>("background"));
    c.noise_sigma = p.get<double>("noise");
    c.seed = p.get<std::uint64_t>("seed");
    renderer_ = std::make_unique<SimRenderer>(c);
    pose_error_.emplace(p.get<double>("pose_bias_deg"), p.get<double>("pose_bias_m"), p.get<double>("pose_jitter_deg"),
                        p.get<double>("pose_jitter_m"), c.seed + 7919);
  }

  void configure_sequence(const Params& p) {
    const std::string path = p.get<std::string>("path");
    if (path.empty()) throw std::runtime_error("backend 'sequence' needs parameter 'path' (the sequence directory)");
    sequence_ = sequence_io::read_sequence(path);  // truth is never read
    if (sequence_->frames.empty()) throw std::runtime_error("sequence '" + path + "' has no frames");
    K_ = sequence_->camera.K;
    realtime_ = p.get<bool>("realtime");
    // Frames larger than msg::Image holds are published resized, K with them
    // (and any frames, when asked to, enlarged or reduced).
    const int w = sequence_->camera.width, h = sequence_->camera.height;
    fitted_ = fitted_size(w, h, p.get<int>("max_width"), p.get<double>("upscale"));
    if (fitted_ != cv::Size(w, h)) {
      const double sx = static_cast<double>(fitted_.width) / w, sy = static_cast<double>(fitted_.height) / h;
      K_(0, 0) *= sx;
      K_(0, 1) *= sx;
      K_(0, 2) = resized_pixel(K_(0, 2), sx);
      K_(1, 1) *= sy;
      K_(1, 2) = resized_pixel(K_(1, 2), sy);
    }
  }

  void configure_capture(const Params& p) {
    capture_ = std::make_unique<cv::VideoCapture>();
    if (backend_ == "video") {
      const std::string path = p.get<std::string>("path");
      if (path.empty()) throw std::runtime_error("backend 'video' needs parameter 'path' (the video file)");
      if (!capture_->open(path)) throw std::runtime_error("cannot open video file '" + path + "'");
    } else {
      const int dev = p.get<int>("device");
      if (!capture_->open(dev)) throw std::runtime_error("cannot open capture device " + std::to_string(dev));
      capture_->set(cv::CAP_PROP_FRAME_WIDTH, p.get<int>("width"));
      capture_->set(cv::CAP_PROP_FRAME_HEIGHT, p.get<int>("height"));
      capture_->set(cv::CAP_PROP_FPS, p.get<double>("rate_hz"));
    }
  }

  void sim_frame(Context& ctx) {
    const std::int64_t stamp = ctx.now_ns();
    Eigen::Isometry3d T;
    if (ctx.connected("hand_pose")) {
      const auto hp = ctx.input<msg::HandPose>("hand_pose");
      if (!hp) return;  // no pose yet: nothing to render
      T = hand_pose(*hp);
    } else {
      T = hand_sweep_pose(to_seconds(stamp));
    }
    RenderInput in;
    in.T_cam_hand = T;
    in.t = to_seconds(stamp);
    const RenderOutput out = renderer_->render(in);
    publish_image(ctx, out.bgr, K_, stamp, index_);
    ctx.publish("pose", pose_message(pose_error_->apply(T), stamp, index_));
    if (ctx.connected("truth")) publish_truth(ctx, out, stamp);
    ++index_;
  }

  // What the simulator knows exactly: the tool's tip, as drawn in this frame.
  void publish_truth(Context& ctx, const RenderOutput& out, std::int64_t stamp) {
    const ToolModel& t = tool(tool_name_);
    msg::GroundTruth g;
    g.stamp(make_time(stamp));
    g.seq(index_);
    g.tip_hand({t.tip_hand.x(), t.tip_hand.y(), t.tip_hand.z()});
    g.tip_radius(t.tip_radius);
    g.tip_px({out.tip_px.x(), out.tip_px.y()});
    g.tip_radius_px(out.tip_radius_px);
    g.tip_visible(out.tip_visible);
    ctx.publish("truth", std::move(g));
  }

  void sequence_frame(Context& ctx) {
    const auto& frames = sequence_->frames;
    if (index_ >= frames.size()) return ctx.end_of_stream();
    const auto& f = frames[index_];
    // Realtime playback waits for the frame's recorded time; otherwise one frame per tick.
    if (realtime_ && !ctx.deterministic() && ctx.now() + 1e-9 < f.t - frames.front().t) return;
    const std::int64_t stamp = ctx.deterministic() || !realtime_ ? from_seconds(f.t) : ctx.now_ns();
    cv::Mat pixels = sequence_->load_image(index_);
    if (pixels.size() != fitted_) {
      if (index_ == 0)
        ctx.info("the sequence's " + std::to_string(pixels.cols) + "x" + std::to_string(pixels.rows) +
                 " frames are published at " + std::to_string(fitted_.width) + "x" +
                 std::to_string(fitted_.height) + ", K alike");
      // Area averaging to reduce; bilinear to enlarge, which area does not do.
      cv::resize(pixels, pixels, fitted_, 0, 0, fitted_.width > pixels.cols ? cv::INTER_LINEAR : cv::INTER_AREA);
    }
    publish_image(ctx, pixels, K_, stamp, index_);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.matrix() = f.T_cam_hand;
    ctx.publish("pose", pose_message(T, stamp, index_));
    if (++index_ >= frames.size()) ctx.end_of_stream();
  }

  void capture_frame(Context& ctx) {
    cv::Mat frame;
    if (!capture_->read(frame) || frame.empty()) {
      if (backend_ == "device" && index_ == 0) throw std::runtime_error("capture device gave no frame");
      return ctx.end_of_stream();
    }
    if (frame.type() != CV_8UC3 && frame.type() != CV_8UC1)
      throw std::runtime_error("capture gave an unsupported pixel type " + std::to_string(frame.type()));
    if (frame.cols > 1280 || frame.rows > 960) cv::resize(frame, frame, cv::Size(640, 480));
    if (index_ == 0 && !k_given_) K_ = default_K(frame.cols, frame.rows);
    publish_image(ctx, frame, K_, ctx.now_ns(), index_);
    ++index_;
  }

  std::string backend_;
  std::string tool_name_;  // sim: the tool drawn, whose truth the simulator knows
  std::uint64_t max_frames_ = 0, index_ = 0;
  Eigen::Matrix3d K_ = Eigen::Matrix3d::Identity();
  bool k_given_ = false;
  std::unique_ptr<SimRenderer> renderer_;
  std::optional<PoseError> pose_error_;
  std::optional<sequence_io::Sequence> sequence_;
  bool realtime_ = false;
  cv::Size fitted_;  // sequence: the size frames are published at
  std::unique_ptr<cv::VideoCapture> capture_;
};

}  // namespace tipflow::camera

TIPFLOW_COMPONENT(tipflow::camera::CameraComponent, "camera")
