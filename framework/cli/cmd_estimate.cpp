// tipflow estimate: the 3D tip estimate (paper §3.2, eq 1-2) of a recorded
// sequence from a detections file, written as the spec's estimate YAML.
#include <filesystem>
#include <iomanip>

#include "options.hpp"
#include "tipflow/estimator/estimate_file.hpp"
#include "tipflow/estimator/estimator.hpp"
#include "tipflow/sequence_io/sequence_io.hpp"

namespace tipflow::cli {
namespace {

namespace est = tipflow::estimator;
namespace sio = tipflow::sequence_io;

void add_estimate_options(po::options_description& desc) {
  desc.add_options()("help,h", "show this help")("sequence", po::value<std::string>()->required(),
                                                  "sequence directory (its truth is never read)")(
      "detections", po::value<std::string>()->required(),
      "detections CSV (frame,u,v,scale_px,score); every candidate of a frame is used, best first")(
      "out", po::value<std::string>()->required(), "estimate YAML to write")(
      "sigma-t", po::value<double>()->default_value(3.0), "sigma_t of N_t, detection noise [px] (eq 1)")(
      "sigma-f", po::value<double>()->default_value(-1.0),
      "sigma_f of N_f, false detections [px] (eq 1); < 0: max(width, height) / 2")(
      "false-prob,m", po::value<double>()->default_value(0.3), "mixing parameter m, P(false detection) (eq 1)")(
      "max-distance", po::value<double>()->default_value(1.0), "prior: tip at most this far from the hand [m] (eq 2)")(
      "max-candidates", po::value<int>()->default_value(5), "candidates used per frame")(
      "min-detections", po::value<int>()->default_value(5), "frames with detections needed");
  add_robot_option(desc, "the estimate");
}

est::Config config_from(const po::variables_map& vm) {
  est::Config c;
  c.sigma_t_px = vm["sigma-t"].as<double>();
  c.sigma_f_px = vm["sigma-f"].as<double>();
  c.false_detection_prob = vm["false-prob"].as<double>();
  c.max_distance_from_hand = vm["max-distance"].as<double>();
  c.max_candidates_per_frame = vm["max-candidates"].as<int>();
  c.min_detections = vm["min-detections"].as<int>();
  c.body = robot_hand_body(vm, "estimate");
  return c;
}

// One observation per frame with detections: its pose and every candidate.
std::vector<est::Observation> observations(const sio::Sequence& seq, const std::vector<sio::FrameDetections>& dets) {
  std::vector<est::Observation> obs;
  for (const auto& fd : dets) {
    est::Observation o;
    o.T_cam_hand.matrix() = seq.frames[fd.frame].T_cam_hand;
    for (const auto& row : fd.candidates)
      o.candidates.push_back(est::Candidate{row.u, row.v, row.scale_px.value_or(-1.0), row.score});
    obs.push_back(std::move(o));
  }
  return obs;
}

}  // namespace

static int cmd_estimate(const Args& args) {
  po::options_description desc("tipflow estimate options");
  add_estimate_options(desc);
  po::positional_options_description pos;
  pos.add("sequence", 1);
  po::variables_map vm;
  if (!parse(args, desc, pos, vm, "tipflow estimate SEQ_DIR --detections FILE.csv --out FILE.yaml [model options]"))
    return 0;
  try {
    const est::Config config = config_from(vm);
    const sio::Sequence seq = sio::read_sequence(vm["sequence"].as<std::string>());
    const auto dets = sio::read_detections(vm["detections"].as<std::string>(), seq.frames.size());
    const est::Camera camera{seq.camera.K, seq.camera.width, seq.camera.height};
    const est::Estimate e = est::estimate_tip(camera, observations(seq, dets), config);
    const sio::EstimateFile file = est::to_estimate_file(e);
    for (const auto& n : file.notes) std::cerr << "tipflow estimate: " << n << "\n";
    sio::write_estimate(vm["out"].as<std::string>(), file);
    std::cout << std::fixed << std::setprecision(4) << "tip_hand [m]: " << e.tip_hand.transpose() << "\n"
              << "detections used/total: " << e.detections_used << "/" << e.detections_total << ", reprojection rms "
              << std::setprecision(2) << e.reprojection_rms_px << " px\nwritten: " << vm["out"].as<std::string>()
              << "\n";
    return 0;
  } catch (const sio::SequenceError& e) {
    std::cerr << "tipflow estimate: error: " << e.what() << "\n";
  } catch (const est::EstimatorError& e) {
    std::cerr << "tipflow estimate: error: " << e.what() << "; no estimate written\n";
  }
  return 1;
}

TIPFLOW_CLI_COMMAND("estimate", "estimate a tool tip in the hand frame from a sequence and its detections",
                    cmd_estimate, 50)

}  // namespace tipflow::cli
