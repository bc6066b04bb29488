#pragma once

#include <kdl/tree.hpp>
#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include <string>

namespace tipflow::hal::detail {

// Parses a URDF file with urdfdom; throws HalError naming the file and quoting
// urdfdom's own complaint.
urdf::ModelInterfaceSharedPtr parse_urdf_file(const std::string& path);

// kdl_parser is not packaged in Debian, so the (small) conversion lives here:
// every URDF joint becomes a KDL segment named after its child link.
KDL::Tree urdf_to_kdl_tree(const urdf::ModelInterface& model, const std::string& source);

}  // namespace tipflow::hal::detail
