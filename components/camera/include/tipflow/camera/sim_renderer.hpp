#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace tipflow::camera {

// video: frames of a recorded scene with people walking (the paper's noise
// source, §6 Figure 9); procedural: drawn walkers, only when asked for;
// none: black, for ground-truth checks.
enum class BackgroundMode { video, procedural, none };

// Parses "video", "procedural" or "none"; throws RenderError otherwise.
BackgroundMode parse_background_mode(const std::string& text);

// How the robot's hand looks (see arm_parts in tools.hpp).
enum class HandStyle { fist, gripper };

// Parses "fist" or "gripper"; throws RenderError otherwise.
HandStyle parse_hand_style(const std::string& text);

inline const char* kDefaultBackgroundVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

struct RenderConfig {
  int width = 640;   // pixels
  int height = 480;  // pixels
  Eigen::Matrix3d K = (Eigen::Matrix3d() << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1).finished();
  std::string tool = "screwdriver";
  BackgroundMode background = BackgroundMode::video;
  HandStyle hand = HandStyle::fist;
  std::string background_video = kDefaultBackgroundVideo;
  int background_max_frames = 200;  // frames decoded into memory at start-up, then looped
  double background_rate = 1.0;     // seconds of video per second of t
  double noise_sigma = 2.0;         // sensor noise standard deviation, grey levels
  std::uint64_t seed = 1;
  Eigen::Vector3d light_dir{-0.35, -0.75, -0.55};  // towards the light, in {C}; normalised on use
  bool anti_aliasing = true;        // 2x2 supersampling of the foreground
  double near_plane = 0.05;         // metres; triangles nearer than this are not drawn
};

struct RenderInput {
  Eigen::Isometry3d T_cam_hand = Eigen::Isometry3d::Identity();
  // Pose of the forearm frame {F} (origin at the wrist centre, forearm along
  // -x_F). Absent: the forearm is rigid with the hand, wrist at x_H = -0.06.
  std::optional<Eigen::Isometry3d> T_cam_forearm;
  double t = 0.0;  // seconds; picks the background frame and the noise
};

struct RenderOutput {
  cv::Mat bgr;              // CV_8UC3, width x height
  Eigen::Vector2d tip_px;   // projection of the tip; NaN if it is behind the camera
  double tip_radius_px = 0; // semi-major axis of the projected tip circle
  bool tip_visible = false; // in front of the camera, inside the image, not hidden by fist or forearm
};

class SimRenderer {
public:
  // Throws RenderError for an unknown tool, an unreadable background video or
  // an invalid config field.
  explicit SimRenderer(const RenderConfig& config);
  ~SimRenderer();
  SimRenderer(SimRenderer&&) noexcept;
  SimRenderer& operator=(SimRenderer&&) noexcept;

  // Deterministic: the same config and input give a bit-identical image.
  // Throws RenderError for a non-rigid or non-finite pose or a non-finite t.
  RenderOutput render(const RenderInput& input);

  const RenderConfig& config() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tipflow::camera
