#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "tipflow/camera/mesh.hpp"
#include "tipflow/camera/sim_renderer.hpp"

namespace tipflow::camera {

// A tool held in the hand: its meshes in the hand frame {H} and its tip, the
// most distal point along +z_H (the feature the paper detects and estimates).
struct ToolModel {
  std::string name;
  std::string description;
  Eigen::Vector3d tip_hand;  // metres, in {H}
  double tip_radius = 0.0;   // metres, radius of the tip disc around tip_hand, normal to z_H
  std::vector<MeshPart> parts;
};

// The built-in tools: bottle, brush, cup, marker, screwdriver.
// Throws RenderError naming the known tools if `name` is not one of them.
const ToolModel& tool(const std::string& name);
std::vector<std::string> tool_names();

// The robot's hand (around the origin of {H}) and forearm (in the forearm
// frame {F}: origin at the wrist centre, the forearm running along -x_F).
// fist: a skin-coloured fist with a thumb and a blue sleeve (the default);
// gripper: dark blocks and a dark forearm, a hand of another look (as the
// shared sample's renderer draws it), to test what was not tuned on.
const std::vector<MeshPart>& arm_parts(HandStyle style = HandStyle::fist);

// Where the wrist centre sits in {H} when no forearm pose is given.
inline constexpr double kWristOffsetX = -0.06;

}  // namespace tipflow::camera
