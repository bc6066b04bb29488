// tipflow detect: 2D tip detection on a recorded sequence by the very
// components a live graph uses (camera backend sequence -> edge_motion ->
// detector -> a collector defined here), run deterministically, written as
// the spec's detections CSV. --mode paper is §3.1 + §4 exactly; --mode robust
// adds the kinematic gate, K-best candidates, sub-pixel maxima and a second,
// estimate-guided pass.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "options.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/framework/component.hpp"
#include "tipflow/framework/executor.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"
#include "tipflow/tip_voter/overlay.hpp"

namespace tipflow::cli {
namespace {

namespace fs = std::filesystem;
namespace sio = tipflow::sequence_io;
namespace est = tipflow::estimator;
namespace tv = tipflow::tip_voter;

// What the collector of one run hands back to the command, by its `sink` id.
struct Sink {
  std::size_t frames = 0;
  bool progress = false;
  std::string label;
  std::map<std::uint64_t, std::vector<tv::Candidate>> candidates;  // frame -> best first
  std::map<std::uint64_t, std::vector<tv::VotingEdge>> edges;      // kept only for debug images
  bool keep_edges = false;
};

std::mutex g_sinks_m;
std::map<std::string, Sink*> g_sinks;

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
    s.input<msg::EdgeSet>("edges", "the frame's edges, for debug images").optional().sync("frame");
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
    auto& out = sink_->candidates[d->seq()];
    for (const auto& c : d->candidates()) out.push_back({c.u(), c.v(), c.scale(), c.score(), -1});
    if (const auto e = ctx.input<msg::EdgeSet>("edges"); e && sink_->keep_edges) {
      auto& edges = sink_->edges[e->seq()];
      for (const auto& m : e->edges()) edges.push_back({m.x(), m.y(), m.theta(), m.weight()});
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

}  // namespace
}  // namespace tipflow::cli

TIPFLOW_COMPONENT(tipflow::cli::DetectCollector, "detect_collector")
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
  std::vector<std::string> sets;
  bool progress = false;
};

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

// Re-detection passes search radii up to a tenth of the image width (a cup at
// 0.45 m: 55 px of 640). Pass 1 keeps the paper's planes: its candidates only
// have to place the tip for the estimator.
constexpr double kRMaxFraction = 0.1;

// The graph of one pass. Paper: no pose anywhere, one candidate. Robust: the
// pose feeds the gate and the detector; pass 2 adds the fixed estimate.
std::string detect_graph(const DetectOptions& o, int width, const std::string& sink,
                         const std::optional<Eigen::Vector3d>& tip) {
  std::ostringstream g;
  g << "name: detect\ncomponents:\n";
  if (tip)
    g << "  estimate: {type: detect_fixed_estimate, params: {tip_hand: [" << tip->x() << ", " << tip->y() << ", "
      << tip->z() << "]}}\n";
  g << "  camera: {type: camera, params: {backend: sequence, path: " << quoted(o.sequence.string()) << "}}\n";
  g << "  edges: {type: edge_motion, params: {gate: " << (o.robust ? "true" : "false") << "}}\n";
  g << "  tip: {type: " << o.detector << ", params: {top_k: " << (o.robust ? o.top_k : 1);
  if (o.robust) g << ", prior_radius: " << o.prior_radius << ", prior_sigma: " << o.prior_sigma;
  if (o.robust && o.detector == "tip_voter") g << ", refine: true";
  if (tip && o.detector == "tip_voter")
    g << ", r_max: " << kRMaxFraction * width << ", scale_exponent: " << o.scale_exponent;
  g << "}}\n";
  g << "  sink: {type: detect_collector, params: {sink: " << quoted(sink) << "}}\n";
  g << "connections:\n  - camera.image -> edges.image\n  - edges.edges -> tip.edges\n  - tip.detection -> sink.detection\n";
  if (o.robust) g << "  - camera.pose -> edges.hand_pose\n  - camera.pose -> tip.pose\n";
  if (tip) g << "  - estimate.estimate -> tip.estimate\n";
  if (!o.debug_dir.empty()) g << "  - edges.edges -> sink.edges\n";
  return g.str();
}

