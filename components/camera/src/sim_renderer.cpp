#include "tipflow/camera/sim_renderer.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "background.hpp"
#include "rasterizer.hpp"
#include "sensor_noise.hpp"
#include "tipflow/camera/errors.hpp"
#include "tipflow/camera/tools.hpp"

namespace tipflow::camera {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw RenderError("invalid RenderConfig: " + what);
}

const RenderConfig& validated(const RenderConfig& c) {
  require(c.width > 0 && c.height > 0 && c.width <= 16384 && c.height <= 16384,
          "width and height must be in 1..16384, got " + std::to_string(c.width) + "x" + std::to_string(c.height));
  require(c.K.allFinite() && c.K(0, 0) > 0 && c.K(1, 1) > 0, "K must be finite with fx, fy > 0");
  require(c.K(0, 1) == 0 && c.K(1, 0) == 0 && c.K(2, 0) == 0 && c.K(2, 1) == 0 && c.K(2, 2) == 1,
          "K must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  require(std::isfinite(c.noise_sigma) && c.noise_sigma >= 0 && c.noise_sigma <= 100,
          "noise_sigma must be in 0..100 grey levels");
  require(std::isfinite(c.background_rate), "background_rate must be finite");
  require(c.background_max_frames > 0, "background_max_frames must be positive");
  require(c.light_dir.allFinite() && c.light_dir.norm() > 1e-9, "light_dir must be a finite non-zero vector");
  require(std::isfinite(c.near_plane) && c.near_plane > 0, "near_plane must be positive");
  return c;
}

void require_rigid(const Eigen::Isometry3d& T, const char* name) {
  const Eigen::Matrix4d& m = T.matrix();
  const bool finite = m.allFinite();
  const bool rigid = finite && (T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-3 &&
                     T.linear().determinant() > 0 && m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
  if (!rigid)
    throw RenderError(std::string("RenderInput.") + name +
                      (finite ? " is not a rigid transform (rotation not orthonormal within 1e-3)" : " is not finite"));
}

}  // namespace

BackgroundMode parse_background_mode(const std::string& text) {
  if (text == "video") return BackgroundMode::video;
  if (text == "procedural") return BackgroundMode::procedural;
  if (text == "none") return BackgroundMode::none;
  throw RenderError("unknown background '" + text + "' (expected video, procedural or none)");
}

HandStyle parse_hand_style(const std::string& text) {
  if (text == "fist") return HandStyle::fist;
  if (text == "gripper") return HandStyle::gripper;
  throw RenderError("unknown hand '" + text + "' (expected fist or gripper)");
}

struct SimRenderer::Impl {
  explicit Impl(const RenderConfig& c)
      : config(validated(c)),
        tool(&camera::tool(c.tool)),
        background(c),
        noise(c.noise_sigma, c.seed, c.width, c.height),
        intrinsics{float(c.K(0, 0)), float(c.K(1, 1)), float(c.K(0, 2)), float(c.K(1, 2)), c.width, c.height},
        rasterizer(intrinsics, c.anti_aliasing ? 2 : 1, c.light_dir, c.near_plane) {}

  // The pinhole part of the paper's T_c (eq 1): the truth tip_px is T_c(x_t).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {config.K(0, 0) * p.x() / p.z() + config.K(0, 2), config.K(1, 1) * p.y() / p.z() + config.K(1, 2)};
  }

  // Semi-major axis of the projected tip circle (the disc of tip_radius about
  // the tip, normal to the tool axis z_H).
  double tip_radius_px(const Eigen::Isometry3d& T_cam_hand, const Eigen::Vector2d& centre) const {
    double extent = 0;
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * std::numbers::pi * k / 64;
      const Eigen::Vector3d rim = tool->tip_hand + tool->tip_radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      const Eigen::Vector3d p = T_cam_hand * rim;
      if (p.z() <= 0) return std::numeric_limits<double>::quiet_NaN();
      extent = std::max(extent, (project(p) - centre).norm());
    }
    return extent;
  }

  void fill_tip(const RenderInput& in, RenderOutput& out) const {
    const Eigen::Vector3d p = in.T_cam_hand * tool->tip_hand;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (p.z() <= 0) {
      out.tip_px = Eigen::Vector2d(nan, nan);
      out.tip_radius_px = nan;
      out.tip_visible = false;
      return;
    }
    out.tip_px = project(p);
    out.tip_radius_px = tip_radius_px(in.T_cam_hand, out.tip_px);
    const bool in_image = out.tip_px.x() >= -0.5 && out.tip_px.x() < config.width - 0.5 &&
                          out.tip_px.y() >= -0.5 && out.tip_px.y() < config.height - 0.5;
    out.tip_visible = p.z() > config.near_plane && in_image &&
                      !rasterizer.body_in_front(out.tip_px.x(), out.tip_px.y(), p.z());
  }

  RenderConfig config;
  const ToolModel* tool;
  detail::Background background;
  detail::SensorNoise noise;
  detail::Intrinsics intrinsics;
  detail::Rasterizer rasterizer;
};

SimRenderer::SimRenderer(const RenderConfig& config) : impl_(std::make_unique<Impl>(config)) {}
SimRenderer::~SimRenderer() = default;
SimRenderer::SimRenderer(SimRenderer&&) noexcept = default;
SimRenderer& SimRenderer::operator=(SimRenderer&&) noexcept = default;

const RenderConfig& SimRenderer::config() const { return impl_->config; }

RenderOutput SimRenderer::render(const RenderInput& in) {
  require_rigid(in.T_cam_hand, "T_cam_hand");
  if (in.T_cam_forearm) require_rigid(*in.T_cam_forearm, "T_cam_forearm");
  if (!std::isfinite(in.t)) throw RenderError("RenderInput.t is not finite");
  Impl& m = *impl_;

  RenderOutput out;
  m.background.frame(in.t, out.bgr);
  const Eigen::Isometry3d T_cam_forearm =
      in.T_cam_forearm ? *in.T_cam_forearm : in.T_cam_hand * Eigen::Translation3d(kWristOffsetX, 0, 0);
  // The fist first: it hides the tool's handle, whose samples then fail the
  // depth test before shading.
  m.rasterizer.clear();
  for (const MeshPart& part : arm_parts(m.config.hand))
    if (part.body == Body::hand) m.rasterizer.add(part, in.T_cam_hand);
  for (const MeshPart& part : m.tool->parts) m.rasterizer.add(part, in.T_cam_hand);
  for (const MeshPart& part : arm_parts(m.config.hand))
    if (part.body == Body::forearm) m.rasterizer.add(part, T_cam_forearm);
  m.rasterizer.rasterise();
  m.rasterizer.composite(out.bgr);
  m.fill_tip(in, out);
  m.noise.apply(out.bgr, in.t);
  return out;
}

}  // namespace tipflow::camera
