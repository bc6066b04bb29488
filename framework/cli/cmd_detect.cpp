// tipflow detect: 2D tip detection on a recorded sequence by the very
// components a live graph uses (camera backend sequence -> edge_motion ->
// detector -> a collector defined here; later passes replay pass 1's edge
// sets into the detector), run deterministically, written as the spec's
// detections CSV. --mode paper is §3.1 + §4 exactly; --mode robust
// adds the kinematic gate, K-best candidates, sub-pixel maxima, estimate-guided
// re-detection passes (started from the edge-max detector's estimate when that
// is clearly the more distal tip) and, for the voter, the move from its disc
// centre to the tool's end.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "options.hpp"
#include "tipflow/edge_motion/edge_motion.hpp"
#include "tipflow/estimator/end_profile.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/estimator/rim.hpp"
#include "tipflow/estimator/tool_end.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/framework/executor.hpp"
#include "tipflow/framework/image.hpp"
#include "tipflow/framework/pose.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"
#include "tipflow/tip_voter/overlay.hpp"

namespace tipflow::cli {
namespace {

namespace fs = std::filesystem;
namespace sio = tipflow::sequence_io;
namespace est = tipflow::estimator;
namespace tv = tipflow::tip_voter;

// Pass 1's edge sets with their poses, one entry per frame pair. Every pass
// sees the same frames through the same gated edge motion, so the passes after
// the first replay them and only the detector runs again: the images are not
// decoded and matched once per pass.
using Recording = std::vector<std::pair<std::shared_ptr<const msg::EdgeSet>, std::shared_ptr<const msg::HandPose>>>;

// What the collector of one run hands back to the command, by its `sink` id.
struct Sink {
  std::size_t frames = 0;
  bool progress = false;
  std::string label;
  std::map<std::uint64_t, std::vector<tv::Candidate>> candidates;  // frame -> best first
  std::map<std::uint64_t, std::vector<tv::VotingEdge>> edges;      // kept only for debug images
  bool keep_edges = false;
  double sx = 1.0, sy = 1.0;  // frames were published resized by these (too large for msg::Image)
  // Robust: candidates whose disc reaches within `border_px` (or half its
  // radius, whichever is more) of the frame's edge are dropped. Something cut
  // off by the frame, as the forearm leaving the image is, ends there as
  // bluntly as a tool does; a tip seen whole lies inside the image.
  double border_px = 0.0;
  double width = 0.0, height = 0.0;  // the sequence's own pixels
  std::shared_ptr<Recording> recording;  // set: the collector records into it
  bool at_tool_end = false;  // the candidates were moved to the tool's end (correct_to_tool_end)
  // The move to the tool's end was made and found none: no axis, no rim.
  bool end_declined = false;
  // Of the frames that move used, how many showed both of the tool's sides
  // near its end (centre_across); -1: not known (a rim, or no centring).
  int sides_seen = -1, end_frames = 0;
  // Of the frames the end was read in (follow_end_in_images), how many
  // showed the outline's end there; -1: not read.
  int outline_ends = -1, profiled_frames = 0;
  // That end showed no outline, and no other optimum's did (detect_passes).
  bool end_rejected = false;
  // The unit axis the end was moved along, in {H} (zero: a rim, or no end).
  Eigen::Vector3d end_axis = Eigen::Vector3d::Zero();
  // The end was moved to a rim that lies on the edges at this share of its
  // points (-1: not a rim).
  double rim_on_edges = -1.0;
  double rim_radius = 0.0;  // [m] that rim's (0: not a rim)
  // Of those end_frames, how many agreed on the axis the end was moved
  // along (-1: no axis).
  int axis_frames = -1;
  // The median distance between the tool's two sides near that axis's end
  // [m] (0: not seen in enough frames).
  double end_sides_width = 0.0;
  // That axis was seen through a narrower window, where the voter's disc's
  // own axis only this many of end_frames agreed on (-1: not so).
  int disc_axis_frames = -1;
};

std::mutex g_sinks_m;
std::map<std::string, Sink*> g_sinks;
std::map<std::string, std::shared_ptr<const Recording>> g_recordings;  // by replay id

void show_progress(const Sink& s, std::size_t done) {
  if (!s.progress || s.frames == 0) return;
  const int width = 40, filled = static_cast<int>(width * done / s.frames);
  std::fprintf(stderr, "\r%-14s [%s%s] %zu/%zu", s.label.c_str(), std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), done, s.frames);
  if (done >= s.frames) std::fprintf(stderr, "\n");
}

class DetectCollector : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("tipflow detect's collector: keeps each frame's candidates (and edges, for debug images).");
    s.input<msg::TipDetection>("detection", "a detector's answer per frame").sync("frame");
    s.input<msg::EdgeSet>("edges", "the frame's edges, for debug images and the recording").optional().sync("frame");
    s.input<msg::HandPose>("pose", "the frame's pose, for the recording").optional().sync("frame");
    s.param("sink", "", "id of the command's result store");
  }
  void configure(const Params& p, Context&) override {
    std::lock_guard lk(g_sinks_m);
    const auto it = g_sinks.find(p.get<std::string>("sink"));
    if (it == g_sinks.end()) throw std::runtime_error("detect_collector: no result store '" + p.get<std::string>("sink") + "'");
    sink_ = it->second;
  }
  void process(Context& ctx) override {
    const auto d = ctx.input<msg::TipDetection>("detection");
    // Back to the sequence's own pixels when its frames were published resized.
    const double sx = sink_->sx, sy = sink_->sy;
    auto& out = sink_->candidates[d->seq()];
    for (const auto& c : d->candidates()) {
      const tv::Candidate k{original_pixel(c.u(), sx), original_pixel(c.v(), sy),
                            c.scale() > 0 ? c.scale() / sx : c.scale(), c.score(), -1};
      if (sink_->border_px > 0) {
        const double margin = std::max(sink_->border_px, k.scale > 0 ? 0.5 * k.scale : 0.0);
        if (std::min({k.u, k.v, sink_->width - 1 - k.u, sink_->height - 1 - k.v}) < margin) continue;
      }
      out.push_back(k);
    }
    const auto e = ctx.input<msg::EdgeSet>("edges");
    if (e && sink_->recording) sink_->recording->emplace_back(e, ctx.input<msg::HandPose>("pose"));
    if (e && sink_->keep_edges) {
      auto& edges = sink_->edges[e->seq()];
      for (const auto& m : e->edges()) {
        // A uniform resize keeps directions; for an uneven one, map the direction too.
        const float theta = sx == sy ? m.theta() : std::atan(std::tan(m.theta()) * static_cast<float>(sx / sy));
        edges.push_back({static_cast<float>(original_pixel(m.x(), sx)), static_cast<float>(original_pixel(m.y(), sy)),
                         theta, m.weight()});
      }
    }
    show_progress(*sink_, sink_->candidates.size());
  }

 private:
  Sink* sink_ = nullptr;
};

// Publishes one fixed estimate at start: pass 2's stand-in for the estimator.
class DetectFixedEstimate : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("tipflow detect: publishes one fixed valid TipEstimate on its first tick, then ends.");
    s.output<msg::TipEstimate>("estimate", "the estimate");
    s.param("tip_hand", std::vector<double>{0, 0, 0.2}, "tip in {H} [m]");
    s.param("rate_hz", 1000.0, "tick rate").at_least(1.0);
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    tip_ = p.get<std::vector<double>>("tip_hand");
    if (tip_.size() != 3) throw std::runtime_error("tip_hand needs 3 numbers");
  }
  void process(Context& ctx) override {
    msg::TipEstimate e;
    e.stamp(make_time(ctx.now_ns()));
    for (int i = 0; i < 3; ++i) e.tip_hand()[i] = tip_[i];
    e.valid(true);
    ctx.publish("estimate", std::move(e));
    ctx.end_of_stream();
  }

 private:
  std::vector<double> tip_;
};

// Publishes a recorded pass's edge sets with their poses, one frame a tick
// from the second tick on (the fixed estimate, latched by the detector, comes
// first, as it does before the camera's first frame pair).
class DetectEdgeReplay : public Component {
 public:
  static void declare(Spec& s) {
    s.doc("tipflow detect: replays the edge sets and poses that pass 1 recorded, then ends.");
    s.output<msg::EdgeSet>("edges", "the recorded edge sets");
    s.output<msg::HandPose>("pose", "their poses");
    s.param("recording", "", "id of the command's recording");
    s.param("rate_hz", 15.0, "tick rate").at_least(0.01);
    s.timer("rate_hz");
  }
  void configure(const Params& p, Context&) override {
    std::lock_guard lk(g_sinks_m);
    const auto it = g_recordings.find(p.get<std::string>("recording"));
    if (it == g_recordings.end())
      throw std::runtime_error("detect_edge_replay: no recording '" + p.get<std::string>("recording") + "'");
    recording_ = it->second;
  }
  void process(Context& ctx) override {
    if (!started_) {
      started_ = true;
      return;
    }
    if (next_ >= recording_->size()) return ctx.end_of_stream();
    const auto& [edges, pose] = (*recording_)[next_++];
    ctx.publish<msg::EdgeSet>("edges", edges);
    if (pose) ctx.publish<msg::HandPose>("pose", pose);
    if (next_ >= recording_->size()) ctx.end_of_stream();
  }

 private:
  std::shared_ptr<const Recording> recording_;
  std::size_t next_ = 0;
  bool started_ = false;
};

}  // namespace
}  // namespace tipflow::cli

TIPFLOW_COMPONENT(tipflow::cli::DetectCollector, "detect_collector")
TIPFLOW_COMPONENT(tipflow::cli::DetectEdgeReplay, "detect_edge_replay")
TIPFLOW_COMPONENT(tipflow::cli::DetectFixedEstimate, "detect_fixed_estimate")

