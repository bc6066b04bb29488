// sequence_writer: records camera frames with the hand pose of the same stamp
// as a tool-motion sequence (/work/shared/spec/sequence-format.md).
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "tipflow/framework/component.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/framework/image.hpp"
#include "tipflow/sequence_io/sequence_writer.hpp"

namespace tipflow::sequence_io {
namespace {

Eigen::Matrix3d row_major_K(const double* k) {
  Eigen::Matrix3d K;
  for (int e = 0; e < 9; ++e) K(e / 3, e % 3) = k[e];
  return K;
}

}  // namespace

class SequenceWriterComponent : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("Writes camera frames and the hand pose of the same stamp as a tipflow-sequence/1 directory.");
    s.input<msg::Image>("image", "camera frames (8-bit grey or BGR)").sync("frame");
    s.input<msg::HandPose>("hand_pose", "T_cam_hand of each frame").sync("frame");
    s.input<msg::JointState>("joints", "latest joint angles, written as the frame's joints").optional().latched();
    s.input<msg::GroundTruth>("truth", "the simulator's truth; one with the frame's stamp gives its truth_tip_px")
        .optional()
        .latched();
    s.param("out", "", "sequence directory to write (created; an old sequence.yaml in it is removed)");
    s.param("K", std::vector<double>{}, "camera intrinsics, 9 numbers row-major; empty: each image's own K");
    s.param("truth_tip_hand", std::vector<double>{}, "truth tip in {H} [m], 3 numbers; empty: no truth");
    s.param("truth_tip_radius", -1.0, "truth tip radius [m]; < 0: none");
    s.param("max_frames", 0, "finish and stop the graph after this many frames; 0: unlimited").at_least(0);
  }

  void configure(const Params& p, Context&) override {
    out_ = p.get<std::string>("out");
    if (out_.empty()) throw std::runtime_error("parameter 'out' (the sequence directory) is empty");
    const auto K = p.get<std::vector<double>>("K");
    if (!K.empty() && K.size() != 9) throw std::runtime_error("parameter 'K' needs 9 numbers, has " + std::to_string(K.size()));
    if (!K.empty()) K_ = row_major_K(K.data());
    const auto tip = p.get<std::vector<double>>("truth_tip_hand");
    if (!tip.empty() && tip.size() != 3)
      throw std::runtime_error("parameter 'truth_tip_hand' needs 3 numbers, has " + std::to_string(tip.size()));
    if (!tip.empty()) truth_.tip_hand = Eigen::Vector3d(tip[0], tip[1], tip[2]);
    if (const double r = p.get<double>("truth_tip_radius"); r >= 0) truth_.tip_radius = r;
    max_frames_ = p.get<std::size_t>("max_frames");
  }

  void process(Context& ctx) override {
    if (!writer_ && finished_) return;
    const auto image = ctx.input<msg::Image>("image");
    const auto pose = ctx.input<msg::HandPose>("hand_pose");
    const cv::Mat pixels = image_view(*image);
    if (!writer_) open(*image);
    const auto truth = ctx.input<msg::GroundTruth>("truth");
    if (truth) last_truth_ = truth;
    writer_->add(frame(*image, *pose, ctx.input<msg::JointState>("joints").get(), truth.get()), pixels);
    if (max_frames_ && writer_->size() >= max_frames_) {
      finish(ctx);
      ctx.request_stop("wrote " + std::to_string(max_frames_) + " frames to " + out_);
    }
  }

  void stop(Context& ctx) override { finish(ctx); }

 private:
  void open(const msg::Image& first) {
    CameraInfo camera;
    camera.width = static_cast<int>(first.width());
    camera.height = static_cast<int>(first.height());
    camera.K = K_ ? *K_ : row_major_K(first.K().data());
    writer_ = std::make_unique<SequenceWriter>(out_, camera);
    camera_ = camera;
  }

  Frame frame(const msg::Image& image, const msg::HandPose& pose, const msg::JointState* joints,
              const msg::GroundTruth* truth) const {
    Frame f;
    f.t = to_seconds(image.stamp().nanosec());
    f.T_cam_hand = hand_pose(pose).matrix();
    if (joints) f.joints = joints->position();
    if (truth_.tip_hand) {
      add_truth_pixels(f);
    } else if (truth && truth->stamp().nanosec() == image.stamp().nanosec() && truth->tip_visible()) {
      f.truth_tip_px = Eigen::Vector2d(truth->tip_px()[0], truth->tip_px()[1]);
      if (truth->tip_radius_px() >= 0) f.truth_tip_radius_px = truth->tip_radius_px();
    }
    return f;
  }

  // With a known tip, each frame's truth pixel is its projection (shared
  // convention: p_C = T_cam_hand [p_H; 1], u = fx x/z + cx) and the radius
  // about f r / z; a tip behind the camera gets none.
  void add_truth_pixels(Frame& f) const {
    const Eigen::Vector3d p = (f.T_cam_hand * truth_.tip_hand->homogeneous()).head<3>();
    if (p.z() <= 0) return;
    const Eigen::Vector3d uv = camera_.K * (p / p.z());
    f.truth_tip_px = uv.head<2>();
    if (truth_.tip_radius) f.truth_tip_radius_px = camera_.K(0, 0) * *truth_.tip_radius / p.z();
  }

  // The parameters' truth, else the latest truth message's.
  Truth sequence_truth() const {
    if (truth_.tip_hand || !last_truth_) return truth_;
    Truth t;
    t.tip_hand = Eigen::Vector3d(last_truth_->tip_hand()[0], last_truth_->tip_hand()[1], last_truth_->tip_hand()[2]);
    if (last_truth_->tip_radius() >= 0) t.tip_radius = last_truth_->tip_radius();
    return t;
  }

  void finish(Context& ctx) {
    if (finished_) return;
    finished_ = true;
    if (!writer_) return ctx.warn("no frame arrived: nothing written to " + out_);
    writer_->finish(sequence_truth());
    ctx.info("wrote " + std::to_string(writer_->size()) + " frames to " + out_);
    writer_.reset();
  }

  std::string out_;
  std::optional<Eigen::Matrix3d> K_;
  Truth truth_;
  std::size_t max_frames_ = 0;
  CameraInfo camera_;
  std::unique_ptr<SequenceWriter> writer_;
  std::shared_ptr<const msg::GroundTruth> last_truth_;
  bool finished_ = false;
};

}  // namespace tipflow::sequence_io

TIPFLOW_COMPONENT(tipflow::sequence_io::SequenceWriterComponent, "sequence_writer")
