#pragma once

#include "tipflow/hal/robot_config.hpp"

#include <map>
#include <string>
#include <vector>

namespace tipflow::hal::detail {

// The robot's YAML file, checked key by key (see robots/domo.yaml for the layout).
struct RobotYaml {
    std::string base_link;
    std::string hand_link;
    std::string camera_link;
    CameraIntrinsics camera;
    Eigen::Vector3d gravity{0.0, 0.0, -9.81};
    double watchdog_timeout = 0.050;
    double home_tool_length = 0.2;
    std::map<std::string, double> home;
    std::map<std::string, SeaJointParams> sea;
    std::vector<BodyVolume> body;
};

// Throws HalError naming the file and the key that is missing or wrong.
RobotYaml load_robot_yaml(const std::string& path);

}  // namespace tipflow::hal::detail
