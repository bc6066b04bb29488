#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace tipflow::sequence_io::test {

// A fresh directory under the system temp directory, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::random_device seed;
    const auto base = std::filesystem::temp_directory_path();
    do {
      path_ = base / ("tipflow_sequence_io_" + std::to_string(seed()));
    } while (!std::filesystem::create_directory(path_));
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

// `text` with its single occurrence of `from` replaced by `to`.
inline std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  return text.replace(at, from.size(), to);
}

// 1-based line of the first occurrence of `needle` in `text`.
inline int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// A small valid sequence: 3 grey frames of 16x12. Frame 2 carries the keys
// that the error tests break, so a reported index of 2 cannot be luck.
inline const std::string kValidYaml = R"(format: tipflow-sequence/1
camera:
  width: 16
  height: 12
  K: [20, 0, 7.5, 0, 20, 5.5, 0, 0, 1]
frames:
  - image: frames/000000.png
    t: 0.0
    T_cam_hand: [1, 0, 0, 0.01, 0, 1, 0, 0.02, 0, 0, 1, 0.5, 0, 0, 0, 1]
    joints: [0.1, 0.2]
  - image: frames/000001.png
    t: 0.1
    T_cam_hand: [0, -1, 0, 0.01, 1, 0, 0, 0.02, 0, 0, 1, 0.5, 0, 0, 0, 1]
  - image: frames/000002.png
    t: 0.25
    T_cam_hand: [1, 0, 0, 0.03, 0, 1, 0, 0.04, 0, 0, 1, 0.6, 0, 0, 0, 1]
    truth_tip_px: [3, 4]
    truth_tip_radius_px: 2.5
    colour_of_the_day: blue
truth:
  tip_hand: [0, 0, 0.2]
  tip_radius: 0.01
vendor_extension: {anything: [1, 2]}
)";

inline cv::Mat test_image(int width, int height, int type, int seed) {
  cv::Mat image(height, width, type);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(256));
  image.at<unsigned char>(0, 0) = static_cast<unsigned char>(seed);
  return image;
}

// Writes `yaml` as SEQ/sequence.yaml plus three valid 16x12 grey PNGs.
inline void write_small_sequence(const std::filesystem::path& dir,
                                 const std::string& yaml = kValidYaml) {
  write_text(dir / "sequence.yaml", yaml);
  std::filesystem::create_directories(dir / "frames");
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frames/%06d.png", i);
    REQUIRE(cv::imwrite((dir / name).string(), test_image(16, 12, CV_8UC1, i)));
  }
}

}  // namespace tipflow::sequence_io::test
