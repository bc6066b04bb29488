#include "tipflow/hal/robot_model.hpp"

#include "robot_yaml.hpp"
#include "tipflow/hal/error.hpp"
#include "urdf_to_kdl.hpp"

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include <algorithm>
#include <map>

namespace tipflow::hal {

struct RobotModel::Impl {
    KDL::Chain chain;  // base -> hand; the solvers below hold references to it
    Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
    detail::RobotYaml yaml;
    std::vector<std::string> names;
    std::vector<JointLimits> limits;
    std::vector<SeaJointParams> sea;
    Eigen::VectorXd home;
    KDL::ChainFkSolverPos_recursive fk;
    KDL::ChainJntToJacSolver jac;
    KDL::ChainDynParam dyn;

    Impl(const KDL::Chain& c, const Eigen::Vector3d& g)
        : chain(c), fk(chain), jac(chain), dyn(chain, KDL::Vector(g.x(), g.y(), g.z())) {}

    Impl(const Impl& o) : Impl(o.chain, o.yaml.gravity) {
        T_world_cam = o.T_world_cam;
        yaml = o.yaml;
        names = o.names;
        limits = o.limits;
        sea = o.sea;
        home = o.home;
    }

    KDL::JntArray to_kdl(const Eigen::VectorXd& q) const {
        if (q.size() != static_cast<Eigen::Index>(names.size()))
            throw HalError("RobotModel: joint vector has " + std::to_string(q.size()) + " entries, the model has " +
                           std::to_string(names.size()) + " joints");
        if (!q.allFinite()) throw HalError("RobotModel: joint vector contains NaN or inf");
        KDL::JntArray a(q.size());
        a.data = q;
        return a;
    }
};

namespace {

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
        T.translation()(r) = f.p(r);
    }
    return T;
}

KDL::Chain extract_chain(const KDL::Tree& tree, const std::string& base, const std::string& tip,
                         const std::string& urdf_path) {
    KDL::Chain chain;
    if (!tree.getChain(base, tip, chain))
        throw HalError(urdf_path + ": no kinematic chain from link '" + base + "' to link '" + tip + "'");
    return chain;
}

JointLimits read_limits(const urdf::ModelInterface& urdf, const std::string& joint, const std::string& urdf_path) {
    const auto j = urdf.getJoint(joint);
    if (!j || !j->limits) throw HalError(urdf_path + ": joint '" + joint + "' has no <limit> tag");
    JointLimits l{j->limits->lower, j->limits->upper, j->limits->velocity, j->limits->effort};
    if (!(l.lower < l.upper)) throw HalError(urdf_path + ": joint '" + joint + "' has lower limit >= upper limit");
    if (!(l.velocity > 0.0)) throw HalError(urdf_path + ": joint '" + joint + "' needs a velocity limit > 0");
    if (!(l.effort > 0.0)) throw HalError(urdf_path + ": joint '" + joint + "' needs an effort limit > 0");
    return l;
}

void check_yaml_joint_names(const std::map<std::string, double>& home, const std::map<std::string, SeaJointParams>& sea,
                            const std::vector<std::string>& names, const std::string& yaml_path) {
    auto known = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    for (const auto& kv : home)
        if (!known(kv.first)) throw HalError(yaml_path + ": key 'home.joints." + kv.first + "' names no arm joint");
    for (const auto& kv : sea)
        if (!known(kv.first)) throw HalError(yaml_path + ": key 'sea." + kv.first + "' names no arm joint");
    for (const auto& n : names) {
        if (!home.count(n)) throw HalError(yaml_path + ": key 'home.joints." + n + "' is missing");
        if (!sea.count(n)) throw HalError(yaml_path + ": key 'sea." + n + "' is missing");
    }
}

}  // namespace

RobotModel RobotModel::load(const std::string& urdf_path, const std::string& yaml_path) {
    const auto urdf = detail::parse_urdf_file(urdf_path);
    detail::RobotYaml yaml = detail::load_robot_yaml(yaml_path);
    const KDL::Tree tree = detail::urdf_to_kdl_tree(*urdf, urdf_path);
    const KDL::Chain arm = extract_chain(tree, yaml.base_link, yaml.hand_link, urdf_path);
    const KDL::Chain cam = extract_chain(tree, yaml.base_link, yaml.camera_link, urdf_path);
    if (cam.getNrOfJoints() != 0)
        throw HalError(urdf_path + ": the chain to camera frame '" + yaml.camera_link +
                       "' must have only fixed joints (the head is fixed during tasks)");

    auto impl = std::make_unique<Impl>(arm, yaml.gravity);
    KDL::Frame f_cam;
    KDL::ChainFkSolverPos_recursive(cam).JntToCart(KDL::JntArray(0), f_cam);
    impl->T_world_cam = to_eigen(f_cam);
    for (const auto& seg : arm.segments) {
        if (seg.getJoint().getType() == KDL::Joint::Fixed) continue;
        impl->names.push_back(seg.getJoint().getName());
        impl->limits.push_back(read_limits(*urdf, seg.getJoint().getName(), urdf_path));
    }
    if (impl->names.size() != 6)
        throw HalError(urdf_path + ": the chain '" + yaml.base_link + "' -> '" + yaml.hand_link + "' has " +
                       std::to_string(impl->names.size()) + " joints, expected 6 (4 arm + 2 wrist)");
    check_yaml_joint_names(yaml.home, yaml.sea, impl->names, yaml_path);
    impl->home.resize(6);
    for (std::size_t i = 0; i < impl->names.size(); ++i) {
        const double h = yaml.home.at(impl->names[i]);
        const JointLimits& l = impl->limits[i];
        if (h < l.lower || h > l.upper)
            throw HalError(yaml_path + ": key 'home.joints." + impl->names[i] + "' is outside the URDF joint limits");
        impl->home[i] = h;
        impl->sea.push_back(yaml.sea.at(impl->names[i]));
    }
    impl->yaml = std::move(yaml);
    return RobotModel(std::move(impl));
}

