#include "urdf_to_kdl.hpp"

#include "tipflow/hal/error.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <sstream>

namespace tipflow::hal::detail {
namespace {

// Collects urdfdom's error messages so the exception can quote them.
class CapturingOutput : public console_bridge::OutputHandler {
public:
    void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_ += (messages_.empty() ? "" : "; ") + text;
    }
    const std::string& messages() const { return messages_; }

private:
    std::string messages_;
};

KDL::Vector to_kdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }

KDL::Frame to_kdl(const urdf::Pose& p) {
    return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                      to_kdl(p.position));
}

KDL::Joint to_kdl_joint(const urdf::Joint& j, const std::string& source) {
    const KDL::Frame parent_to_joint = to_kdl(j.parent_to_joint_origin_transform);
    // KDL wants the axis in the parent frame, through the joint origin.
    const KDL::Vector axis = parent_to_joint.M * to_kdl(j.axis);
    switch (j.type) {
        case urdf::Joint::FIXED: return KDL::Joint(j.name, KDL::Joint::Fixed);
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
            return KDL::Joint(j.name, parent_to_joint.p, axis, KDL::Joint::RotAxis);
        case urdf::Joint::PRISMATIC:
            return KDL::Joint(j.name, parent_to_joint.p, axis, KDL::Joint::TransAxis);
        default:
            throw HalError(source + ": joint '" + j.name +
                           "' has a type this model does not support (only fixed, revolute, continuous, prismatic)");
    }
}

// URDF gives the inertia about the COM in the <inertial> frame; KDL wants it about
// the COM but in the link frame, with the COM position in the link frame.
KDL::RigidBodyInertia to_kdl_inertia(const urdf::Link& link) {
    if (!link.inertial) return KDL::RigidBodyInertia::Zero();
    const urdf::Inertial& in = *link.inertial;
    const KDL::Frame origin = to_kdl(in.origin);
    const KDL::RotationalInertia I_com(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz);
    const KDL::RigidBodyInertia rotated = origin.M * KDL::RigidBodyInertia(0.0, KDL::Vector::Zero(), I_com);
    return KDL::RigidBodyInertia(in.mass, origin.p, rotated.getRotationalInertia());
}

void add_children(KDL::Tree& tree, const urdf::LinkConstSharedPtr& parent, const std::string& source) {
    for (const auto& child : parent->child_links) {
        const urdf::Joint& j = *child->parent_joint;
        KDL::Segment segment(child->name, to_kdl_joint(j, source), to_kdl(j.parent_to_joint_origin_transform),
                             to_kdl_inertia(*child));
        if (!tree.addSegment(segment, parent->name))
            throw HalError(source + ": could not attach link '" + child->name + "' to '" + parent->name + "'");
        add_children(tree, child, source);
    }
}

}  // namespace

urdf::ModelInterfaceSharedPtr parse_urdf_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw HalError(path + ": cannot open URDF file");
    std::stringstream text;
    text << in.rdbuf();
    CapturingOutput capture;
    console_bridge::useOutputHandler(&capture);
    urdf::ModelInterfaceSharedPtr model;
    try {
        model = urdf::parseURDF(text.str());
    } catch (const std::exception& e) {
        console_bridge::restorePreviousOutputHandler();
        throw HalError(path + ": invalid URDF: " + e.what());
    }
    console_bridge::restorePreviousOutputHandler();
    if (!model)
        throw HalError(path + ": invalid URDF: " + (capture.messages().empty() ? "parse failed" : capture.messages()));
    return model;
}

KDL::Tree urdf_to_kdl_tree(const urdf::ModelInterface& model, const std::string& source) {
    const urdf::LinkConstSharedPtr root = model.getRoot();
    if (!root) throw HalError(source + ": URDF has no root link");
    KDL::Tree tree(root->name);
    add_children(tree, root, source);
    return tree;
}

}  // namespace tipflow::hal::detail
