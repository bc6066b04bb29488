#include "robot_yaml.hpp"

#include "tipflow/hal/error.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>

namespace tipflow::hal::detail {
namespace {

class Reader {
public:
    explicit Reader(std::string path) : path_(std::move(path)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw HalError(path_ + ": key '" + key + "' " + what);
    }

    YAML::Node child(const YAML::Node& node, const std::string& name, const std::string& key) const {
        if (!node.IsMap()) fail(key, "must be a map");
        const YAML::Node c = node[name];
        if (!c) fail(key + (key.empty() ? "" : ".") + name, "is missing");
        return c;
    }

    double number(const YAML::Node& node, const std::string& key) const {
        double v = 0.0;
        try {
            v = node.as<double>();
        } catch (const YAML::Exception&) {
            fail(key, "is not a number");
        }
        if (!std::isfinite(v)) fail(key, "is not finite");
        return v;
    }

    double positive(const YAML::Node& node, const std::string& key) const {
        const double v = number(node, key);
        if (v <= 0.0) fail(key, "must be > 0");
        return v;
    }

    double non_negative(const YAML::Node& node, const std::string& key) const {
        const double v = number(node, key);
        if (v < 0.0) fail(key, "must be >= 0");
        return v;
    }

    std::string text(const YAML::Node& node, const std::string& key) const {
        if (!node.IsScalar()) fail(key, "must be a string");
        return node.as<std::string>();
    }

    std::vector<double> numbers(const YAML::Node& node, const std::string& key, std::size_t count) const {
        if (!node.IsSequence() || node.size() != count)
            fail(key, "must be a list of " + std::to_string(count) + " numbers");
        std::vector<double> out;
        for (std::size_t i = 0; i < count; ++i) out.push_back(number(node[i], key + "[" + std::to_string(i) + "]"));
        return out;
    }

