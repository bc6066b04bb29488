#pragma once

#include "tipflow/estimator/types.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace tipflow::estimator {

// The robot's body volumes that move with the hand, for the prior of eq 2 ("inside
// the robot's body": approximately zero probability).
struct RobotBody {
    std::vector<BodyVolume> hand;       // volumes given in {H}
    std::vector<std::string> skipped;   // names of volumes in other frames (e.g. world):
                                        // they move relative to {H}, the prior is fixed in {H}
};

// Reads the `body:` list of a robot YAML file (layout of hal/robots/domo.yaml:
// {name, frame: hand|world, shape: sphere|capsule|box, center, half_extents, a, b,
// radius}). A file without `body:` gives no volumes. Throws EstimatorError naming
// the file and the key that is wrong.
RobotBody read_robot_body(const std::filesystem::path& yaml_file);

}  // namespace tipflow::estimator