// Runs one pass; throws std::runtime_error when the graph is invalid or fails.
Sink run_pass(const DetectOptions& o, const po::variables_map& vm, const sio::Sequence& seq, const std::string& label,
              const std::optional<Eigen::Vector3d>& tip) {
  Sink sink;
  sink.frames = seq.frames.size();
  sink.progress = o.progress;
  sink.label = label;
  sink.keep_edges = !o.debug_dir.empty();
  const std::string id = "detect-" + label;
  {
    std::lock_guard lk(g_sinks_m);
    g_sinks[id] = &sink;
  }
  struct Unregister {
    std::string id;
    ~Unregister() {
      std::lock_guard lk(g_sinks_m);
      g_sinks.erase(id);
    }
  } unregister{id};
  Registry& registry = load_registry(vm);
  LoadOptions lo;
  lo.sets = o.sets;
  const ResolvedGraph graph = resolve_graph(parse_graph(detect_graph(o, seq.camera.width, id, tip), "detect-graph", lo), registry);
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

// Pass 1's candidates -> the estimator (paper §3.2), which prefers the most
// distal well-supported optimum; nullopt (with the reason) if it cannot.
std::optional<Eigen::Vector3d> estimate(const sio::Sequence& seq, const Sink& pass1,
                                        const std::optional<Eigen::Vector3d>& previous) {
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
    const est::Estimate e = est::estimate_tip({seq.camera.K, seq.camera.width, seq.camera.height}, obs, {}, starts);
    return e.tip_hand;
  } catch (const est::EstimatorError& e) {
    std::cerr << "tipflow detect: note: no estimate (" << e.what() << "); keeping the last pass's candidates\n";
    return std::nullopt;
  }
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
      "robust: re-detection keeps candidates within this distance of the predicted tip [px]")(
      "prior-sigma", po::value<double>()->default_value(10.0),
      "robust: re-detection weights candidates by a Gaussian of this sigma around the predicted tip [px]; 0 = none")(
      "scale-exponent", po::value<double>()->default_value(0.85),
      "robust, multiscale: re-detection weights plane s by (r_s/r_1)^x against the pull toward r_min")(
      "debug-dir", po::value<std::string>(),
      "write one overlay PNG per frame here: edges coloured by weight, candidates, the tip circle at its scale")(
      "set", po::value<std::vector<std::string>>()->composing(),
      "COMPONENT.KEY=VALUE for the detection graph (components camera, edges, tip), e.g. --set tip.r_min=5")(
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
  if (o.prior_radius < 0 || o.prior_sigma < 0) throw std::invalid_argument("--prior-radius and --prior-sigma must be >= 0");
  if (o.passes < 1) throw std::invalid_argument("--passes must be at least 1");
  if (vm.count("set")) o.sets = vm["set"].as<std::vector<std::string>>();
  const std::string p = vm["progress"].as<std::string>();
  if (p != "auto" && p != "on" && p != "off") throw std::invalid_argument("--progress is auto, on or off");
  o.progress = p == "on" || (p == "auto" && isatty(STDERR_FILENO));
  return o;
}

int detect(const po::variables_map& vm) {
  const DetectOptions o = options_from(vm);
  if (!fs::is_directory(o.sequence))
    throw std::invalid_argument("sequence directory '" + o.sequence.string() + "' does not exist");
  const sio::Sequence seq = sio::read_sequence(o.sequence);
  const Sink pass1 = run_pass(o, vm, seq, o.robust ? "pass 1" : "detect", std::nullopt);
  Sink result = pass1;
  std::optional<Eigen::Vector3d> tip;
  // Each further pass re-detects near the tip that the previous pass's candidates
  // estimate; pass 1's unprompted candidates stay behind them for the estimator.
  for (int pass = 2; o.robust && pass <= o.passes; ++pass) {
    const auto next = estimate(seq, result, tip);
    if (!next) break;
    tip = next;
    std::cerr << "tipflow detect: estimate tip_hand = [" << tip->transpose() << "] m; pass " << pass
              << " re-detects near it\n";
    result = merge(run_pass(o, vm, seq, "pass " + std::to_string(pass), tip), pass1, o.top_k, 10.0);
  }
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
