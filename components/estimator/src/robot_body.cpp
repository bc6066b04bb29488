#include "tipflow/estimator/robot_body.hpp"

#include <yaml-cpp/yaml.h>

namespace tipflow::estimator {
namespace {

// Key-by-key reading with messages "<file>: key 'body[i].radius': ..."; hand
// written because the robot file has no schema library behind it.
struct Reader {
    std::string file;

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw EstimatorError(file + ": key '" + key + "': " + what);
    }
    YAML::Node need(const YAML::Node& map, const std::string& name, const std::string& key) const {
        const YAML::Node n = map[name];
        if (!n) fail(key + "." + name, "is missing");
        return n;
    }
    double number(const YAML::Node& n, const std::string& key) const {
        try {
            return n.as<double>();
        } catch (const YAML::Exception&) {
            fail(key, "must be a number");
        }
    }
    Eigen::Vector3d vec3(const YAML::Node& map, const std::string& name, const std::string& key) const {
        const YAML::Node n = need(map, name, key);
        if (!n.IsSequence() || n.size() != 3) fail(key + "." + name, "must be a list of 3 numbers");
        return {number(n[0], key + "." + name), number(n[1], key + "." + name), number(n[2], key + "." + name)};
    }
    double positive(const YAML::Node& map, const std::string& name, const std::string& key) const {
        const double v = number(need(map, name, key), key + "." + name);
        if (!(v > 0.0)) fail(key + "." + name, "must be positive");
        return v;
    }
    BodyVolume volume(const YAML::Node& n, const std::string& key) const {
        const std::string shape = need(n, "shape", key).as<std::string>();
        if (shape == "sphere") return BodyVolume::sphere(vec3(n, "center", key), positive(n, "radius", key));
        if (shape == "capsule")
            return BodyVolume::capsule(vec3(n, "a", key), vec3(n, "b", key), positive(n, "radius", key));
        if (shape == "box") {
            const Eigen::Vector3d h = vec3(n, "half_extents", key);
            if (!(h.minCoeff() > 0.0)) fail(key + ".half_extents", "must be positive");
            return BodyVolume::box(vec3(n, "center", key), h);
        }
        fail(key + ".shape", "is '" + shape + "', not sphere, capsule or box");
    }
};

}  // namespace

RobotBody read_robot_body(const std::filesystem::path& yaml_file) {
    const Reader r{yaml_file.string()};
    YAML::Node root;
    try {
        root = YAML::LoadFile(yaml_file.string());
    } catch (const YAML::BadFile&) {
        throw EstimatorError(r.file + ": cannot read the robot file");
    } catch (const YAML::Exception& e) {
        throw EstimatorError(r.file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    RobotBody body;
    const YAML::Node list = root["body"];
    if (!list) return body;
    if (!list.IsSequence()) r.fail("body", "must be a list of volumes");
    for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string key = "body[" + std::to_string(i) + "]";
        if (!list[i].IsMap()) r.fail(key, "must be a mapping");
        const std::string frame = list[i]["frame"] ? list[i]["frame"].as<std::string>() : "hand";
        const std::string name = list[i]["name"] ? list[i]["name"].as<std::string>() : key;
        if (frame != "hand" && frame != "world") r.fail(key + ".frame", "is '" + frame + "', not hand or world");
        const BodyVolume v = r.volume(list[i], key);
        if (frame == "hand") body.hand.push_back(v);
        else body.skipped.push_back(name);
    }
    return body;
}

}  // namespace tipflow::estimator
