#pragma once

#include "tipflow/hal/robot_model.hpp"

#include <string>

namespace tipflow::hal::test {

inline std::string robots_dir() { return TIPFLOW_HAL_ROBOTS_DIR; }
inline std::string domo_urdf() { return robots_dir() + "/domo.urdf"; }
inline std::string domo_yaml() { return robots_dir() + "/domo.yaml"; }

// Loaded once per test executable: the solvers are cheap to copy, parsing is not.
inline const RobotModel& domo() {
    static const RobotModel model = RobotModel::load(domo_urdf(), domo_yaml());
    return model;
}

}  // namespace tipflow::hal::test
