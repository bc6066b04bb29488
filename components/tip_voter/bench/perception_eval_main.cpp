// tipflow_perception_eval: (a) writes simulated test sequences, (b) scores a
// detections CSV against a sequence's truth.
//   tipflow_perception_eval make DIR [--tools bottle,cup,...] [--seeds 1,2] [--frames 200] [--duration 15]
//                                    [--size 640x480] [--background video|procedural|none] [--hand fist|gripper]
//                                    [--hand-frame grip|random|x,y,z,rx,ry,rz] [--turn-about grip|hand]
//                                    [--poses hand|grip]
//   tipflow_perception_eval score SEQ_DIR FILE.csv
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <cstdlib>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "perception_eval.hpp"
#include "tipflow/camera/sim_renderer.hpp"

namespace pe = tipflow::perception_eval;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');) out.push_back(x);
  return out;
}

constexpr const char* kUsage =
    "usage: tipflow_perception_eval make DIR [--tools a,b] [--seeds 1,2] [--frames N] [--duration S] [--size WxH]\n"
    "                                    [--background video|procedural|none] [--hand fist|gripper]\n"
    "                                    [--hand-frame grip|random|x,y,z,rx,ry,rz]\n"
    "                                    [--turn-about grip|hand] [--poses hand|grip]\n"
    "                                    [--poses-from SEQ_DIR [--replay-turn DEG]]\n"
    "       tipflow_perception_eval score SEQ_DIR FILE.csv\n"
    "  make: simulated sequences DIR/TOOL-SEED (frames, poses, truth) in tipflow-sequence/1\n"
    "    --hand        the hand's look: fist (default: skin, a thumb, a blue sleeve) or gripper (dark\n"
    "                  blocks and a dark forearm, a look the detector was not tuned on)\n"
    "    --hand-frame  the hand frame the poses and truth are given in: grip (default: the tool along z\n"
    "                  through the origin), random (drawn from each seed: origin 0.04-0.12 m from the grip,\n"
    "                  random orientation; the images are the same), or x,y,z [m],rx,ry,rz [deg, fixed-axis\n"
    "                  X then Y then Z] of {H} in the tool's frame\n"
    "    --turn-about  the point the exploration turns about: grip (default; the images do not depend on\n"
    "                  --hand-frame) or hand ({H}'s origin, beside the tool, as the shared sample's renderer;\n"
    "                  with --hand-frame random, {H} then keeps the grip's orientation)\n"
    "    --poses       the frame the poses and truth are written in: hand (default, --hand-frame's) or grip\n"
    "                  (the images as --hand-frame and --turn-about make them, the poses in the grip frame:\n"
    "                  what differs from hand is only what reads {H}'s origin). The shared sample's grip,\n"
    "                  9 cm beside {H}'s origin and 3.4 cm behind it: --hand-frame -0.088,-0.004,0.034,0,0,0\n"
    "                  --turn-about hand\n"
    "    --poses-from  replay another sequence's hand motion: its T_cam_hand, times and camera (K, size)\n"
    "                  for every frame, with --hand-frame placing the tool in its hand frame; the\n"
    "                  shared sample's brush lies along +y of {H}, its grip about 0.1 m beside the\n"
    "                  origin: --poses-from ../shared/samples/brush-320x240\n"
    "                  --hand-frame -0.103,0.003,0.035,90,0,0 (--frames, --duration, --size and\n"
    "                  --turn-about do not apply)\n"
    "    --replay-turn the replayed motion turned about {H}'s mean place by a rotation drawn from the\n"
    "                  seed, up to DEG about the line of sight (a third of it about the image axes);\n"
    "                  an odd seed also replays it backwards (default 0)\n"
    "  score: first / top-5 hit rates and the scale ratio of FILE.csv against SEQ_DIR's truth\n";

// `v`, the value of `option`, read as a T by std::from_chars, all of it;
// otherwise an error that names the option.
template <typename T>
T parse(const std::string& option, const std::string& v) {
  T out{};
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (ec != std::errc{} || end != v.data() + v.size() || v.empty())
    throw std::invalid_argument(option + ": '" + v + "' is not a number");
  return out;
}