namespace tipflow::cli {
namespace {

struct DetectOptions {
  fs::path sequence, out, debug_dir;
  std::string detector;  // component type
  bool robust = true;
  int top_k = 5;
  int passes = 3;
  double prior_radius = 40.0, prior_sigma = 10.0, scale_exponent = 0.85;
  double border = 0.02;  // robust: of the frame's larger side
  bool fuse_edge_max = true;
  bool hand_motion = true;  // robust: a start must move with the hand (--hand-motion)
  est::EndOptions end;   // the move to the tool's end (--end-correction, --end-centring, --end-fit, --end-rim)
  bool end_profile = true;  // then follow the end in each frame's pixels (--end-profile)
  bool end_retry = true;    // an end whose outline no frame shows: re-detect from another optimum (--end-retry)
  bool end_relook = true;   // few frames agree on the axis: re-detect from the end it gave (--end-relook)
  est::Config estimate;  // the internal estimates' model: the prior's body volumes (--robot-yaml)
  int max_width = 0;      // 0: full size (within msg::Image)
  int max_edges = 0;      // edges edge motion keeps per frame; 0: edges_kept's rule
  double upscale = 1.0;   // frames enlarged by this before max_width (the second look at small frames)
  bool small_frames_look = true;  // robust, multi-scale: that second look (--small-frames)
  double motion_px = 8.0;  // robust: above this median motion per frame, search wider (then scale down)
  int coarse_radius = 0;   // set by working_width: edge motion's coarse_search_radius
  std::vector<std::string> sets;
  bool progress = false;
};

// Robust multi-scale moves its final candidates to the tool's end.
bool corrects_tool_end(const DetectOptions& o) {
  return o.robust && o.detector == "tip_voter" && o.end.factor > 0;
}

// The edges reach the collector only where they are used: in every pass for
// debug images (they show the last pass run), and in the last pass for the
// tool-end correction.
bool keeps_edges(const DetectOptions& o, int pass) {
  return !o.debug_dir.empty() || (pass == o.passes && corrects_tool_end(o));
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

// Re-detection passes search radii up to a tenth of the image width (a cup at
// 0.45 m: 55 px of 640). Pass 1 keeps the paper's planes: its candidates only
// have to place the tip for the estimator.
constexpr double kRMaxFraction = 0.1;
constexpr double kPriorWidth = 640.0;  // --prior-radius and --prior-sigma are pixels of frames this wide
// Edge motion's default block-matching search radius [px], and the most
// half-resolution search detect asks for on top of it: +-23 px in all.
const int kSearchRadius = tipflow::edge_motion::Params{}.search_radius;
constexpr int kMaxCoarse = 8;
// Edge motion keeps at most max_edges of Canny's edges per frame, evenly in
// raster order (its default, 1000, meets the paper pipeline's per-frame cost
// target at 640x480). The robust multi-scale mode's later steps read the
// tool from those edges: its axis, its two sides, where its outline ends, a
// rim. A tool seen at twice the width has twice the edge pixels along its
// outline, and the frame as a whole about three times as many (the
// simulation's scenes: 5,900 at 320x240, 17,000 at 640x480), so a fixed 1000
// leaves a 640 px frame's tool about half the edges the same tool has at
// 320 px: on the shared sample's motion at 640x480, 18-22 of the frames
// agreed on a bottle's axis where 34-37 did at half the size, and bottles
// ended 10-17 mm across their mouths. Frames under 640 px wide get a second
// look at more pixels (--small-frames, look_again_enlarged), which finds
// what the first look's edges lose; frames 640 px wide or more get none, and
// there robust multi-scale keeps kEdgesPerWidth edges per pixel of the width
// (the sequence's own, or the working width where the frames are scaled
// down): 2000 at 640x480. Measured in docs/results-perception.md, twenty-
// third session: on the sample's motion at 640x480, 9 -> 15 of 20 within 10
// mm; with 4000 edges 16, but the eval's screwdriver and cup lost (their
// sides and outline read among twice the texture edges); more edges at
// 480x360 (1500) and 320x240 (2000), beside the second look, lost. Edge-max
// reads no tool's end and keeps edge motion's default: with 2000, its robust
// estimates in tipflow eval went from 6.7 to 15.0 px on the bottle.
constexpr double kEdgesPerWidth = 1000.0 / 320.0;
// Frames narrower than this get the second look (small_frames_upscale);
// the rest keep edges by their width (edges_kept).
bool small_frames(int width) { return width < kPriorWidth; }
const int kDefaultMaxEdges = tipflow::edge_motion::Params{}.max_edges;

// The edges edge motion keeps per frame: --max-edges, or in robust
// multi-scale mode the rule above, for frames `seq_width` px wide detected at
// `working_width` px; 0: edge motion's own default.
int edges_kept(const DetectOptions& o, int seq_width, int working_width) {
  if (o.max_edges > 0) return o.max_edges;
  if (!o.robust || o.detector != "tip_voter" || small_frames(seq_width)) return 0;
  const int seen = std::min(seq_width, working_width);
  return std::max(kDefaultMaxEdges, static_cast<int>(std::lround(kEdgesPerWidth * seen)));
}

// The graph of one pass. Paper: no pose anywhere, one candidate. Robust: the
// pose feeds the gate and the detector; pass 2 adds the fixed estimate.
std::string detect_graph(const DetectOptions& o, int width, int max_edges, const std::string& sink,
                         const std::optional<Eigen::Vector3d>& tip, bool keep_edges, bool record,
                         const std::string& replay) {
  std::ostringstream g;
  g << "name: detect\ncomponents:\n";
  if (tip)
    g << "  estimate: {type: detect_fixed_estimate, params: {tip_hand: [" << tip->x() << ", " << tip->y() << ", "
      << tip->z() << "]}}\n";
  // The source of edge sets and poses: the camera and edge motion, or pass 1's recording.
  const std::string edges = replay.empty() ? "edges.edges" : "replay.edges";
  const std::string pose = replay.empty() ? "camera.pose" : "replay.pose";
  if (replay.empty()) {
    g << "  camera: {type: camera, params: {backend: sequence, path: " << quoted(o.sequence.string())
      << ", max_width: " << o.max_width << ", upscale: " << o.upscale << "}}\n";
    g << "  edges: {type: edge_motion, params: {gate: " << (o.robust ? "true" : "false");
    if (o.coarse_radius > 0) g << ", coarse_search_radius: " << o.coarse_radius;
    if (max_edges > 0) g << ", max_edges: " << max_edges;
    g << "}}\n";
  } else {
    g << "  replay: {type: detect_edge_replay, params: {recording: " << quoted(replay) << "}}\n";
  }
  g << "  tip: {type: " << o.detector << ", params: {top_k: " << (o.robust ? o.top_k : 1);
  // The re-detection prior is given for 640 px wide frames. A 3D error of
  // the previous pass's estimate shows as fewer pixels in smaller frames, so
  // the prior narrows with them, but only as the square root of the width:
  // linear scaling held pass 1's estimate too firmly on the shared sample
  // (320x240: 5.3 mm instead of 1.1), none let later passes drift on
  // simulated 320x240 sequences (bottle 13-16 mm instead of 7-10).
  const double px = std::sqrt(width / kPriorWidth);
  if (o.robust) g << ", prior_radius: " << o.prior_radius * px << ", prior_sigma: " << o.prior_sigma * px;
  if (o.robust && o.detector == "tip_voter") g << ", refine: true";
  if (tip && o.detector == "tip_voter")
    g << ", r_max: " << kRMaxFraction * width << ", scale_exponent: " << o.scale_exponent;
  g << "}}\n";
  g << "  sink: {type: detect_collector, params: {sink: " << quoted(sink) << "}}\n";
  g << "connections:\n  - " << edges << " -> tip.edges\n  - tip.detection -> sink.detection\n";
  if (replay.empty()) g << "  - camera.image -> edges.image\n";
  if (replay.empty() && o.robust) g << "  - camera.pose -> edges.hand_pose\n";
  if (o.robust) g << "  - " << pose << " -> tip.pose\n";
  if (tip) g << "  - estimate.estimate -> tip.estimate\n";
  if (keep_edges || record) g << "  - " << edges << " -> sink.edges\n";
  if (record) g << "  - " << pose << " -> sink.pose\n";
  return g.str();
}

// Runs one pass; throws std::runtime_error when the graph is invalid or fails.
// `replay` (a pass that recorded) gives the edge sets and poses; without it
// the pass reads the sequence, and records them when `record` is set.
Sink run_pass(const DetectOptions& o, const po::variables_map& vm, const sio::Sequence& seq, const std::string& label,
              const std::optional<Eigen::Vector3d>& tip, bool keep_edges, const Sink* replay = nullptr,
              bool record = false) {
  Sink sink;
  sink.frames = seq.frames.size();
  sink.progress = o.progress;
  sink.label = label;
  sink.keep_edges = keep_edges;
  if (record && !replay) sink.recording = std::make_shared<Recording>();
  const cv::Size fitted = fitted_size(seq.camera.width, seq.camera.height, o.max_width, o.upscale);
  sink.sx = static_cast<double>(fitted.width) / seq.camera.width;
  sink.sy = static_cast<double>(fitted.height) / seq.camera.height;
  sink.width = seq.camera.width;
  sink.height = seq.camera.height;
  if (o.robust) sink.border_px = o.border * std::max(seq.camera.width, seq.camera.height);
  const std::string id = "detect-" + label, replay_id = "detect-replay-" + label;
  {
    std::lock_guard lk(g_sinks_m);
    g_sinks[id] = &sink;
    if (replay) g_recordings[replay_id] = replay->recording;
  }
  struct Unregister {
    std::string id, replay_id;
    ~Unregister() {
      std::lock_guard lk(g_sinks_m);
      g_sinks.erase(id);
      g_recordings.erase(replay_id);
    }
  } unregister{id, replay_id};
  Registry& registry = load_registry(vm);
  LoadOptions lo;
  lo.sets = o.sets;
  // A replayed pass has no camera and no edge motion (their output is the
  // recording): their settings took effect in the pass that recorded.
  if (replay)
    std::erase_if(lo.sets, [](const std::string& s) { return s.starts_with("camera.") || s.starts_with("edges."); });
  const int max_edges = edges_kept(o, seq.camera.width, fitted.width);
  if (!replay && max_edges > 0 && max_edges != kDefaultMaxEdges)
    std::cerr << "tipflow detect" << (label.empty() ? "" : " (" + label + ")") << ": edge motion keeps " << max_edges
              << " edges per frame\n";
  const std::string text = detect_graph(o, fitted.width, max_edges, id, tip, keep_edges, sink.recording != nullptr,
                                        replay ? replay_id : std::string());
  const ResolvedGraph graph = resolve_graph(parse_graph(text, "detect-graph", lo), registry);
  RunOptions ro;
  ro.deterministic = true;
  Executor ex(graph, registry, ro);
  const RunResult r = ex.run();
  if (r.exit_code != 0) throw std::runtime_error("the detection graph failed: " + r.reason);
  return sink;
}

std::vector<sio::FrameDetections> to_rows(const Sink& s, bool has_scale) {
  std::vector<sio::FrameDetections> out;
  for (const auto& [frame, cands] : s.candidates) {
    if (cands.empty()) continue;
    sio::FrameDetections fd;
    fd.frame = static_cast<int>(frame);
    for (const auto& c : cands) {
      sio::DetectionRow r;
      r.frame = fd.frame;
      r.u = c.u;
      r.v = c.v;
      if (has_scale && c.scale > 0) r.scale_px = c.scale;
      r.score = c.score;
      fd.candidates.push_back(r);
    }
    out.push_back(std::move(fd));
  }
  return out;
}

est::Camera camera_of(const sio::Sequence& seq) { return {seq.camera.K, seq.camera.width, seq.camera.height}; }

// Pass 1's candidates -> the estimator (paper §3.2), which prefers the most
// distal well-supported optimum; nullopt (with the reason) if it cannot.
// `quiet`: a failed estimate is the caller's to report.
std::optional<est::Estimate> estimate(const sio::Sequence& seq, const Sink& pass1,
                                      const std::optional<Eigen::Vector3d>& previous, const est::Config& config,
                                      bool quiet = false) {
  std::vector<est::Observation> obs;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    est::Observation o;
    o.T_cam_hand.matrix() = seq.frames[i].T_cam_hand;
    if (const auto it = pass1.candidates.find(i); it != pass1.candidates.end())
      for (const auto& c : it->second) o.candidates.push_back({c.u, c.v, c.scale, c.score});
    obs.push_back(std::move(o));
  }
  try {
    std::vector<Eigen::Vector3d> starts;
    if (previous) starts.push_back(*previous);
    return est::estimate_tip(camera_of(seq), obs, config, starts);
  } catch (const est::EstimatorError& e) {
    if (!quiet) std::cerr << "tipflow detect: note: no estimate (" << e.what() << "); keeping the last pass's candidates\n";
    return std::nullopt;
  }
}

// With `profile`, each frame's move then follows where that frame's own
// pixels put the end (estimator/end_profile.hpp): the axis's end always, its
// sides' midline where they are seen. Not for a rim: a cup's rolled lip has
// two edges a few pixels apart, and the stronger one changes round the rim
// (measured on the simulated cup: a mean prediction error of 1.45 px instead
// of 0.98).
// The axis the end was moved along: the fit's, when it was taken.
const Eigen::Vector3d& end_axis(const est::ToolEnd& end) { return end.fit ? end.fit->axis : end.axis; }

// Returns how many frames showed the outline's end.
int follow_end_in_images(const sio::Sequence& seq, const est::Camera& cam, const est::ToolEnd& end,
                         const Eigen::Vector3d& to, std::map<std::uint64_t, Eigen::Vector2d>& shift) {
  est::EndModel model;
  model.end = to;
  model.axis = end_axis(end);
  model.face_radius = end.fit ? end.fit->face_radius : 0.0;
  model.dome_radius = end.fit ? end.fit->dome_radius : 0.0;
  model.width = end.fit ? end.fit->width : end.width_seen;  // a declined fit may still have seen the width
  // Each frame's PNG is decoded once more, which is nearly all of this
  // step's time: the frames are shared out among the cores.
  std::vector<std::uint64_t> frames;
  for (const auto& [frame, move] : shift) frames.push_back(frame);
  std::vector<std::optional<est::FrameProfile>> read(frames.size());
  const std::size_t workers =
      std::max<std::size_t>(1, std::min<std::size_t>(std::thread::hardware_concurrency(), frames.size()));
  std::vector<std::future<void>> done;
  for (std::size_t w = 0; w < workers; ++w)
    done.push_back(std::async(std::launch::async, [&, w] {
      for (std::size_t i = w; i < frames.size(); i += workers) {
        Eigen::Isometry3d T;
        T.matrix() = seq.frames[frames[i]].T_cam_hand;
        read[i] = est::profile_end(seq.load_image(frames[i]), cam, T, model);
      }
    }));
  for (auto& f : done) f.get();  // rethrows a frame's decoding error
  std::map<std::uint64_t, est::FrameProfile> profiles;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (read[i]) profiles[frames[i]] = *read[i];
  int sided = 0;
  for (const auto& [frame, m] : est::profile_moves(profiles, {}, &sided)) shift[frame] += m;
  std::cerr << "tipflow detect: end in the images: the outline's end found in " << profiles.size() << " of "
            << shift.size() << " frames, the sides' midline in " << sided << "\n";
  return static_cast<int>(profiles.size());
}

// The voter's maximum is the centre of the disc that fits the tool's end,
// about a tip radius inside it (estimator/tool_end.hpp): estimate that centre,
// fit the tool's axis to the final pass's edges (or, with `rim`, the end's
// rim when they show no axis: estimator/rim.hpp), and move every frame's
// candidates by the projection of the 3D shift to the end. The candidates are
// left alone, with a note, when that cannot be done (nullopt).
std::optional<est::EndCorrection> correct_to_tool_end(const sio::Sequence& seq, const est::Estimate& e,
                                                     const est::EndOptions& options, bool profile, Sink& s) {
  const est::Camera cam = camera_of(seq);
  std::vector<est::EdgeFrame> frames;
  for (const auto& [frame, cands] : s.candidates) {
    const auto edges = s.edges.find(frame);
    if (cands.empty() || edges == s.edges.end() || frame >= seq.frames.size()) continue;
    est::EdgeFrame f;
    f.T_cam_hand.matrix() = seq.frames[frame].T_cam_hand;
    f.edges.reserve(edges->second.size());
    for (const auto& m : edges->second) f.edges.push_back({m.x, m.y, m.theta, m.weight});
    frames.push_back(std::move(f));
  }
  std::string why;
  const auto end = est::correct_end(cam, frames, e, options, &why);
  if (!end) {
    std::cerr << "tipflow detect: note: no tool-end correction: " << why << "\n";
    s.end_declined = true;
    return std::nullopt;
  }
  std::map<std::uint64_t, Eigen::Vector2d> shift;
  for (const auto& [frame, cands] : s.candidates) {
    if (cands.empty() || frame >= seq.frames.size()) continue;
    Eigen::Isometry3d T;
    T.matrix() = seq.frames[frame].T_cam_hand;
    try {
      shift[frame] = est::predict(cam, T, end->to) - est::predict(cam, T, end->from);
    } catch (const est::EstimatorError&) {
      std::cerr << "tipflow detect: note: no tool-end correction: the end is behind the camera in frame " << frame
                << "\n";
      return std::nullopt;
    }
  }
  if (profile && end->end) {
    s.outline_ends = follow_end_in_images(seq, cam, *end->end, end->to, shift);
    s.profiled_frames = static_cast<int>(shift.size());
  }
  for (auto& [frame, cands] : s.candidates)
    if (const auto it = shift.find(frame); it != shift.end())
      for (auto& k : cands) {
        k.u += it->second.x();
        k.v += it->second.y();
      }
  std::cerr << "tipflow detect: tool end: " << end->note << "\n";
  s.at_tool_end = true;
  if (end->end) {
    s.end_frames = static_cast<int>(frames.size());
    if (options.centre) s.sides_seen = end->end->centred_frames;
    s.end_axis = end_axis(*end->end).normalized();
    s.axis_frames = end->end->frames;
    s.end_sides_width = end->end->sides_width;
    s.disc_axis_frames = end->end->disc_axis_frames;
  }
  if (end->rim) {
    s.rim_on_edges = end->rim->on_edges;
    s.rim_radius = end->rim->radius;
  }
  return end;
}

// Pass 2's candidates first, then pass 1's that are not near one of them.
Sink merge(Sink pass2, const Sink& pass1, int top_k, double radius) {
  for (auto& [frame, cands] : pass2.candidates) {
    const auto it = pass1.candidates.find(frame);
    if (it == pass1.candidates.end()) continue;
    for (const auto& c : it->second) {
      if (static_cast<int>(cands.size()) >= top_k) break;
      const bool near = std::any_of(cands.begin(), cands.end(),
                                    [&](const tv::Candidate& k) { return std::hypot(k.u - c.u, k.v - c.v) < radius; });
      if (!near) cands.push_back(c);
    }
  }
  return pass2;
}

// tipflow, beyond the paper: the tip is held in the hand, so it moves as the
// hand does, and the robot knows how the hand moved. A 3D point x of {H}
// that lines up with candidates on something else, a person walking behind
// the tool or a textured patch of background, is well supported and can be
// the most distal optimum, but what lies at its projection does not move as
// x would. Pass 1's recorded edges carry their measured motion and its
// covariance (edge_motion, §3.1): in each frame pair, the edges near x's
// projection (within the tool end's size) whose motion tells x's predicted
// motion from standing still (3 sigma apart) are asked which of the two they
// show. At least kAgreeingEdges of them moving as x would: x moves with the
// hand in that pair; as many telling and none of them moving so: it does
// not; otherwise (one edge, or some each way) the pair gives no verdict.
// The verdicts are weighed as evidence: a point held in the hand moves in a
// share kHeldShare of its pairs, anything else in kOtherShare, and the log
// likelihood ratio of the two over x's pairs decides. A start is refused
// when it is below -kEvidence (e^2, about 7 to 1 against its being held,
// over at least kMotionPairs pairs), and a point is put in its place only
// where the ratio leans the other way (above 0: a point with no verdict at
// all does not).
//
// Measured on pass 1's well-supported optima of 279 simulated sequences and
// 23 subsets cut from the shared sample, each pair's verdict as above: the
// 193 within 15 mm of the truth with 5 or more verdicts moved with the hand
// in a median share of 1.00 (10th percentile 0.88; the lowest, thin
// screwdriver blades, 24 of 41); the 20 on the person walking behind, in
// the sample's subsets, in a median of 0.28 (at most 6 of 11), and a point
// beside a bottle where clutter candidates of 79 frames line up (cbset
// bottle-91) in 1 of 5. Every optimum within 15 mm of the truth has a log
// ratio of +1.2 or more (1 of 1 pairs); the person's, -0.7 to -24.5.
constexpr int kAgreeingEdges = 2;
constexpr int kMotionPairs = 5;
constexpr double kHeldShare = 0.85;
constexpr double kOtherShare = 0.25;
constexpr double kEvidence = 2.0;
// The predicted motion's own uncertainty [px^2]: the kinematic gate's.
const double kMotionVariance = std::pow(tipflow::edge_motion::Params{}.gate_sigma_px, 2);
constexpr double kMotionChi2 = 9.0;      // 3 sigma, squared
constexpr double kNearEnd = 0.03;        // edges this near x [of the frame's width], at least...
constexpr double kNearEndRadii = 1.5;    // ...or within this many detected tip radii (a cup's rim)

struct HandMotion {
  int pairs = 0;     // frame pairs with a verdict
  int agreeing = 0;  // of them, the pairs where x moves with the hand
  // log P(verdicts | held in the hand) / P(verdicts | something else)
  double log_ratio() const {
    return agreeing * std::log(kHeldShare / kOtherShare) +
           (pairs - agreeing) * std::log((1.0 - kHeldShare) / (1.0 - kOtherShare));
  }
  // Refused on evidence that it does not move with the hand...
  bool apart() const { return pairs >= kMotionPairs && log_ratio() < -kEvidence; }
  // ...and a replacement taken only where the evidence leans to its being held.
  bool moves() const { return log_ratio() > 0.0; }
  std::string text() const {
    return std::to_string(agreeing) + " of the " + std::to_string(pairs) + " frame pairs that tell";
  }
};

// x's HandMotion over pass 1's recording; the tool end's size is the median
// radius of the candidates that x explains (within 3 sigma_t of it).
HandMotion hand_motion(const sio::Sequence& seq, const Sink& pass1, const DetectOptions& o, const Eigen::Vector3d& x) {
  HandMotion m;
  if (!o.hand_motion || !pass1.recording) return m;
  const est::Camera cam = camera_of(seq);
  std::vector<double> radii;
  for (const auto& [frame, cands] : pass1.candidates) {
    if (frame >= seq.frames.size()) continue;
    Eigen::Isometry3d T;
    T.matrix() = seq.frames[frame].T_cam_hand;
    if ((T * x).z() < est::kMinViewDepth) continue;
    const Eigen::Vector2d q = est::predict(cam, T, x);
    for (const auto& c : cands)
      if (std::hypot(c.u - q.x(), c.v - q.y()) < 3.0 * o.estimate.sigma_t_px) {
        if (c.scale > 0) radii.push_back(c.scale);
        break;
      }
  }
  double radius = 0.0;  // [of the sequence's width]
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    radius = kNearEndRadii * radii[radii.size() / 2] / seq.camera.width;
  }
  radius = std::max(radius, kNearEnd);
  const Recording& rec = *pass1.recording;
  for (std::size_t i = 1; i < rec.size(); ++i) {
    const auto& [edges, pose] = rec[i];
    const auto& prev = rec[i - 1].second;
    if (!edges || !pose || !prev || edges->edges().empty()) continue;
    Eigen::Matrix3d K;
    for (int e = 0; e < 9; ++e) K(e / 3, e % 3) = edges->K()[e];
    const Eigen::Vector3d now = hand_pose(*pose) * x, before = hand_pose(*prev) * x;
    if (now.z() < est::kMinViewDepth || before.z() < est::kMinViewDepth) continue;
    const Eigen::Vector2d p = (K * now).hnormalized(), delta = p - (K * before).hnormalized();
    const double r = radius * static_cast<double>(edges->width()), r2 = r * r;
    int telling = 0, agreeing = 0;
    for (const auto& e : edges->edges()) {
      const double ex = e.x() - p.x(), ey = e.y() - p.y();
      if (ex * ex + ey * ey > r2) continue;
      const Eigen::Matrix2d S{{e.cov()[0] + kMotionVariance, e.cov()[1]}, {e.cov()[1], e.cov()[2] + kMotionVariance}};
      const Eigen::Matrix2d S_inv = S.inverse();
      if (delta.dot(S_inv * delta) < kMotionChi2) continue;  // along this edge, x's motion looks like none
      ++telling;
      const Eigen::Vector2d d(e.dx(), e.dy()), off = d - delta;
      const double to_x = off.dot(S_inv * off);
      agreeing += to_x < kMotionChi2 && to_x < d.dot(S_inv * d);
    }
    // At least kAgreeingEdges moving as x would: it does; at least as many
    // telling and none of them: it does not; otherwise no verdict.
    if (agreeing >= kAgreeingEdges) ++m.pairs, ++m.agreeing;
    else if (agreeing == 0 && telling >= kAgreeingEdges) ++m.pairs;
  }
  return m;
}

// Every frame's pose, for est::only_deeper_along_sight.
std::vector<Eigen::Isometry3d> poses_of(const sio::Sequence& seq) {
  std::vector<Eigen::Isometry3d> out;
  for (const auto& f : seq.frames) {
    Eigen::Isometry3d T;
    T.matrix() = f.T_cam_hand;
    out.push_back(T);
  }
  return out;
}

// A sharp tip is a poor disc: on a screwdriver the voter's five best answers
// lie on the textured handle in most frames of pass 1, while the edge with the
// most significant motion (the 2005 detector) is the blade's end. Both first
// estimates are made, and the paper's assumption that the tip is the most
// distal moving part chooses: edge-max's is taken only when it lies clearly
// farther from the hand, out along the same tool (est::farther_along_same_tool:
// edge-max also finds the forearm); the re-detection passes stay the voter's.
// (Weaving edge-max's candidates into the voter's list instead pulled broad
// tips' first estimates onto their rims, measured.)
std::optional<est::Estimate> more_distal_start(const DetectOptions& o, const po::variables_map& vm,
                                               const sio::Sequence& seq, const Sink& pass1,
                                               std::optional<est::Estimate> voter, const std::string& tag) {
  DetectOptions alt = o;
  alt.detector = "edge_max_detector";
  const auto edge_max =
      estimate(seq, run_pass(alt, vm, seq, "pass 1 (edge-max)" + tag, std::nullopt, false, &pass1), std::nullopt,
               o.estimate);
  if (!edge_max) return voter;
  if (voter && !est::clearly_more_distal(*edge_max, *voter)) return voter;
  if (const HandMotion m = voter ? hand_motion(seq, pass1, o, edge_max->tip_hand) : HandMotion{}; m.apart()) {
    std::cerr << "tipflow detect: the edge-max first estimate [" << edge_max->tip_hand.transpose()
              << "] m is farther from the hand but does not move with it (as it would in " << m.text()
              << "); re-detection starts from the voter's\n";
    return voter;
  }
  if (voter && !est::farther_along_same_tool(*edge_max, *voter)) {
    std::cerr << "tipflow detect: the edge-max first estimate [" << edge_max->tip_hand.transpose()
              << "] m is farther from the hand but " << std::lround(est::angle_from_hand_deg(*edge_max, *voter))
              << " deg away from the voter's ["
              << voter->tip_hand.transpose() << "] m (over " << est::kSameToolAngleDeg
              << "): another part moving with the hand, not the same tool's end; re-detection starts from the voter's\n";
    return voter;
  }
  // Farther only along the voter's line of sight: the same thing seen at
  // another depth, which is no farther tool end. Edge-max's detections lie
  // along the tool's outline, not at one point, and an optimum of them can
  // slide along the lines of sight; the voter's disc is the better-placed
  // (docs/results-perception.md, twenty-fifth session). Two starts within a
  // tool end's width of each other may both be that end: the rules above
  // decide between them, as before.
  if (double sight = 0; voter && est::only_deeper_along_sight(poses_of(seq), edge_max->tip_hand, voter->tip_hand, &sight)) {
    std::cerr << "tipflow detect: the edge-max first estimate [" << edge_max->tip_hand.transpose() << "] m lies "
              << std::lround(1000 * (edge_max->tip_hand - voter->tip_hand).norm()) << " mm from the voter's ["
              << voter->tip_hand.transpose() << "] m, " << std::lround(sight) << " deg from its line of sight (under "
              << est::kAlongSightDeg
              << "): the same thing at another depth, not a farther end; re-detection starts from the voter's\n";
    return voter;
  }
  std::cerr << "tipflow detect: the edge-max first estimate [" << edge_max->tip_hand.transpose()
            << "] m is the more distal one; re-detection starts there\n";
  return edge_max;
}

void write_debug_images(const sio::Sequence& seq, const Sink& s, const fs::path& dir) {
  fs::create_directories(dir);
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    cv::Mat img = seq.load_image(i), bgr;
    if (img.channels() == 1) cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
    else bgr = img;
    bgr = bgr * 0.6;
    const auto e = s.edges.find(i);
    const auto c = s.candidates.find(i);
    tv::draw_overlay(bgr, e == s.edges.end() ? std::span<const tv::VotingEdge>() : std::span(e->second),
                     c == s.candidates.end() ? std::span<const tv::Candidate>() : std::span(c->second));
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    if (!cv::imwrite((dir / name).string(), bgr)) throw std::runtime_error("cannot write " + (dir / name).string());
  }
}

