#include "tipflow/camera/tools.hpp"

#include <cmath>
#include <map>
#include <numbers>

#include "geometry.hpp"
#include "textures.hpp"
#include "tipflow/camera/errors.hpp"

namespace tipflow::camera {
namespace {

using detail::disc;
using detail::Facing;
using detail::lathe;
using detail::Ring;

Material material(cv::Mat texture, float specular = 0.0f, float shininess = 20.0f) {
  Material m;
  m.texture = std::move(texture);
  m.specular = specular;
  m.shininess = shininess;
  return m;
}

ToolModel make_tool(std::string name, std::string description, double tip_z, double tip_radius) {
  ToolModel t;
  t.name = std::move(name);
  t.description = std::move(description);
  t.tip_hand = Eigen::Vector3d(0, 0, tip_z);
  t.tip_radius = tip_radius;
  return t;
}

// Plastic water bottle held by its body; the tip is the centre of the open mouth.
ToolModel bottle() {
  ToolModel t = make_tool("bottle", "plastic bottle with a paper label, open mouth", 0.20, 0.0145);
  const Material plastic = material(detail::plain({190, 215, 180}, 0.05, 1), 0.55f, 40.0f);
  t.parts.push_back(disc(-0.07, 0.030, 0.030, Facing::down, 40, plastic));
  t.parts.push_back(lathe({{-0.07, 0.030}, {-0.066, 0.032}, {0.04, 0.032}}, 40, plastic));
  t.parts.push_back(lathe({{0.04, 0.0322}, {0.11, 0.0322}}, 40, material(detail::bottle_label(), 0.15f)));
  t.parts.push_back(lathe({{0.11, 0.032}, {0.125, 0.031}, {0.14, 0.026}, {0.155, 0.018},
                           {0.165, 0.0145}, {0.19, 0.0135}},
                          40, plastic));
  t.parts.push_back(lathe({{0.19, 0.0135}, {0.19, 0.016}, {0.194, 0.016}, {0.196, 0.0145},
                           {0.20, 0.0145}, {0.20, 0.0115}, {0.185, 0.0115}},
                          40, plastic));
  t.parts.push_back(disc(0.185, 0.0115, 0.0115, Facing::up, 40, material(detail::plain({45, 60, 45}, 0.1, 2))));
  return t;
}

// Printed paper cup held near its base; the tip is the centre of the rim.
ToolModel cup() {
  ToolModel t = make_tool("cup", "paper cup with a printed pattern, wide open rim", 0.123, 0.0405);
  const Material inside = material(detail::plain({215, 225, 230}, 0.05, 3));
  t.parts.push_back(disc(-0.03, 0.03, 0.03, Facing::down, 48, inside));
  t.parts.push_back(lathe({{-0.03, 0.030}, {0.12, 0.040}}, 48, material(detail::cup_print(), 0.1f)));
  t.parts.push_back(lathe({{0.12, 0.040}, {0.1215, 0.0412}, {0.123, 0.0405}, {0.123, 0.0392},
                           {0.1215, 0.0391}, {-0.025, 0.0292}},
                          48, inside));
  t.parts.push_back(disc(-0.025, 0.0292, 0.0292, Facing::up, 48, material(detail::plain({150, 165, 175}, 0.1, 4))));
  return t;
}

// Round paint brush; the tip is the end of the bristle tuft.
ToolModel brush() {
  ToolModel t = make_tool("brush", "paint brush: wooden handle, metal ferrule, bristle tuft", 0.21, 0.012);
  t.parts.push_back(lathe({{-0.09, 0.0}, {-0.0895, 0.004}, {-0.088, 0.006}, {-0.085, 0.007},
                           {0.05, 0.0085}, {0.10, 0.0075}, {0.115, 0.0085}},
                          24, material(detail::wood_grain({40, 50, 160}, 5), 0.35f, 30.0f)));
  t.parts.push_back(lathe({{0.115, 0.0095}, {0.118, 0.0105}, {0.155, 0.0115}, {0.158, 0.012}},
                          32, material(detail::brushed_metal({175, 180, 185}), 0.8f, 60.0f)));
  t.parts.push_back(lathe({{0.158, 0.0118}, {0.17, 0.0122}, {0.19, 0.012}, {0.20, 0.0105},
                           {0.206, 0.008}, {0.209, 0.004}, {0.21, 0.0}},
                          40, material(detail::bristles())));
  return t;
}

// Flat-blade screwdriver; the tip is the centre of the blade's edge.
ToolModel screwdriver() {
  ToolModel t = make_tool("screwdriver", "flat screwdriver: fluted plastic handle, steel blade", 0.21, 0.003);
  t.parts.push_back(lathe({{-0.065, 0.0}, {-0.064, 0.007}, {-0.06, 0.013}, {0.05, 0.015},
                           {0.06, 0.013}, {0.07, 0.007}, {0.075, 0.005}},
                          40, material(detail::grip_flutes({30, 160, 230}, 10), 0.4f, 30.0f)));
  const Material steel = material(detail::brushed_metal({160, 165, 170}), 0.9f, 80.0f);
  t.parts.push_back(lathe({{0.075, 0.003}, {0.19, 0.003}, {0.21, 0.003, 0.0007}}, 16, steel));
  t.parts.push_back(disc(0.21, 0.003, 0.0007, Facing::up, 16, steel));
  return t;
}

// Felt-tip marker; the tip is the end of the felt nib.
ToolModel marker() {
  ToolModel t = make_tool("marker", "felt-tip marker: labelled barrel, conical nib", 0.135, 0.0025);
  t.parts.push_back(lathe({{-0.07, 0.0}, {-0.069, 0.006}, {-0.066, 0.0085}, {0.10, 0.0085}},
                          32, material(detail::marker_barrel(), 0.5f, 40.0f)));
  t.parts.push_back(lathe({{0.10, 0.0085}, {0.115, 0.005}, {0.12, 0.004}}, 32,
                          material(detail::plain({40, 40, 40}, 0.05, 6), 0.5f, 40.0f)));
  t.parts.push_back(lathe({{0.12, 0.0025}, {0.13, 0.0022}, {0.133, 0.0015}, {0.135, 0.0}}, 16,
                          material(detail::plain({90, 30, 20}, 0.2, 7))));
  return t;
}

const std::map<std::string, ToolModel>& registry() {
  static const std::map<std::string, ToolModel> tools = [] {
    std::map<std::string, ToolModel> m;
    for (ToolModel t : {bottle(), brush(), cup(), marker(), screwdriver()}) m.emplace(t.name, std::move(t));
    return m;
  }();
  return tools;
}

// v coordinate of height z on the fist's rounded box (see detail::superellipsoid).
double fist_v(double z, double c, double n) {
  const double s = std::copysign(std::pow(std::abs(z / c), n / 2.0), z);
  return (std::asin(s) + std::numbers::pi / 2) / std::numbers::pi;
}

// Appends the cuff and the forearm in {F} (lathes run along their +z, turned
// onto -x_F), and marks every part: the ones before them are the hand's.
void add_forearm(std::vector<MeshPart>& parts, const Material& cuff, const Material& sleeve) {
  const std::size_t hand_parts = parts.size();
  const Eigen::Isometry3d along_minus_x(Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()));
  parts.push_back(lathe({{-0.03, 0.030}, {0.01, 0.031}, {0.03, 0.033}}, 32, cuff, along_minus_x));
  parts.push_back(lathe({{0.03, 0.0}, {0.03, 0.039}, {0.04, 0.041}, {0.25, 0.046}, {0.26, 0.045}}, 40,
                        sleeve, along_minus_x));
  parts.push_back(disc(0.26, 0.045, 0.045, Facing::up, 40, sleeve, along_minus_x));
  for (std::size_t i = 0; i < parts.size(); ++i) {
    parts[i].is_tool = false;
    parts[i].body = i < hand_parts ? Body::hand : Body::forearm;
  }
}

std::vector<MeshPart> build_arm() {
  std::vector<MeshPart> parts;
  const double c = 0.046, n = 3.0;
  const Material skin = material(detail::fist_skin({fist_v(-0.02, c, n), fist_v(0.0, c, n), fist_v(0.02, c, n)}, 0.2), 0.15f, 15.0f);
  parts.push_back(detail::superellipsoid({0.05, 0.045, c}, n, 36, 24, skin));

  const Eigen::Vector3d thumb_from(-0.035, -0.04, 0.03), thumb_to(0.025, -0.035, 0.04);
  Eigen::Isometry3d thumb = Eigen::Isometry3d::Identity();
  thumb.translate(thumb_from).rotate(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), thumb_to - thumb_from));
  const double len = (thumb_to - thumb_from).norm(), r = 0.012;
  std::vector<Ring> capsule;
  for (int k = 0; k <= 6; ++k) {
    const double a = std::numbers::pi / 2 * k / 6;
    capsule.push_back({-r * std::cos(a), r * std::sin(a)});
  }
  for (int k = 6; k >= 0; --k) {
    const double a = std::numbers::pi / 2 * k / 6;
    capsule.push_back({len + r * std::cos(a) * 0.8, r * std::sin(a)});
  }
  parts.push_back(lathe(capsule, 24, material(detail::plain({120, 155, 210}, 0.15, 8), 0.15f, 15.0f), thumb));

  add_forearm(parts, material(detail::plain({120, 155, 210}, 0.15, 9), 0.1f, 15.0f),
              material(detail::sleeve_fabric(), 0.05f, 10.0f));
  return parts;
}

