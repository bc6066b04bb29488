// tipflow_perception_eval: (a) writes simulated test sequences, (b) scores a
// detections CSV against a sequence's truth.
//   tipflow_perception_eval make DIR [--tools bottle,cup,...] [--seeds 1,2] [--frames 200] [--duration 15]
//                                    [--size 640x480] [--background video|procedural|none]
//   tipflow_perception_eval score SEQ_DIR FILE.csv
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "perception_eval.hpp"

namespace pe = tipflow::perception_eval;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');) out.push_back(x);
  return out;
}

int make(int argc, char** argv) {
  const std::string dir = argv[2];
  std::vector<std::string> tools{"bottle", "cup", "brush", "screwdriver"};
  std::vector<std::string> seeds{"1", "2"};
  pe::SimSequenceSpec spec;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--tools") tools = split(v);
    else if (k == "--seeds") seeds = split(v);
    else if (k == "--frames") spec.frames = std::stoi(v);
    else if (k == "--background") spec.background = v;
    else if (k == "--duration") spec.duration_s = std::stod(v);
    else if (k == "--size") {
      const auto x = v.find('x');
      if (x == std::string::npos) throw std::invalid_argument("--size is WxH, e.g. 320x240");
      spec.width = std::stoi(v.substr(0, x));
      spec.height = std::stoi(v.substr(x + 1));
    } else throw std::invalid_argument("unknown option " + k);
  }
  for (const auto& tool : tools)
    for (const auto& seed : seeds) {
      spec.tool = tool;
      spec.seed = std::stoull(seed);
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
    if (cmd == "make" && argc >= 3) return make(argc, argv);
    if (cmd == "score" && argc == 4) {
      const pe::Score s = pe::score_detections(argv[2], argv[3]);
      std::printf("visible %d  first %.3f  top5 %.3f  median_scale_ratio %.2f\n", s.visible, s.first_hit_rate(),
                  s.top5_hit_rate(), s.median_scale_ratio);
      return 0;
    }
    std::cerr << "usage: tipflow_perception_eval make DIR [--tools a,b] [--seeds 1,2] [--frames N] [--duration S] [--size WxH] [--background video]\n"
                 "       tipflow_perception_eval score SEQ_DIR FILE.csv\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tipflow_perception_eval: error: " << e.what() << "\n";
    return 1;
  }
}