    Eigen::Vector3d vec3(const YAML::Node& node, const std::string& key) const {
        const auto v = numbers(node, key, 3);
        return {v[0], v[1], v[2]};
    }

private:
    std::string path_;
};

CameraIntrinsics read_camera(const Reader& r, const YAML::Node& cam) {
    CameraIntrinsics c;
    c.width = static_cast<int>(r.positive(r.child(cam, "width", "camera"), "camera.width"));
    c.height = static_cast<int>(r.positive(r.child(cam, "height", "camera"), "camera.height"));
    const auto k = r.numbers(r.child(cam, "K", "camera"), "camera.K", 9);
    for (int i = 0; i < 9; ++i) c.K(i / 3, i % 3) = k[i];
    if (c.K(0, 0) <= 0.0 || c.K(1, 1) <= 0.0 || c.K(2, 2) != 1.0 || c.K(1, 0) != 0.0 || c.K(2, 0) != 0.0 ||
        c.K(2, 1) != 0.0)
        r.fail("camera.K", "must be [fx, s, cx, 0, fy, cy, 0, 0, 1] with fx, fy > 0");
    return c;
}

PidGains read_pid(const Reader& r, const YAML::Node& node, const std::string& key) {
    const auto g = r.numbers(node, key, 3);
    for (int i = 0; i < 3; ++i)
        if (g[i] < 0.0) r.fail(key, "gains must be >= 0");
    return {g[0], g[1], g[2]};
}

SeaJointParams read_sea(const Reader& r, const YAML::Node& j, const std::string& key) {
    SeaJointParams p;
    p.gear_ratio = r.positive(r.child(j, "gear_ratio", key), key + ".gear_ratio");
    p.rotor_inertia = r.positive(r.child(j, "rotor_inertia", key), key + ".rotor_inertia");
    p.stiffness = r.positive(r.child(j, "stiffness", key), key + ".stiffness");
    p.motor_damping = r.non_negative(r.child(j, "motor_damping", key), key + ".motor_damping");
    p.link_damping = r.non_negative(r.child(j, "link_damping", key), key + ".link_damping");
    p.motor_torque_limit = r.positive(r.child(j, "motor_torque_limit", key), key + ".motor_torque_limit");
    p.force = read_pid(r, r.child(j, "force_pid", key), key + ".force_pid");
    p.position = read_pid(r, r.child(j, "position_pid", key), key + ".position_pid");
    return p;
}

BodyVolume read_volume(const Reader& r, const YAML::Node& v, const std::string& key) {
    BodyVolume b;
    b.name = r.text(r.child(v, "name", key), key + ".name");
    const std::string frame = r.text(r.child(v, "frame", key), key + ".frame");
    if (frame == "hand") b.frame = BodyVolume::Frame::hand;
    else if (frame == "world") b.frame = BodyVolume::Frame::world;
    else r.fail(key + ".frame", "must be 'hand' or 'world', not '" + frame + "'");
    const std::string shape = r.text(r.child(v, "shape", key), key + ".shape");
    if (shape == "sphere") {
        b.shape = BodyVolume::Shape::sphere;
        b.center = r.vec3(r.child(v, "center", key), key + ".center");
        b.radius = r.positive(r.child(v, "radius", key), key + ".radius");
    } else if (shape == "capsule") {
        b.shape = BodyVolume::Shape::capsule;
        b.a = r.vec3(r.child(v, "a", key), key + ".a");
        b.b = r.vec3(r.child(v, "b", key), key + ".b");
        b.radius = r.positive(r.child(v, "radius", key), key + ".radius");
        b.center = 0.5 * (b.a + b.b);
    } else if (shape == "box") {
        b.shape = BodyVolume::Shape::box;
        b.center = r.vec3(r.child(v, "center", key), key + ".center");
        b.half_extents = r.vec3(r.child(v, "half_extents", key), key + ".half_extents");
        if ((b.half_extents.array() <= 0.0).any()) r.fail(key + ".half_extents", "must be > 0");
    } else {
        r.fail(key + ".shape", "must be sphere, capsule or box, not '" + shape + "'");
    }
    return b;
}

}  // namespace

RobotYaml load_robot_yaml(const std::string& path) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::BadFile&) {
        throw HalError(path + ": cannot open robot YAML file");
    } catch (const YAML::Exception& e) {
        throw HalError(path + ": invalid YAML: " + e.what());
    }
    const Reader r(path);
    if (!root.IsMap()) r.fail("<root>", "must be a map");
    RobotYaml y;
    const YAML::Node chain = r.child(root, "chain", "");
    y.base_link = r.text(r.child(chain, "base", "chain"), "chain.base");
    y.hand_link = r.text(r.child(chain, "hand", "chain"), "chain.hand");
    const YAML::Node cam = r.child(root, "camera", "");
    y.camera_link = r.text(r.child(cam, "frame", "camera"), "camera.frame");
    y.camera = read_camera(r, cam);
    y.gravity = r.vec3(r.child(root, "gravity", ""), "gravity");
    y.watchdog_timeout = r.positive(r.child(root, "watchdog_timeout", ""), "watchdog_timeout");
    const YAML::Node home = r.child(root, "home", "");
    y.home_tool_length = r.positive(r.child(home, "tool_length", "home"), "home.tool_length");
    const YAML::Node home_joints = r.child(home, "joints", "home");
    if (!home_joints.IsMap()) r.fail("home.joints", "must be a map joint -> angle");
    for (const auto& kv : home_joints) {
        const std::string name = kv.first.as<std::string>();
        y.home[name] = r.number(kv.second, "home.joints." + name);
    }
    const YAML::Node sea = r.child(root, "sea", "");
    if (!sea.IsMap()) r.fail("sea", "must be a map joint -> actuator figures");
    for (const auto& kv : sea) {
        const std::string name = kv.first.as<std::string>();
        y.sea[name] = read_sea(r, kv.second, "sea." + name);
    }
    const YAML::Node body = r.child(root, "body", "");
    if (!body.IsSequence()) r.fail("body", "must be a list of volumes");
    for (std::size_t i = 0; i < body.size(); ++i) y.body.push_back(read_volume(r, body[i], "body[" + std::to_string(i) + "]"));
    return y;
}

}  // namespace tipflow::hal::detail