RobotModel::RobotModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotModel::RobotModel(const RobotModel& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
RobotModel& RobotModel::operator=(const RobotModel& other) {
    if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
    return *this;
}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

int RobotModel::dof() const { return static_cast<int>(impl_->names.size()); }
const std::vector<std::string>& RobotModel::joint_names() const { return impl_->names; }
const std::vector<JointLimits>& RobotModel::joint_limits() const { return impl_->limits; }

int RobotModel::joint_index(const std::string& name) const {
    for (std::size_t i = 0; i < impl_->names.size(); ++i)
        if (impl_->names[i] == name) return static_cast<int>(i);
    throw HalError("RobotModel: no joint named '" + name + "'");
}

std::vector<int> RobotModel::arm_joints() const { return {0, 1, 2, 3}; }
std::vector<int> RobotModel::wrist_joints() const { return {4, 5}; }

Eigen::Isometry3d RobotModel::T_world_hand(const Eigen::VectorXd& q) const {
    KDL::Frame f;
    if (impl_->fk.JntToCart(impl_->to_kdl(q), f) < 0) throw HalError("RobotModel: forward kinematics failed");
    return to_eigen(f);
}

Eigen::Isometry3d RobotModel::T_world_cam() const { return impl_->T_world_cam; }

Eigen::Isometry3d RobotModel::T_cam_hand(const Eigen::VectorXd& q) const {
    return impl_->T_world_cam.inverse() * T_world_hand(q);
}

Jacobian RobotModel::jacobian_world(const Eigen::VectorXd& q) const {
    KDL::Jacobian J(impl_->names.size());
    if (impl_->jac.JntToJac(impl_->to_kdl(q), J) < 0) throw HalError("RobotModel: Jacobian solver failed");
    return J.data;
}

Jacobian RobotModel::jacobian_hand(const Eigen::VectorXd& q) const {
    const Eigen::Matrix3d R_hand_world = T_world_hand(q).linear().transpose();
    Jacobian J = jacobian_world(q);
    J.topRows<3>() = R_hand_world * J.topRows<3>();
    J.bottomRows<3>() = R_hand_world * J.bottomRows<3>();
    return J;
}

const CameraIntrinsics& RobotModel::camera() const { return impl_->yaml.camera; }
const Eigen::Matrix3d& RobotModel::camera_K() const { return impl_->yaml.camera.K; }
int RobotModel::image_width() const { return impl_->yaml.camera.width; }
int RobotModel::image_height() const { return impl_->yaml.camera.height; }

Eigen::VectorXd RobotModel::gravity_torques(const Eigen::VectorXd& q) const {
    KDL::JntArray g(impl_->names.size());
    if (impl_->dyn.JntToGravity(impl_->to_kdl(q), g) < 0) throw HalError("RobotModel: gravity solver failed");
    // KDL's inverse dynamics at zero velocity: the torque the actuators must supply to hold q.
    return g.data;
}

Eigen::MatrixXd RobotModel::mass_matrix(const Eigen::VectorXd& q) const {
    KDL::JntSpaceInertiaMatrix M(impl_->names.size());
    if (impl_->dyn.JntToMass(impl_->to_kdl(q), M) < 0) throw HalError("RobotModel: mass matrix solver failed");
    return M.data;
}

Eigen::VectorXd RobotModel::coriolis_torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
    KDL::JntArray c(impl_->names.size());
    if (impl_->dyn.JntToCoriolis(impl_->to_kdl(q), impl_->to_kdl(qdot), c) < 0)
        throw HalError("RobotModel: Coriolis solver failed");
    return c.data;
}

const Eigen::Vector3d& RobotModel::gravity() const { return impl_->yaml.gravity; }
const std::vector<SeaJointParams>& RobotModel::sea() const { return impl_->sea; }
double RobotModel::watchdog_timeout() const { return impl_->yaml.watchdog_timeout; }
const Eigen::VectorXd& RobotModel::home() const { return impl_->home; }
double RobotModel::home_tool_length() const { return impl_->yaml.home_tool_length; }
const std::vector<BodyVolume>& RobotModel::body_volumes() const { return impl_->yaml.body; }

std::vector<BodyVolume> RobotModel::body_volumes(BodyVolume::Frame frame) const {
    std::vector<BodyVolume> out;
    for (const auto& v : impl_->yaml.body)
        if (v.frame == frame) out.push_back(v);
    return out;
}

const std::string& RobotModel::base_link() const { return impl_->yaml.base_link; }
const std::string& RobotModel::hand_link() const { return impl_->yaml.hand_link; }
const std::string& RobotModel::camera_link() const { return impl_->yaml.camera_link; }

}  // namespace tipflow::hal
