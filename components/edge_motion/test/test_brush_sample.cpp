#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "tipflow/edge_motion/edge_motion.hpp"

namespace em = tipflow::edge_motion;

namespace {

// The shared sample; its truth is read here, in the test, and never by the library.
const std::string kSample = TIPFLOW_SAMPLE_DIR;

struct Frame {
  cv::Mat gray;
  Eigen::Isometry3d T_cam_hand;
  cv::Point2f truth_tip;
};

struct Sample {
  Eigen::Matrix3d K;
  std::vector<Frame> frames;
};

Sample load_sample() {
  const YAML::Node root = YAML::LoadFile(kSample + "/sequence.yaml");
  Sample s;
  const auto k = root["camera"]["K"].as<std::vector<double>>();
  s.K = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k.data());
  for (const auto& f : root["frames"]) {
    const auto t = f["T_cam_hand"].as<std::vector<double>>();
    const auto tip = f["truth_tip_px"].as<std::vector<double>>();
    Frame frame{cv::imread(kSample + "/" + f["image"].as<std::string>(), cv::IMREAD_GRAYSCALE), Eigen::Isometry3d::Identity(),
                cv::Point2f(static_cast<float>(tip[0]), static_cast<float>(tip[1]))};
    frame.T_cam_hand.matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(t.data());
    s.frames.push_back(frame);
  }
  return s;
}

cv::Point2f project(const Eigen::Matrix3d& K, const Eigen::Vector3d& x) {
  const Eigen::Vector3d u = K * x;
  return {static_cast<float>(u.x() / u.z()), static_cast<float>(u.y() / u.z())};
}

double distance_to_segment(cv::Point2f p, cv::Point2f a, cv::Point2f b) {
  const cv::Point2f ab = b - a;
  const double s = std::clamp(static_cast<double>((p - a).dot(ab)) / std::max(1e-9, static_cast<double>(ab.dot(ab))), 0.0, 1.0);
  return cv::norm(p - (a + static_cast<float>(s) * ab));
}

struct Share {
  double weight_near_tool = 0.0;  // fraction of all weight
  double top_near_tool = 0.0;     // fraction of the 20 heaviest edges
};

// "On the tool or fist": within 15 px of the segment from the palm's projection to the labelled
// tip, or within 35 px of the palm (the fist, ~0.045 m in radius at ~0.45 m depth).
Share share_near_tool(const em::Result& r, cv::Point2f palm, cv::Point2f tip) {
  std::vector<std::pair<float, bool>> w;
  double total = 0.0, near = 0.0;
  for (const auto& e : r.edges) {
    const bool is_near = distance_to_segment(e.p, palm, tip) < 15.0 || cv::norm(e.p - palm) < 35.0;
    w.emplace_back(e.weight, is_near);
    total += e.weight;
    if (is_near) near += e.weight;
  }
  const size_t top = std::min<size_t>(20, w.size());
  std::partial_sort(w.begin(), w.begin() + static_cast<long>(top), w.end(), [](auto& a, auto& b) { return a.first > b.first; });
  const auto top_near = std::count_if(w.begin(), w.begin() + static_cast<long>(top), [](auto& x) { return x.second; });
  return {total > 0.0 ? near / total : 0.0, top > 0 ? static_cast<double>(top_near) / static_cast<double>(top) : 0.0};
}

}  // namespace

TEST_CASE("on the brush sample the heaviest edges are on the moving tool, more so with the gate") {
  const Sample s = load_sample();
  REQUIRE(s.frames.size() == 60);
  const em::EdgeMotion motion;
  double plain_share = 0.0, gated_share = 0.0, plain_top = 0.0, gated_top = 0.0;
  int plain_top_majority = 0, gated_top_majority = 0;
  const int pairs = static_cast<int>(s.frames.size()) - 1;
  for (int i = 1; i <= pairs; ++i) {
    const Frame &prev = s.frames[i - 1], &cur = s.frames[i];
    REQUIRE(!cur.gray.empty());
    const em::Gate gate{prev.T_cam_hand, cur.T_cam_hand, s.K};
    const cv::Point2f palm = project(s.K, cur.T_cam_hand.translation());
    const Share plain = share_near_tool(motion.process(prev.gray, cur.gray), palm, cur.truth_tip);
    const Share gated = share_near_tool(motion.process(prev.gray, cur.gray, &gate), palm, cur.truth_tip);
    plain_share += plain.weight_near_tool / pairs;
    gated_share += gated.weight_near_tool / pairs;
    plain_top += plain.top_near_tool / pairs;
    gated_top += gated.top_near_tool / pairs;
    plain_top_majority += plain.top_near_tool > 0.5;
    gated_top_majority += gated.top_near_tool > 0.5;
  }
  WARN("plain share " << plain_share << " gated share " << gated_share << " plain top " << plain_top << " gated top "
                      << gated_top << " majority " << plain_top_majority << " / " << gated_top_majority);
  // People walking behind the tool take much of the plain weight; the gate removes most of it.
  REQUIRE(gated_share > 1.5 * plain_share);
  REQUIRE(gated_top > 2.0 * plain_top);
  REQUIRE(gated_top > 0.35);
  REQUIRE(gated_top_majority > 3 * plain_top_majority);
}