// A hand of another look than the fist: two dark rounded blocks, the larger
// about the grip and a step beside the tool, and a dark forearm of the
// fist's shape. Its edges are straight and its shading flat where the fist's
// are round and textured; only its appearance differs, not the kinematics.
std::vector<MeshPart> build_gripper() {
  std::vector<MeshPart> parts;
  const Material dark = material(detail::plain({38, 36, 34}, 0.25, 21), 0.2f, 12.0f);
  parts.push_back(detail::superellipsoid({0.05, 0.042, 0.036}, 8.0, 36, 24, dark));
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translate(Eigen::Vector3d(-0.035, 0.0, 0.046));
  parts.push_back(detail::superellipsoid({0.024, 0.038, 0.016}, 8.0, 24, 16, dark, step));

  const Material sleeve = material(detail::plain({52, 50, 48}, 0.2, 22), 0.1f, 10.0f);
  add_forearm(parts, sleeve, sleeve);
  return parts;
}

}  // namespace

const ToolModel& tool(const std::string& name) {
  const auto& tools = registry();
  const auto it = tools.find(name);
  if (it == tools.end()) {
    std::string known;
    for (const auto& [k, v] : tools) known += (known.empty() ? "" : ", ") + k;
    throw RenderError("unknown tool '" + name + "' (known tools: " + known + ")");
  }
  return it->second;
}

std::vector<std::string> tool_names() {
  std::vector<std::string> names;
  for (const auto& [k, v] : registry()) names.push_back(k);
  return names;
}

const std::vector<MeshPart>& arm_parts(HandStyle style) {
  static const std::vector<MeshPart> fist = build_arm();
  static const std::vector<MeshPart> gripper = build_gripper();
  return style == HandStyle::gripper ? gripper : fist;
}

}  // namespace tipflow::camera