Eigen::Isometry3d hand_frame_from(const std::string& v) {
  const auto x = split(v);
  if (x.size() != 6) throw std::invalid_argument("--hand-frame is grip, random or x,y,z,rx,ry,rz (6 numbers), not " + v);
  double n[6];
  for (int i = 0; i < 6; ++i) n[i] = parse<double>("--hand-frame", x[static_cast<std::size_t>(i)]);
  constexpr double kDeg = std::numbers::pi / 180.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(n[5] * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(n[4] * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(n[3] * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(n[0], n[1], n[2]);
  return T;
}

int make(int argc, char** argv) {
  const std::string dir = argv[2];
  std::string hand_frame = "grip";
  std::vector<std::string> tools{"bottle", "cup", "brush", "screwdriver"};
  std::vector<std::string> seeds{"1", "2"};
  pe::SimSequenceSpec spec;
  if ((argc - 3) % 2 != 0) throw std::invalid_argument(std::string("option ") + argv[argc - 1] + " has no value");
  std::set<std::string> given;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    given.insert(k);
    if (k == "--tools") tools = split(v);
    else if (k == "--seeds") seeds = split(v);
    else if (k == "--frames") spec.frames = parse<int>(k, v);
    else if (k == "--background") spec.background = v;
    else if (k == "--hand") {
      tipflow::camera::parse_hand_style(v);  // refused here, before any sequence is written
      spec.hand = v;
    }
    else if (k == "--duration") spec.duration_s = parse<double>(k, v);
    else if (k == "--hand-frame") hand_frame = v;
    else if (k == "--turn-about") {
      if (v != "grip" && v != "hand") throw std::invalid_argument("--turn-about is grip or hand, not " + v);
      spec.turn_about_hand = v == "hand";
    }
    else if (k == "--poses") {
      if (v != "grip" && v != "hand") throw std::invalid_argument("--poses is hand or grip, not " + v);
      spec.poses_in_grip = v == "grip";
    }
    else if (k == "--poses-from") spec.poses_from = v;
    else if (k == "--replay-turn") spec.replay_turn_deg = parse<double>(k, v);
    else if (k == "--size") {
      const auto x = v.find('x');
      if (x == std::string::npos) throw std::invalid_argument("--size is WxH, e.g. 320x240");
      spec.width = parse<int>(k, v.substr(0, x));
      spec.height = parse<int>(k, v.substr(x + 1));
    } else throw std::invalid_argument("unknown option " + k);
  }
  // With --poses-from the frames, their times, the camera and the motion
  // are the replayed sequence's: the sweep's own options do not apply.
  if (given.count("--poses-from"))
    for (const char* sweep_only : {"--frames", "--duration", "--size", "--turn-about"})
      if (given.count(sweep_only))
        throw std::invalid_argument(std::string(sweep_only) + " does not apply with --poses-from: the frames, their "
                                    "times, the camera and the motion are the replayed sequence's");
  if (given.count("--replay-turn") && !given.count("--poses-from"))
    throw std::invalid_argument("--replay-turn needs --poses-from");
  if (spec.replay_turn_deg < 0 || spec.replay_turn_deg > 180)
    throw std::invalid_argument("--replay-turn is an angle of 0-180 deg");
  for (const auto& tool : tools)
    for (const auto& seed : seeds) {
      spec.tool = tool;
      spec.seed = parse<std::uint64_t>("--seeds", seed);
      if (hand_frame == "random") {
        spec.T_grip_hand = pe::random_hand_frame(spec.seed);
        // Turned about {H}'s origin, a random orientation of {H} would point
        // the tool anywhere (at the camera, behind the fist): the random
        // frame keeps only its origin then, and the tool points as usual.
        if (spec.turn_about_hand) spec.T_grip_hand.linear().setIdentity();
      } else if (hand_frame != "grip") {
        spec.T_grip_hand = hand_frame_from(hand_frame);
      }
      const std::string out = dir + "/" + tool + "-" + seed;
      pe::write_sim_sequence(out, spec);
      std::cout << out << "\n";
    }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "-h" || cmd == "--help" || (argc > 2 && (std::string(argv[2]) == "-h" || std::string(argv[2]) == "--help"))) {
      std::cout << kUsage;
      return 0;
    }
    if (cmd == "make" && argc >= 3) return make(argc, argv);
    if (cmd == "score" && argc == 4) {
      const pe::Score s = pe::score_detections(argv[2], argv[3]);
      std::printf("visible %d  first %.3f  top5 %.3f  median_scale_ratio %.2f\n", s.visible, s.first_hit_rate(),
                  s.top5_hit_rate(), s.median_scale_ratio);
      return 0;
    }
    std::cerr << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tipflow_perception_eval: error: " << e.what() << "\n";
    return 1;
  }
}