void add_detect_options(po::options_description& desc) {
  desc.add_options()("help,h", "show this help")("sequence", po::value<std::string>()->required(),
                                                  "sequence directory (tipflow-sequence/1; its truth is never read)")(
      "detector", po::value<std::string>()->default_value("multiscale"),
      "multiscale (the tip_voter of §4) or edge-max (the 2005 baseline, edge_max_detector)")(
      "mode", po::value<std::string>()->default_value("robust"),
      "paper: §3.1 + §4 exactly, one row per frame; robust: kinematic gate, up to --top-k candidates per frame "
      "best first, sub-pixel maxima, and a second pass near the tip predicted by a first 3D estimate")(
      "out", po::value<std::string>()->required(), "detections CSV to write (frame,u,v,scale_px,score)")(
      "top-k", po::value<int>()->default_value(5), "robust: candidates per frame")(
      "passes", po::value<int>()->default_value(3),
      "robust: detection passes; pass n > 1 re-detects near the tip estimated from pass n-1 (1 = no re-detection)")(
      "prior-radius", po::value<double>()->default_value(40.0),
      "robust: re-detection keeps candidates within this distance of the predicted tip [px of 640 px wide frames; "
      "scaled with the square root of the working width]")(
      "prior-sigma", po::value<double>()->default_value(10.0),
      "robust: re-detection weights candidates by a Gaussian of this sigma around the predicted tip [px of 640 px "
      "wide frames, scaled alike]; 0 = none")(
      "scale-exponent", po::value<double>()->default_value(0.85),
      "robust, multiscale: re-detection weights plane s by (r_s/r_1)^x against the pull toward r_min")(
      "end-correction", po::value<double>()->default_value(1.0),
      "robust, multiscale: move the final candidates from the voter's disc centre to the tool's end, along the "
      "tool by this many times the outline's measured extent beyond the centre (tip radii where it is not seen; "
      "0 = off)")(
      "end-centring", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-correction: first move them across the tool onto its axis line, the midline "
      "of its two sides (on or off)")(
      "end-fit", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-correction: then refine the end from every frame at once: where each "
      "frame's outline ends and where its sides' midline lies, with the reach of a flat end face or a rounded "
      "end (whichever fits better) and the axis's tilt toward the camera (estimator/tool_end.hpp, fit_end; on or "
      "off)")(
      "end-rim", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-correction: when the images show no axis along the tool (a broad end whose "
      "rim outvotes its sides, as a cup's), fit the end's rim as a circle in the hand frame and move to its centre; "
      "and where the axis is doubtful (fewer than half the frames agree on it, or its sides near the end lie over "
      "40 mm apart), take a rim no wider than 60 mm with 45 % of its points on edges instead; where the images "
      "show no axis and the rim near the ray from the hand has under 45 % on edges, its normal is looked for widely "
      "too, and that rim taken at 45 % or more (on or off)")(
      "end-profile", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-correction and an axis: then follow the end in each frame's own pixels: "
      "the strongest grey-level step along the projected axis near the end, and the tool's two sides just behind "
      "it (estimator/end_profile.hpp; on or off)")(
      "end-relook", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-correction: where fewer than half the frames agree on the tool's axis that "
      "the end was moved along (a disc centre on a bottle's broad body), run the re-detection passes again from "
      "that end, and keep their end when 1.5 times as many frames, and 10 more, agree on its axis (on or off)")(
      "end-retry", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-profile: when the end's outline shows in under 10 % of the frames (what "
      "runs on out of view, as a forearm, has no end), or the images show no tool's end there at all (neither an "
      "axis nor a rim), re-detect from the first estimate's next most distal "
      "well-supported optimum (or, with none, the estimate of pass 1's candidates less the rejected point's), at "
      "most twice, and keep the one whose end shows in the most frames, an end on an axis most frames agree on, "
      "its sides no fist's, before one on a doubtful axis (a first shown in 90 % of them ends the "
      "retries; with none seen, a retry that reached a rim), dropping the rejected points' candidates (on or off)")(
      "fuse-edge-max", po::value<std::string>()->default_value("on"),
      (std::string("robust, multiscale: also estimate from edge-max's first pass, and re-detect near it when it is "
                   "clearly the more distal tip, out along the same tool (within ") +
       std::to_string(std::lround(est::kSameToolAngleDeg)) + " deg of the voter's, seen from the hand) (on or off)")
          .c_str())(
      "hand-motion", po::value<std::string>()->default_value("on"),
      "robust, with --passes > 1: re-detect only from a first estimate that moves with the hand: in each frame "
      "pair, do the edges near it (pass 1's, with their measured motion) move as it would, held in the hand, or "
      "stand still? One that, over 5 or more pairs with a verdict, is 7 to 1 or more against being held (a "
      "person walking behind, background candidates lined up) gives way to the most distal well-supported "
      "optimum whose evidence leans to being held, or with none to the estimate without the candidates near "
      "those that do not, and is no start for --fuse-edge-max or --end-retry either (on or off)")(
      "small-frames", po::value<std::string>()->default_value("on"),
      "robust, multiscale, with --end-correction and --end-centring, frames under 640 px wide and detected at "
      "full size, where the tool's end was found but fewer than half the frames show both its sides: detect "
      "again on them enlarged 1.5 times (at most to 640 px), and keep those detections when they found a tool's "
      "end and their estimate lies 5-50 mm farther from the hand, within 30 deg: a thin tool's end that the "
      "small frames lose; or within 5 mm as far, when their end's outline shows in 15 % more of the frames. "
      "Before those rules, what the ends are: a rim over 60 mm in radius is the fist's, no tool's end (where it "
      "is the first look's, the enlarged look's end is kept when its outline shows and most frames agree on its "
      "axis); a rim no wider beats an axis that fewer than half the frames agree on, or whose sides near its end lie "
      "over 40 mm apart (the fist's and the end's), in either look; of two such rims with 45 % of their points on "
      "edges or more, one over 1.2 times the other's radius and on no fewer points is the end, the other clear or "
      "not; one with 45 % or more beats one on 10 points fewer. Where most frames show both sides only because "
      "they are the fist's (over 40 mm apart), the second look is made too, and its end kept when it is a rim with "
      "45 % of its points on edges or more, or rests on an axis that most frames agree on, with sides no fist's and "
      "its outline in most frames (on or off)")(
      "border", po::value<double>()->default_value(0.02),
      "robust: drop candidates whose disc comes within this fraction of the frame's larger side (or half its "
      "radius) of the frame's edge: what the frame cuts off, like the forearm, ends there as bluntly as a tool "
      "(0 = off)")(
      "max-width", po::value<int>()->default_value(0),
      "detect on frames resized to at most this width (0 = full size); detections are always written in the "
      "sequence's own pixels")(
      "max-edges", po::value<int>()->default_value(0),
      "edges that edge motion keeps per frame (of Canny's, evenly in raster order); 0 = robust multi-scale, frames "
      "640 px wide or more (which get no second look, --small-frames): 1000 per 320 px of the width they are detected at "
      "(2000 at 640x480, never under 1000); else edge motion's 1000")(
      "motion-px", po::value<double>()->default_value(8.0),
      "robust: where the hand's median motion between frames, predicted from the poses, exceeds this [px], block "
      "matching (+-7 px) searches a half-resolution level first, up to +-23 px; beyond, the frames are also scaled "
      "down; 0 = off")(
      "debug-dir", po::value<std::string>(),
      "write one overlay PNG per frame here: edges coloured by weight, candidates, the tip circle at its scale")(
      "set", po::value<std::vector<std::string>>()->composing(),
      "COMPONENT.KEY=VALUE for the detection graph (components camera, edges, tip; not the camera's max_width, "
      "upscale, path or backend, nor edges.max_edges, which are detect's own), e.g. --set tip.r_min=5")(
      "progress", po::value<std::string>()->default_value("auto"), "progress bar on stderr: auto (a terminal), on, off");
  add_plugin_options(desc);
}

DetectOptions options_from(const po::variables_map& vm) {
  DetectOptions o;
  o.sequence = vm["sequence"].as<std::string>();
  o.out = vm["out"].as<std::string>();
  if (vm.count("debug-dir")) o.debug_dir = vm["debug-dir"].as<std::string>();
  const std::string det = vm["detector"].as<std::string>(), mode = vm["mode"].as<std::string>();
  if (det == "multiscale") o.detector = "tip_voter";
  else if (det == "edge-max") o.detector = "edge_max_detector";
  else throw std::invalid_argument("unknown --detector '" + det + "' (multiscale or edge-max)");
  if (mode != "paper" && mode != "robust") throw std::invalid_argument("unknown --mode '" + mode + "' (paper or robust)");
  o.robust = mode == "robust";
  o.top_k = vm["top-k"].as<int>();
  if (o.top_k < 1) throw std::invalid_argument("--top-k must be at least 1");
  o.passes = vm["passes"].as<int>();
  o.prior_radius = vm["prior-radius"].as<double>();
  o.prior_sigma = vm["prior-sigma"].as<double>();
  o.scale_exponent = vm["scale-exponent"].as<double>();
  o.end.factor = vm["end-correction"].as<double>();
  o.border = vm["border"].as<double>();
  if (!(o.border >= 0) || o.border >= 0.25) throw std::invalid_argument("--border must be in [0, 0.25)");
  o.estimate.body = robot_hand_body(vm, "detect");
  o.max_width = vm["max-width"].as<int>();
  if (o.max_width < 0 || (o.max_width > 0 && o.max_width < 64)) throw std::invalid_argument("--max-width is 0 or at least 64");
  o.max_edges = vm["max-edges"].as<int>();
  if (o.max_edges < 0) throw std::invalid_argument("--max-edges must be 0 (the default rule) or a number of edges");
  o.motion_px = vm["motion-px"].as<double>();
  if (!(o.motion_px >= 0)) throw std::invalid_argument("--motion-px must be >= 0");
  o.fuse_edge_max = on_off(vm, "fuse-edge-max");
  o.hand_motion = on_off(vm, "hand-motion");
  o.small_frames_look = on_off(vm, "small-frames");
  o.end.centre = on_off(vm, "end-centring");
  o.end.fit = on_off(vm, "end-fit");
  o.end.rim = on_off(vm, "end-rim");
  o.end_profile = on_off(vm, "end-profile");
  o.end_retry = on_off(vm, "end-retry");
  o.end_relook = on_off(vm, "end-relook");
  if (!(o.end.factor >= 0) || o.end.factor > 3) throw std::invalid_argument("--end-correction must be in [0, 3]");
  if (o.prior_radius < 0 || o.prior_sigma < 0) throw std::invalid_argument("--prior-radius and --prior-sigma must be >= 0");
  if (o.passes < 1) throw std::invalid_argument("--passes must be at least 1");
  if (vm.count("set")) o.sets = vm["set"].as<std::vector<std::string>>();
  // The frames' size is detect's to choose: it maps the rows back to the
  // sequence's pixels by it, and a size set behind its back would shift them.
  for (const auto& s : o.sets) {
    for (const char* key : {"camera.max_width=", "camera.upscale=", "camera.path=", "camera.backend="})
      if (s.starts_with(key))
        throw std::invalid_argument("--set " + s + ": " + std::string(key, std::strlen(key) - 1) +
                                    " is tipflow detect's own (the frames' size and source; use --max-width, "
                                    "--small-frames or SEQ_DIR)");
    if (s.starts_with("edges.max_edges="))
      throw std::invalid_argument("--set " + s + ": edges.max_edges is tipflow detect's own (it depends on the "
                                  "frames' width); use --max-edges");
  }
  const std::string p = vm["progress"].as<std::string>();
  if (p != "auto" && p != "on" && p != "off") throw std::invalid_argument("--progress is auto, on or off");
  o.progress = p == "on" || (p == "auto" && isatty(STDERR_FILENO));
  return o;
}

// The block matching of edge motion searches +-7 px, and the voter's radii are
// in pixels: a sequence whose tool moves much more per frame than the paper's
// (a larger image, a faster arm) needs a wider search. The robot knows how its
// hand moved, so the motion is predicted before any image is read: the median
// over frame pairs of the largest displacement of the hand origin and six
// points 0.2 m from it (where a held tool's tip is). Robust mode then sets
// `o.coarse_radius`, the half-resolution search block matching needs, and
// scales the frames down only when that would exceed kMaxCoarse. Returns the
// width to detect at, 0 for full size.
int working_width(const sio::Sequence& seq, DetectOptions& o) {
  int width = o.max_width;
  if (!o.robust || o.motion_px <= 0 || seq.frames.size() < 2) return width;
  const est::Camera cam = camera_of(seq);
  std::vector<Eigen::Vector3d> points = {Eigen::Vector3d::Zero()};
  for (int a = 0; a < 3; ++a)
    for (const double sgn : {0.2, -0.2}) points.push_back(sgn * Eigen::Vector3d::Unit(a));
  std::vector<double> motion;
  for (std::size_t i = 1; i < seq.frames.size(); ++i) {
    Eigen::Isometry3d A, B;
    A.matrix() = seq.frames[i - 1].T_cam_hand;
    B.matrix() = seq.frames[i].T_cam_hand;
    double m = 0;
    for (const auto& p : points) {
      try {
        m = std::max(m, (est::predict(cam, B, p) - est::predict(cam, A, p)).norm());
      } catch (const est::EstimatorError&) {
      }  // behind the camera in one of the two frames: not seen moving
    }
    motion.push_back(m);
  }
  std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
  // At the width the frames are published at (capacity or --max-width).
  const double w0 = fitted_size(seq.camera.width, seq.camera.height, width, o.upscale).width;
  const double median = motion[motion.size() / 2] * w0 / seq.camera.width;
  if (median <= o.motion_px) return width;
  // Up to kMaxCoarse, block matching searches a half-resolution level first
  // (range +-(2 Rc + 7) px for a margin of 1/4 over the median) at full
  // size: downscaling would shrink a small tip below the voter's r_min.
  // Beyond that, the frames are scaled down as well.
  const int needed = static_cast<int>(std::ceil((1.25 * median - kSearchRadius) / 2.0));
  o.coarse_radius = std::clamp(needed, 1, kMaxCoarse);
  const double range = 2.0 * o.coarse_radius + kSearchRadius;
  if (needed <= kMaxCoarse) {
    std::cerr << "tipflow detect: the hand moves " << median << " px per frame (median); block matching searches +-"
              << range << " px\n";
    return width;
  }
  const int w = std::max(160, static_cast<int>(w0 * range / (1.25 * median)));
  std::cerr << "tipflow detect: the hand moves " << median << " px per frame (median); detecting at " << w
            << " px wide, block matching searching +-" << range << " px\n";
  return width > 0 ? std::min(width, w) : w;
}

// tipflow, beyond the paper: the axis that carries the voter's disc centre
// to the tool's end is read from the edges about that centre, and where the
// centre lies on the tool's broad part (a bottle's shoulder, or its body at
// 320x240) the edges there run every way: few frames agree on one
// direction, the axis comes out tilted, and the longer the move along it
// the farther the end lands beside the tool (a bottle: the axis 17 deg off,
// the move 81 mm, the end 26 mm beside the mouth). Where fewer than half the
// frames agreed on the axis, the re-detection passes are run once more from
// the end it gave: near the tool's real end the voter finds that end's own
// disc, and the axis read about it shows in more frames. That look is kept
// when its axis is agreed on by clearly more frames (kClearerAxis times as
// many, and kClearerAxisFrames more); measured in
// docs/results-perception.md (eighteenth session).
constexpr double kClearerAxis = 1.5;
constexpr int kClearerAxisFrames = 10;

bool weak_axis(const Sink& s) { return s.axis_frames >= 0 && est::weak_axis(s.axis_frames, s.end_frames); }
// The end rests on an axis whose two sides near it lie as far apart as the
// fist and a tool's end (est::kMaxEndWidth).
bool fist_sides(const Sink& s) { return s.axis_frames >= 0 && est::fist_wide(s.end_sides_width); }
// The end rests on an axis that most frames agree on, its sides near the end
// no fist's: the tool's own, not the fist's edges or a rim's tangent.
bool sound_axis(const Sink& s) { return s.axis_frames >= 0 && !weak_axis(s) && !fist_sides(s); }

// Passes 2..o.passes from `start` (robust only): each re-detects near the
// tip that the previous pass's candidates estimate, and pass 1's unprompted
// candidates stay behind them for the estimator. `result` is the last
// pass's candidates and `tip` the point it searched near; without a start
// (or in paper mode) pass 1's own, and no tip. An estimate between passes
// that fails stops them there, with a note (`complete` false).
struct Redetection {
  Sink result;
  std::optional<Eigen::Vector3d> tip;
  bool complete = true;
};
Redetection redetect(const DetectOptions& o, const po::variables_map& vm, const sio::Sequence& seq,
                     const std::string& tag, const Sink& pass1, const std::optional<Eigen::Vector3d>& start) {
  Redetection r{pass1, std::nullopt, true};
  for (int pass = 2; o.robust && pass <= o.passes; ++pass) {
    if (pass == 2) {
      if (!start) break;
      r.tip = start;
    } else if (const auto next = estimate(seq, r.result, r.tip, o.estimate)) {
      r.tip = next->tip_hand;
    } else {
      r.complete = false;
      break;
    }
    std::cerr << "tipflow detect: estimate tip_hand = [" << r.tip->transpose() << "] m; pass " << pass
              << " re-detects near it\n";
    r.result = merge(run_pass(o, vm, seq, "pass " + std::to_string(pass) + tag, r.tip, keeps_edges(o, pass), &pass1),
                     pass1, o.top_k, 10.0);
  }
  return r;
}

void look_from_end(const DetectOptions& o, const po::variables_map& vm, const sio::Sequence& seq,
                   const std::string& tag, const Sink& pass1, const est::EndCorrection& first, Sink& result) {
  std::cerr << "tipflow detect: only " << result.axis_frames << " of " << result.end_frames
            << " frames agreed on the tool's axis; re-detecting from the end it gave, [" << first.to.transpose()
            << "] m\n";
  Redetection again = redetect(o, vm, seq, " from the end" + tag, pass1, first.to);
  const auto last = again.complete ? estimate(seq, again.result, again.tip, o.estimate, true) : std::nullopt;
  if (!last) {
    std::cerr << "tipflow detect: note: no estimate from the end's re-detection; keeping the first end\n";
    return;
  }
  Sink& end = again.result;
  if (!correct_to_tool_end(seq, *last, o.end, o.end_profile, end)) {
    std::cerr << "tipflow detect: note: the end's re-detection found no tool's end; keeping the first end\n";
    return;
  }
  const bool clearer = end.axis_frames >= kClearerAxis * result.axis_frames &&
                       end.axis_frames >= result.axis_frames + kClearerAxisFrames;
  std::cerr << "tipflow detect: from the end, " << end.axis_frames << " of " << end.end_frames
            << " frames agree on the axis, against " << result.axis_frames << ": "
            << (clearer ? "taking that look's end" : "not clearly more; keeping the first end") << "\n";
  if (clearer) result = std::move(end);
}

// The re-detection passes (2, 3, ...) from `start`, pass 1's estimate or
// another of its optima, then the move to the tool's end.
Sink passes_from(const DetectOptions& o, const po::variables_map& vm, const sio::Sequence& seq,
                 const std::string& tag, const Sink& pass1, const std::optional<Eigen::Vector3d>& start) {
  Redetection r = redetect(o, vm, seq, tag, pass1, start);
  Sink& result = r.result;
  if (corrects_tool_end(o)) {
    if (const auto last = estimate(seq, result, r.tip, o.estimate)) {
      const auto first = correct_to_tool_end(seq, *last, o.end, o.end_profile, result);
      if (first && o.end_relook && o.passes > 1 && weak_axis(result)) look_from_end(o, vm, seq, tag, pass1, *first, result);
    } else {
      std::cerr << "tipflow detect: note: no tool-end correction: no estimate\n";
    }
  }
  return std::move(result);
}

// An end whose outline shows in fewer than this share of the frames read is
// no tool's end. On 103 sequences made here (320x240, 480x360) every end
// within 10 mm of the truth showed it in 19 of 59 frames or more; the five
// markers' first estimates on the forearm, 22-29 cm off, in none.
constexpr double kMinOutlineEnds = 0.1;
constexpr int kEndRetries = 2;
// A retry whose end shows its outline in this share of the frames ends the
// retries; one seen in fewer is weighed against the next start's. On the
// sequences made here the retries that reached the tool's end showed it in
// 47-59 of 59 frames (80-100 %); marker-103's retry that reached the fist's
// side, 75 mm off, in 33 of 59.
constexpr double kClearOutline = 0.9;
// [m] another optimum this near the rejected end, or this near the line
// along its axis (the forearm gives several optima along itself), lies on
// the same thing.
constexpr double kDistinctOptimum = 0.03;

// A rejected start: the optimum re-detection started from, and the line of
// the axis its end was moved along, where one was seen.
struct Rejected {
  Eigen::Vector3d at, axis;  // axis zero: none
  bool covers(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - at;
    const double off = axis.isZero() ? d.norm() : (d - d.dot(axis) * axis).norm();
    return off < kDistinctOptimum;
  }
};

// The end was read in the frames' pixels, and too few of them showed its
// outline. A rim, or an end not read, is neither unseen nor seen: a first
// end that is a rim (a cup's) starts no retry, and a retry is taken when its
// end was read and seen. A retry that reached a rim is taken only where no
// retry's end was seen: on a marker the fist fitted as a rim 86 mm across,
// 93 mm from the nib, and the next retry found the nib; on two 320x240 cups
// (fr26 cup-144, fr29 cup-153) every start but the rim's ran on out of view,
// and the rim was the cup's (298.7 and 52.7 mm -> 0.6 and 1.1 mm).
bool end_read(const Sink& s) { return s.outline_ends >= 0 && s.profiled_frames > 0; }
bool end_unseen(const Sink& s) { return end_read(s) && s.outline_ends < kMinOutlineEnds * s.profiled_frames; }
bool end_seen(const Sink& s) { return s.at_tool_end && end_read(s) && !end_unseen(s); }
// The share of the frames read that showed the end's outline.
double shown_share(const Sink& s) { return end_read(s) ? double(s.outline_ends) / s.profiled_frames : 0.0; }
// Of two retries whose ends show their outlines, the one kept: an end on a
// sound axis (sound_axis) beats one on a doubtful axis, whatever their
// shares; otherwise the end shown in more frames. The forearm's far end,
// where it leaves no trace of running on out of view, can show in more
// frames than a thin tool's end (an sr12 screwdriver at 320x240 enlarged:
// 28 of 56 frames on an axis 17 of them agreed on, its sides 76 mm apart,
// against 21 of 59 on one that 39 agreed on, the blade's). Tipflow's robust
// mode, beyond the paper (docs/results-perception.md, twenty-seventh session).
bool retry_beats(const Sink& a, const Sink& b) {
  if (sound_axis(a) != sound_axis(b)) return sound_axis(a);
  return shown_share(a) > shown_share(b);
}
// "N of M frames": how many showed the end's outline, for the messages.
std::string outline_shown(const Sink& s) {
  return end_read(s) ? std::to_string(s.outline_ends) + " of " + std::to_string(s.profiled_frames) + " frames"
                     : std::string("no frame (not read: a rim, or no end)");
}

// Drops, in every frame, the candidates within `radius_px` of where p projects.
void drop_near(Sink& s, const sio::Sequence& seq, const Eigen::Vector3d& p, double radius_px) {
  const est::Camera cam = camera_of(seq);
  for (auto& [frame, cands] : s.candidates) {
    if (frame >= seq.frames.size()) continue;
    Eigen::Isometry3d T;
    T.matrix() = seq.frames[frame].T_cam_hand;
    if ((T * p).z() < est::kMinViewDepth) continue;
    const Eigen::Vector2d q = est::predict(cam, T, p);
    std::erase_if(cands, [&](const tv::Candidate& c) { return std::hypot(c.u - q.x(), c.v - q.y()) < radius_px; });
  }
}

// The radius [px of the sequence] within which a refused start's
// candidates are dropped: the re-detection's own.
double refused_radius_px(const DetectOptions& o, const sio::Sequence& seq) {
  return o.prior_radius * std::sqrt(static_cast<double>(seq.camera.width) / kPriorWidth);
}

// A first estimate that stands apart from the hand is replaced by the most
// distal of its other well-supported optima (those in view first; none that
// the estimator put out of the race) that shows it moves with it (moves()).
// With none, pass 1's candidates near it and near those optima are dropped,
// and the rest estimated again (up to kEndRetries times, each without the
// last estimate's candidates too) until an estimate moves with the hand;
// those candidates then stay out of `pass1` for the passes after. On the
// shared sample's first 30 frames every well-supported optimum of pass 1
// lies on the person walking behind. With none of that, the first estimate
// stays.
std::optional<est::Estimate> moving_start(const sio::Sequence& seq, Sink& pass1, const DetectOptions& o,
                                          std::optional<est::Estimate> start) {
  if (!start) return start;
  const HandMotion own = hand_motion(seq, pass1, o, start->tip_hand);
  if (!own.apart()) return start;
  std::vector<const est::Alternative*> others;
  for (const auto& a : start->alternatives)
    if (a.well_supported && !a.chosen && !a.outweighed && !a.shadowed) others.push_back(&a);
  std::sort(others.begin(), others.end(), [](const est::Alternative* a, const est::Alternative* b) {
    const bool ia = a->in_view >= est::kMinInView, ib = b->in_view >= est::kMinInView;
    return ia != ib ? ia : a->distance_from_hand > b->distance_from_hand;
  });
  std::cerr << "tipflow detect: the first estimate [" << start->tip_hand.transpose()
            << "] m does not move with the hand: the edges near it move as it would in " << own.text()
            << " (" << std::lround(std::exp(-own.log_ratio()))
            << " to 1 against its being held): something else that lines up with the candidates\n";
  std::vector<Eigen::Vector3d> refused = {start->tip_hand};  // the start and the optima that do not show they move
  for (const est::Alternative* a : others) {
    const HandMotion m = hand_motion(seq, pass1, o, a->tip_hand);
    if (!m.moves()) {
      refused.push_back(a->tip_hand);
      continue;
    }
    std::cerr << "tipflow detect: re-detection starts from the most distal well-supported optimum that does, ["
              << a->tip_hand.transpose() << "] m (explaining " << a->support << " frames; moving with the hand in "
              << m.text() << ")\n";
    // What the passes after read of a start: its point, how much it stays in
    // view (more_distal_start) and which optimum it is (the retries).
    start->tip_hand = a->tip_hand;
    start->in_view = a->in_view;
    for (auto& b : start->alternatives) b.chosen = &b == a;
    return start;
  }
  Sink kept = pass1;
  for (const auto& r : refused) drop_near(kept, seq, r, refused_radius_px(o, seq));
  for (int tries = 0; tries < kEndRetries; ++tries) {
    if (tries) drop_near(kept, seq, refused.back(), refused_radius_px(o, seq));
    auto again = estimate(seq, kept, std::nullopt, o.estimate, true);
    if (!again) break;
    const HandMotion m = hand_motion(seq, kept, o, again->tip_hand);
    if (!m.moves()) {
      refused.push_back(again->tip_hand);
      continue;
    }
    std::cerr << "tipflow detect: no other well-supported optimum shows it moves with the hand; estimated again "
                 "without the candidates near those"
              << (tries ? " (and near " + std::to_string(tries) + " such estimate" + (tries > 1 ? "s" : "") +
                              " that did not move with it either)"
                        : std::string())
              << ": [" << again->tip_hand.transpose() << "] m, moving with the hand in " << m.text()
              << "; re-detection starts there\n";
    pass1 = std::move(kept);
    return again;
  }
  std::cerr << "tipflow detect: note: no other optimum moves with the hand, nor an estimate without its "
               "candidates; keeping it\n";
  return start;
}

// Every pass of one detection of the sequence (pass 1, the re-detection
// passes, the move to the tool's end); `tag` marks the passes' labels.
//
// The paper takes the tip to be the most distal part moving with the hand;
// beyond the paper, a part that runs on out of view (the forearm, with no
// robot model to exclude it) can be more distal and as well supported as the
// tool. Its end, read in the frames' pixels, shows no outline: when the chosen
// start's does not, the start's next most distal well-supported optima are
// tried (or, with none left, the estimate of pass 1's candidates less the
// rejected points'), their passes run on those candidates, and of those
// whose end does show, the one shown in the most frames is kept: a start
// beside the tool (on the fist's side) can reach an end that shows in some
// frames, and the next start the tool's, shown in more. A start where the
// images show no tool's end at all (neither an axis nor a rim: the voter's
// disc on the fist, seen from the wrist's side) is retried alike, and where
// no retry's end shows but one reached a rim, that rim (a cup's) is kept.
Sink detect_passes(const DetectOptions& o, const po::variables_map& vm, const sio::Sequence& seq,
                   const std::string& tag) {
  Sink pass1 =  // less the candidates of a start refused by moving_start
      run_pass(o, vm, seq, (o.robust ? "pass 1" : "detect") + tag, std::nullopt, keeps_edges(o, 1), nullptr,
               o.robust && o.passes > 1);
  if (!o.robust || o.passes < 2) return passes_from(o, vm, seq, tag, pass1, std::nullopt);
  auto start = estimate(seq, pass1, std::nullopt, o.estimate);
  start = moving_start(seq, pass1, o, std::move(start));
  if (o.detector == "tip_voter" && o.fuse_edge_max) start = more_distal_start(o, vm, seq, pass1, start, tag);
  Sink first = passes_from(o, vm, seq, tag, pass1, start ? std::optional(start->tip_hand) : std::nullopt);
  // The retries: from a start whose end shows no outline, or where the
  // images showed no tool's end at all (neither an axis nor a rim). Not
  // where no move to the end was made (edge-max, --end-correction 0).
  if (!o.end_retry || !o.end_profile || !start || !(end_unseen(first) || first.end_declined)) return first;
  // The candidates kept behind the re-detected ones are pass 1's less those
  // near every rejected start: within the re-detection's radius, in the
  // sequence's own pixels.
  const double drop_px = refused_radius_px(o, seq);
  std::vector<Rejected> rejected = {{start->tip_hand, first.end_axis}};
  std::vector<est::Alternative> others;
  for (const auto& a : start->alternatives)
    if (a.well_supported && !a.chosen && !hand_motion(seq, pass1, o, a.tip_hand).apart()) others.push_back(a);
  std::sort(others.begin(), others.end(), [](const auto& a, const auto& b) {
    return a.distance_from_hand > b.distance_from_hand;
  });
  const auto covered = [&](const Eigen::Vector3d& p) {
    return std::any_of(rejected.begin(), rejected.end(), [&](const Rejected& r) { return r.covers(p); });
  };
  // What the last start's end showed, and so why another is tried, for the
  // next message. A seen retry is in `rejected` too: the next start must lie
  // elsewhere, on candidates other than its.
  const auto verdict = [](const Sink& s) {
    if (s.end_declined) return std::string("no frame: the images show neither an axis nor a rim there, no tool's end");
    if (s.rim_on_edges >= 0) return std::string("no frame (a rim's end has none to show): kept in case no other "
                                                "start's end shows its outline");
    return outline_shown(s) + (end_seen(s) ? ": seen, but in few enough frames that another start may show more"
                                           : ": something that runs on out of view, not a tool's end");
  };
  std::string last = verdict(first);
  std::optional<Sink> best;  // of the retries whose end shows, the one kept (retry_beats)
  std::optional<Sink> rim;   // of the retries that reached a rim, the one most on the edges
  int tries = 0, best_try = 0, rim_try = 0;
  double doubtful_share = -1;  // the most frames (as a share) a seen retry's end on a doubtful axis showed in
  while (tries < kEndRetries) {
    Sink kept = pass1;
    for (const auto& r : rejected) drop_near(kept, seq, r.at, drop_px);
    // The next start: the first estimate's next most distal optimum off
    // the rejected ones; failing one, the estimate of pass 1's candidates
    // less theirs (an optimum the first estimate had too few frames for).
    std::optional<Eigen::Vector3d> next;
    std::string what;
    for (const auto& alt : others)
      if (!covered(alt.tip_hand)) {
        next = alt.tip_hand;
        what = "the next most distal optimum, explaining " + std::to_string(alt.support) + " frames";
        break;
      }
    if (!next)
      if (const auto e = estimate(seq, kept, std::nullopt, o.estimate, true); e && !covered(e->tip_hand)) {
        next = e->tip_hand;
        what = "the estimate without the rejected points' candidates";
      }
    if (!next) break;
    ++tries;
    std::cerr << "tipflow detect: the end from [" << rejected.back().at.transpose() << "] m shows its outline in "
              << last << "; re-detecting from " << what << ", [" << next->transpose() << "] m\n";
    Sink again;
    try {
      again = passes_from(o, vm, seq, tag + " (retry " + std::to_string(tries) + ")", kept, next);
    } catch (const std::exception& e) {  // the detections so far stand
      std::cerr << "tipflow detect: note: the retry failed (" << e.what() << ")\n";
      break;
    }
    rejected.push_back({*next, again.end_axis});
    last = verdict(again);
    if (again.rim_on_edges >= 0) {  // a rim's end is never read, so never seen
      if (!rim || again.rim_on_edges > rim->rim_on_edges) rim = std::move(again), rim_try = tries;
      continue;
    }
    if (!end_seen(again)) continue;
    const double share = shown_share(again);
    if (!sound_axis(again)) doubtful_share = std::max(doubtful_share, share);
    if (!best || retry_beats(again, *best)) best = std::move(again), best_try = tries;
    if (share >= kClearOutline) break;
  }
  if (best) {
    // Kept on its axis over an end that more frames show (retry_beats).
    const bool by_axis = sound_axis(*best) && doubtful_share > shown_share(*best);
    std::cerr << "tipflow detect: the end of retry " << best_try << " shows its outline in " << outline_shown(*best)
              << (by_axis ? ", on an axis " + std::to_string(best->axis_frames) + " of " +
                                std::to_string(best->end_frames) +
                                " frames agree on, where a retry's end shown in more frames rests on a doubtful axis"
                          : tries > 1 ? ", the most frames of the retries" : "")
              << "; writing its detections\n";
    return std::move(*best);
  }
  // No retry reached an end that shows its outline, but one reached a rim:
  // a broad end (a cup's), which is a tool's end, where the first start's
  // runs on out of view.
  if (rim) {
    std::cerr << "tipflow detect: no retry's end shows its outline, but retry " << rim_try
              << " reached a rim, on the edges at " << std::lround(100 * rim->rim_on_edges)
              << " % of its points; writing its detections\n";
    return std::move(*rim);
  }
  std::cerr << "tipflow detect: note: " << (tries ? "no other start's end shows its outline"
                                                  : "no other optimum to re-detect from")
            << "; keeping the first detections\n";
  first.end_rejected = true;
  return first;
}

// Frames narrower than those the pixel parameters are given for (640 px)
// hide a thin tool's end: a screwdriver's blade is 1.5 px wide at 320x240,
// and its last 20-50 mm give Canny no edges, so the estimate ends on the
// shaft, and at most a few frames show both of its sides there. Unless most
// frames showed both (the end's width resolved at this size: a bottle's
// mouth, a brush; there the enlarged frames only moved good ends 3-5 mm too
// far), robust multi-scale detection then looks again at the frames
// enlarged (bilinear) by up to 1.5 times, at most to 640 px, and keeps that
// look's detections only when its own passes found a tool's end there and
// their estimate lies farther out along the same tool than the first's, by
// more than kSmallFramesMargin and at most kSmallFramesReach: the paper's
// assumption that the tip is the most distal part moving with the hand, for
// a thin end that the small frames lost (17-40 mm on the simulated 320x240
// screwdrivers), not another object. Where the first look's end showed no
// outline in any of its starts (end_rejected), it found no tool's end to
// compare with: the second look is made whatever the sides, and kept when
// its own end was read and seen, without the distance and angle rules.
// Everywhere else the enlarged frames gained nothing or lost a few mm, and
// once a cup 90 mm (docs/results-perception.md, twelfth session).
// The distance and angle are read from {H}'s origin, which is the grip
// only where the hand frame is the simulation's. What the two ends are is
// read from the images first (twentieth session): a rim as wide as a fist
// is no tool's end in either look, and a first look that ended on one is
// treated as one that found no end; between a cup-sized rim and an axis
// that fewer than half the frames agree on, or whose sides near its end
// are the fist's and the end's, the rim is the end. And "most frames show
// both sides" does not rule the second look out where those sides lie as
// far apart as the fist's (twenty-first session): the enlarged end is then
// kept when it is a thin tool's, whatever its distance from {H}'s origin.
constexpr double kSmallFramesUpscale = 1.5;
constexpr double kSmallFramesMargin = 0.005;  // [m]
constexpr double kSmallFramesReach = 0.05;    // [m]
// Or an end about as far out (within kSmallFramesMargin) whose outline shows
// in this share of the frames more than the first look's. On the 35 second
// looks at an axis's end here (320x240, 480x360): 13-39 of 59 more where the
// enlarged look's estimate was the better one by 2.7-27 mm (six screwdrivers
// and a marker), at most 5 more where it was not.
constexpr double kClearerEnd = 0.15;
// Frames that show both of the tool's sides near its end, at least, for an
// end whose sides the other look saw in none (as centre_across's minimum).
constexpr int kMinSidesFrames = 5;
// Of a rim's points on edges, how many more (as a share) one look's rim
// must have than the other look's to be the end whatever their distances.
constexpr double kClearerRim = 0.10;
// How far behind the enlarged look's end, along its axis, a first look's
// doubtful end must lie to be no tool's end [m]: the most distal choice's
// tolerance (est::kDistalMargin), beyond a first look's rim's own radius;
// the ends this rule took lay 89-207 mm behind (rims of 17-60 mm), the
// nearest kept first look 9 mm, and a cup's own rim (40 mm) 34 mm behind
// an axis the enlarged frames found across it (docs/results-perception.md,
// twenty-fourth session).
constexpr double kBehindAlongAxis = est::kDistalMargin;

// The factor of that second look; 1 where it does not apply. Its gate is
// the first look's count of frames showing both sides, which only the move
// onto the axis line (--end-centring) makes.
double small_frames_upscale(const sio::Sequence& seq, const DetectOptions& o) {
  if (!o.robust || !o.small_frames_look || !corrects_tool_end(o) || !o.end.centre) return 1.0;
  if (!small_frames(seq.camera.width)) return 1.0;
  return std::min(kSmallFramesUpscale, kPriorWidth / seq.camera.width);
}

// The end was moved to a rim as wide as a fist (the fist's), or to one no
// wider (a broad end's: a cup's).
bool fist_rim(const Sink& s) { return s.rim_on_edges >= 0 && s.rim_radius > est::kFistRimRadius; }
bool tool_rim(const Sink& s) { return s.rim_on_edges >= 0 && s.rim_radius <= est::kFistRimRadius; }
// A tool's rim on the edges at est::kClearRimShare of its points or more.
bool clear_rim(const Sink& s) { return s.rim_on_edges >= 0 && est::clear_rim(s.rim_radius, s.rim_on_edges); }

void keep_first(const std::string& why) {
  std::cerr << "tipflow detect: " << why << "; keeping the first look's detections\n";
}

void look_again_enlarged(const DetectOptions& first, const po::variables_map& vm, const sio::Sequence& seq,
                         double upscale, Sink& result) {
  const std::string frames = "the frames are " + std::to_string(seq.camera.width) + " px wide";
  if (first.max_width > 0) {  // --max-width, or a hand too fast for full size (working_width)
    std::cerr << "tipflow detect: " << frames << " but are detected at most " << first.max_width
              << " px wide: no second look at them enlarged\n";
    return;
  }
  // Where most frames showed both sides of the tool near its end, its width
  // is resolved at this size: a bottle's mouth, a brush.
  // (Unless no frame showed that end's outline: then it is no tool's end,
  // and the second look is made whatever the sides. Or unless those sides
  // lie as far apart as the fist and a tool's end: they are the fist's, and
  // say nothing of the tool's end; see fist_sides_look below.)
  const bool sides_resolved =
      !result.end_rejected && result.sides_seen >= 0 && 2 * result.sides_seen >= result.end_frames;
  const bool fist_sides_look = sides_resolved && fist_sides(result);
  if (sides_resolved && !fist_sides_look) {
    std::cerr << "tipflow detect: " << frames << ", but " << result.sides_seen << " of " << result.end_frames
              << " show both sides of the tool near its end: no second look at them enlarged\n";
    return;
  }
  if (fist_sides_look)
    std::cerr << "tipflow detect: " << result.sides_seen << " of " << result.end_frames
              << " frames show both sides near the end, but " << std::lround(result.end_sides_width * 1000)
              << " mm apart: the fist's, not the tool's end's\n";
  // Both looks are compared at the tool's end: a first look's disc centre
  // lies short of it by the move alone.
  if (!result.at_tool_end) {
    std::cerr << "tipflow detect: " << frames << ", but the first look found no tool's end to compare a second "
              << "look with: no second look at them enlarged\n";
    return;
  }
  DetectOptions o = first;
  o.upscale = upscale;
  o.coarse_radius = 0;
  o.max_width = working_width(seq, o);
  const cv::Size size = fitted_size(seq.camera.width, seq.camera.height, o.max_width, o.upscale);
  if (size.width <= seq.camera.width) {
    std::cerr << "tipflow detect: no second look at the frames enlarged: the hand moves too fast for it\n";
    return;
  }
  std::cerr << "tipflow detect: " << frames << "; looking again at them enlarged to " << size.width << "x"
            << size.height << " (--small-frames)\n";
  Sink enlarged;
  try {
    enlarged = detect_passes(o, vm, seq, " (" + std::to_string(size.width) + " px)");
  } catch (const std::exception& e) {  // the first look stands
    keep_first(std::string("the second look failed (") + e.what() + ")");
    return;
  }
  const auto before = estimate(seq, result, std::nullopt, first.estimate, true);
  const auto after = estimate(seq, enlarged, std::nullopt, first.estimate, true);
  if (!before || !after) return keep_first(std::string("no estimate from the ") + (before ? "second" : "first") + " look");
  // Trusted only where it saw a tool's end itself: on the independent
  // renderer's sample its passes went to something 12 cm beside the brush,
  // with no axis or rim there, while the first look had found the brush's end.
  if (!enlarged.at_tool_end) return keep_first("the enlarged frames show no tool's end where they put the tip");
  const auto take = [&](const std::string& why) {
    std::cerr << "tipflow detect: " << why << "; writing its detections\n";
    result = std::move(enlarged);
  };
  // What the two ends are, told from the images alone: a rim as wide as a
  // fist is the fist's (est::kFistRimRadius), no tool's end; a rim no wider
  // is a broad end's; an axis that fewer than half the frames agree on
  // (weak_axis) may be a rim's tangent or the fist's edges.
  const auto mm = [](double m) { return std::to_string(std::lround(m * 1000)); };
  const auto rim_text = [&](const Sink& s) {
    return "a rim " + mm(s.rim_radius) + " mm in radius on the edges at " +
           std::to_string(std::lround(100 * s.rim_on_edges)) + " % of its points";
  };
  if (fist_rim(enlarged))
    return keep_first("the enlarged frames' end is a rim " + mm(enlarged.rim_radius) +
                      " mm in radius, as wide as a fist: no tool's end");
  // The first look's end showed no outline in any of its optima, or is the
  // fist's rim: it found no tool's end to compare with, and the enlarged
  // frames' does show one.
  if (result.end_rejected || fist_rim(result)) {
    const bool rim = tool_rim(enlarged);  // a broad end's rim, which has no outline's end to show
    if (!end_seen(enlarged) && !rim) return keep_first("the enlarged frames' end shows no outline either");
    // Against the fist's rim, the enlarged look's end must rest on an axis
    // that most frames agree on: a cup 70 mm off in a hand frame beside it
    // went to an axis 23 of 59 frames agreed on, 124 mm off.
    if (!result.end_rejected && weak_axis(enlarged))
      return keep_first("the first look's end is a rim " + mm(result.rim_radius) + " mm in radius, as wide as a "
                        "fist, but the enlarged frames' end rests on an axis that only " +
                        std::to_string(enlarged.axis_frames) + " of " + std::to_string(enlarged.end_frames) +
                        " frames agree on");
    std::ostringstream why;
    why << (result.end_rejected ? "the first look's end showed no outline"
                                : "the first look's end is a rim " + mm(result.rim_radius) +
                                      " mm in radius, as wide as a fist")
        << "; the enlarged frames' estimate [" << after->tip_hand.transpose() << "] m "
        << (rim ? "is a rim's" : "does show one, in " + outline_shown(enlarged));
    return take(why.str());
  }
  // The second look was made only because the sides that most frames
  // showed near the first look's end were the fist's: where the hand turns
  // about an origin beside the tool, the voter takes the fist with a thin
  // tool's shaft, and the enlarged frames found the blade's end (a
  // screwdriver 232 mm off before, 5.0 mm after; twenty-first session). The
  // first look's end is then no tool's end to compare with, and the
  // distance and angle rules below, read from {H}'s origin, do not apply:
  // the enlarged end is kept when it is one that a thin tool's would be, an
  // axis that most frames agree on, whose sides are no fist's, and whose
  // outline shows in most frames (a rim there was the forearm's, 291 mm off).
  if (fist_sides_look) {
    const std::string first_end = "the first look's end has sides " + mm(result.end_sides_width) +
                                  " mm apart near it, the fist's and the end's";
    // A clear rim is a broad end's, as it is against any doubtful axis
    // below: on cups in a dark gripper, and in the sample's geometry, the
    // first look's axis lay along the hand (its sides 71-83 mm apart,
    // 52-174 mm off) where the enlarged frames' clear rim was the cup's
    // (45-57 % on edges, 1-5 mm off; twenty-sixth session).
    if (clear_rim(enlarged))  // a clear rim is no wider than a tool's (tool_rim)
      return take(first_end + "; the enlarged frames' end is " + rim_text(enlarged) + ", a clear one");
    if (!end_seen(enlarged) || tool_rim(enlarged) || weak_axis(enlarged) || fist_sides(enlarged) ||
        2 * enlarged.outline_ends < enlarged.profiled_frames)
      return keep_first(first_end + "; the enlarged frames' end is no thin tool's end either (an axis most frames "
                        "agree on, its sides no fist's, its outline in most frames; it shows in " +
                        outline_shown(enlarged) + ")");
    std::ostringstream why;
    why << first_end << "; the enlarged frames' estimate [" << after->tip_hand.transpose()
        << "] m rests on an axis that " << enlarged.axis_frames << " of " << enlarged.end_frames
        << " frames agree on, and its outline shows in " << outline_shown(enlarged);
    return take(why.str());
  }
  // The rim is the end, whichever look found it, against an axis that
  // fewer than half the frames agree on, or whose two sides near its end
  // lie as far apart as the fist and a tool's end (est::kMaxEndWidth). On
  // cups in hand frames whose origin lies beside the tool, the enlarged
  // look's axis there (10-31 of 59 frames agreeing; where measured, its
  // sides 119-144 mm apart) was a tangent of the rim 49-66 mm from a first
  // look's rim 0.8-8.9 mm from the truth (docs/results-perception.md,
  // twentieth session); the distance and angle rules below, read from {H}'s
  // origin, took it.
  const auto doubtful_axis = [&](const Sink& s) {
    if (weak_axis(s))
      return "an axis that only " + std::to_string(s.axis_frames) + " of " + std::to_string(s.end_frames) +
             " frames agree on";
    if (fist_sides(s))
      return "an axis whose sides near its end lie " + mm(s.end_sides_width) + " mm apart, the fist's and the end's";
    return std::string();
  };
  // The first look's end carries no axis of its own that the frames vouch
  // for (a rim, or a doubtful axis), and lies well behind the enlarged
  // look's end along the axis that end was moved along, which most frames
  // agree on, whose sides are no fist's, and whose outline is seen: the tool
  // runs on past the first look's end, so that end is no tool's end (the
  // fist's rim, the forearm, a shaft), whatever the distances from {H}'s
  // origin say (twenty-fourth session: fist rims 173-207 mm behind two
  // brushes' and a screwdriver's ends, which the 50 mm reach or the 30 deg
  // angle seen from the origin had refused; 3.8, 3.9 and 0.8 mm off after).
  // Asked before the rim rules below, which read an axis seen only through
  // a narrower window as doubtful against a rim.
  if (const bool first_doubtful = tool_rim(result) || !doubtful_axis(result).empty();
      first_doubtful && end_seen(enlarged) && enlarged.axis_frames >= 0 && doubtful_axis(enlarged).empty()) {
    // (axis_frames is set with end_axis, a unit vector: correct_to_tool_end.)
    const double behind = (after->tip_hand - before->tip_hand).dot(enlarged.end_axis);
    // A point on a rim's circle lies up to its radius from the centre along
    // an axis across it: behind by more than that.
    const double reach = kBehindAlongAxis + (tool_rim(result) ? result.rim_radius : 0.0);
    if (behind > reach) {
      std::ostringstream why;
      why << "the first look's end [" << before->tip_hand.transpose() << "] m is "
          << (tool_rim(result) ? "a rim " + mm(result.rim_radius) + " mm in radius" : doubtful_axis(result))
          << " and lies " << mm(behind) << " mm behind the enlarged frames' end [" << after->tip_hand.transpose()
          << "] m along that end's axis, which " << enlarged.axis_frames << " of " << enlarged.end_frames
          << " frames agree on: the tool runs on past it";
      return take(why.str());
    }
  }
  // Against a rim (either look's), an axis seen only through a narrower
  // window, where the voter's disc's own axis was weak, is doubtful too: on
  // a cup, a narrow window on the rim sees a stretch of the lip (36 of 59
  // frames agreeing, 50 mm off, against the first look's rim 1.0 mm off).
  const auto doubtful_against_rim = [&](const Sink& s) {
    if (std::string axis = doubtful_axis(s); !axis.empty()) return axis;
    if (s.disc_axis_frames >= 0)
      return "an axis seen only through a narrower window, the voter's disc's agreed on by only " +
             std::to_string(s.disc_axis_frames) + " of " + std::to_string(s.end_frames) + " frames";
    return std::string();
  };
  if (const std::string axis = doubtful_against_rim(enlarged); tool_rim(result) && !axis.empty())
    return keep_first("the first look's end is a rim " + mm(result.rim_radius) + " mm in radius, the enlarged "
                      "frames' " + axis);
  if (const std::string axis = doubtful_against_rim(result); tool_rim(enlarged) && !axis.empty())
    return take("the enlarged frames' end is a rim " + mm(enlarged.rim_radius) + " mm in radius, the first look's " +
                axis);
  // Both looks' ends are rims no wider than a tool's: a clear rim (on the
  // edges at est::kClearRimShare of its points or more) is the end, against
  // one that has clearly fewer (kClearerRim), clear or not, before the
  // distance rules read from {H}'s origin. Held as the shared sample's
  // renderer holds its brush, cups' first looks ended on circles tilted
  // 30 deg from the rim (36-37 % on edges, 50-72 mm off) where the enlarged
  // frames resolved the rim itself (48-54 %, 5-7 mm), nearer {H}'s origin;
  // and the other way round, first looks on the rim (56-59 %) against
  // enlarged circles at 31-33 % 15-38 mm farther out (twenty-second
  // session). The distance rule took the farther both times. Within
  // kClearerRim it still decides: on a cup in the grip frame, the first
  // look's circle at 50 % lay 10 mm short of the enlarged one's at 44 %.
  // Against a clear rim too: in a dark gripper, a first look's rim at 61 %
  // (2 mm off) against the enlarged frames' at 47 %, 7 mm farther out and
  // 10 mm off (twenty-sixth session).
  if (tool_rim(result) && tool_rim(enlarged)) {
    // A clear rim wider than the other look's, on no fewer of its points
    // (est::wider_clear_rim): on cups moved as the shared sample's renderer
    // moves its brush, in a dark gripper, the first look's rims were the
    // cups' own (37-40 mm, 49-59 %), the enlarged frames' 10 and 19 mm
    // circles (50 and 43 %) 25-27 mm farther from {H}'s origin, which the
    // distance rule took (33.0 and 24.5 mm off; twenty-sixth session).
    const auto wider = [](const Sink& a, const Sink& b) {
      return est::wider_clear_rim(a.rim_radius, a.rim_on_edges, b.rim_radius, b.rim_on_edges);
    };
    if (wider(enlarged, result))
      return take("the enlarged frames' end is " + rim_text(enlarged) + ", the first look's " + rim_text(result) +
                  ": the wider clear rim");
    if (wider(result, enlarged))
      return keep_first("the first look's end is " + rim_text(result) + ", the enlarged frames' " +
                        rim_text(enlarged) + ": the wider clear rim");
    const auto clearer = [](const Sink& a, const Sink& b) {
      return clear_rim(a) && a.rim_on_edges >= b.rim_on_edges + kClearerRim;
    };
    if (clearer(enlarged, result))
      return take("the enlarged frames' end is " + rim_text(enlarged) + ", the first look's " + rim_text(result));
    if (clearer(result, enlarged))
      return keep_first("the first look's end is " + rim_text(result) + ", the enlarged frames' " +
                        rim_text(enlarged));
  }
  const double farther = after->tip_hand.norm() - before->tip_hand.norm();
  const double angle = est::angle_from_hand_deg(*after, *before);
  std::ostringstream what;
  what << "the enlarged frames' estimate [" << after->tip_hand.transpose() << "] m lies "
       << std::lround(farther * 1000) << " mm farther from the hand than the first look's ["
       << before->tip_hand.transpose() << "] m, " << std::lround(angle) << " deg from it";
  if (farther > kSmallFramesReach)
    return keep_first(what.str() + ": over " + std::to_string(std::lround(kSmallFramesReach * 1000)) +
                      " mm, another object, not the same tool's end");
  // On the same tool, and not over kSmallFramesMargin farther out (farther
  // still, the rule below takes it anyway), where
  // the first look saw the tool's two sides near its end in no frame and
  // the enlarged frames saw them in kMinSidesFrames or more: a thin end
  // the first look could neither centre nor fit to every frame, its place
  // along the lines of sight unfixed (on screwdrivers moved as the shared
  // sample's renderer moves its brush, 2-25 mm farther out than the
  // enlarged frames' end; docs/results-perception.md, twenty-fifth
  // session). Nearer the hand by up to est::kDistalMargin is the same end.
  if (result.sides_seen == 0 && enlarged.sides_seen >= kMinSidesFrames && end_seen(enlarged) &&
      angle <= est::kSameToolAngleDeg && farther >= -est::kDistalMargin && farther <= kSmallFramesMargin)
    return take(what.str() + "; the first look saw the tool's two sides near its end in no frame, the enlarged "
                "frames in " + std::to_string(enlarged.sides_seen) + " of " + std::to_string(enlarged.end_frames));
  // About as far out along the same tool, but with an end that clearly more
  // frames show: the first look's end lay off to the side of the thin end
  // (the enlarged look resolved its two sides), not short of it.
  const bool clearer = std::abs(farther) <= kSmallFramesMargin && angle <= est::kSameToolAngleDeg &&
                       end_seen(result) && end_seen(enlarged) &&
                       enlarged.profiled_frames == result.profiled_frames &&
                       enlarged.outline_ends - result.outline_ends >= kClearerEnd * enlarged.profiled_frames;
  if (clearer)
    return take(what.str() + ", and its end's outline shows in " + outline_shown(enlarged) +
                " against the first look's " + std::to_string(result.outline_ends));
  if (farther <= kSmallFramesMargin || angle > est::kSameToolAngleDeg)
    return keep_first(what.str() + ": not over " + std::to_string(std::lround(kSmallFramesMargin * 1000)) +
                      " mm farther out along the same tool (within " +
                      std::to_string(std::lround(est::kSameToolAngleDeg)) + " deg), nor an end that clearly more "
                      "frames show");
  take(what.str() + ", farther out along the same tool");
}

int detect(const po::variables_map& vm) {
  DetectOptions o = options_from(vm);
  if (!fs::is_directory(o.sequence))
    throw std::invalid_argument("sequence directory '" + o.sequence.string() + "' does not exist");
  const sio::Sequence seq = sio::read_sequence(o.sequence);
  o.max_width = working_width(seq, o);
  Sink result = detect_passes(o, vm, seq, "");
  if (const double up = small_frames_upscale(seq, o); up > 1.0) look_again_enlarged(o, vm, seq, up, result);
  const auto rows = to_rows(result, o.detector == "tip_voter");
  sio::write_detections(o.out, rows);
  if (!o.debug_dir.empty()) write_debug_images(seq, result, o.debug_dir);
  std::cout << "detections: " << rows.size() << " of " << seq.frames.size() << " frames, written to " << o.out.string()
            << "\n";
  return 0;
}

}  // namespace

static int cmd_detect(const Args& args) {
  po::options_description desc("tipflow detect options");
  add_detect_options(desc);
  add_robot_option(desc, "the robust mode's estimates that guide re-detection");
  po::positional_options_description pos;
  pos.add("sequence", 1);
  po::variables_map vm;
  try {
    if (!parse(args, desc, pos, vm,
               "tipflow detect SEQ_DIR --detector multiscale|edge-max [--mode paper|robust] --out FILE.csv "
               "[--debug-dir DIR] [--top-k N] [--set C.K=V]"))
      return 0;
    return detect(vm);
  } catch (const GraphError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << to_string(d.where) << ": error: " << d.message << "\n";
  } catch (const std::exception& e) {
    std::cerr << "tipflow detect: error: " << e.what() << "\n";
  }
  return 1;
}

TIPFLOW_CLI_COMMAND("detect", "detect the tool tip in every frame of a sequence (writes a detections CSV)", cmd_detect, 40)

}  // namespace tipflow::cli
