#include "arm_model.hpp"

#include <numbers>

namespace tipflow::controller::testing {

namespace {

struct Joint {
    Eigen::Vector3d axis;   // local axis of rotation
    Eigen::Vector3d after;  // translation following the joint
};

const Joint kJoints[6] = {
    {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()},
    {Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()},
    {Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()},  // upper arm follows (set in fk)
    {Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()},  // forearm follows
    {Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero()},
    {Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()},  // palm offset follows
};

// Walks the chain; frames[i] is the pose just before joint i rotates.
Eigen::Isometry3d chain(const ArmModel& arm, const Eigen::VectorXd& q, Eigen::Isometry3d* frames) {
    const double link[6] = {0.0, 0.0, arm.upper_arm, arm.forearm, 0.0, arm.wrist_to_palm};
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 6; ++i) {
        if (frames != nullptr) frames[i] = T;
        T.rotate(Eigen::AngleAxisd(q[i], kJoints[i].axis));
        T.translate(Eigen::Vector3d(link[i], 0.0, 0.0));
    }
    return T;
}

}  // namespace

Eigen::Isometry3d ArmModel::fk(const Eigen::VectorXd& q) const { return chain(*this, q, nullptr); }

Jacobian ArmModel::jacobian_world(const Eigen::VectorXd& q) const {
    Eigen::Isometry3d frames[6];
    const Eigen::Vector3d p = chain(*this, q, frames).translation();
    Jacobian J(6, 6);
    for (int i = 0; i < 6; ++i) {
        const Eigen::Vector3d a = frames[i].linear() * kJoints[i].axis;
        J.col(i) << a.cross(p - frames[i].translation()), a;
    }
    return J;
}

Scenario make_scenario(const ArmModel& arm, std::mt19937& rng) {
    std::uniform_real_distribution<double> spread(-0.3, 0.3), offset(-0.08, 0.08), turn(-std::numbers::pi, std::numbers::pi);
    std::uniform_real_distribution<double> depth(0.4, 0.7), length(0.12, 0.35);
    Scenario s;
    s.q_goal.resize(6);
    s.q_goal << 0.2, 0.5, 0.3, -1.2, 0.4, 0.3;
    for (int i = 0; i < 6; ++i) s.q_goal[i] += spread(rng);
    s.tip_hand = Eigen::Vector3d(0.01, -0.005, length(rng));
    s.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
    s.z_f = depth(rng);

    const Eigen::Isometry3d T_wh = arm.fk(s.q_goal);
    const Eigen::Vector3d tip = T_wh * s.tip_hand;
    const Eigen::Vector3d tool = (tip - T_wh.translation()).normalized();
    // Optical axis across the tool, so tip and palm share the depth z_f.
    Eigen::Vector3d z_c = tool.cross(Eigen::Vector3d(offset(rng), 1.0, offset(rng))).normalized();
    Eigen::Vector3d x_c = z_c.unitOrthogonal();
    x_c = Eigen::AngleAxisd(turn(rng), z_c) * x_c;
    Eigen::Matrix3d R;
    R << x_c, z_c.cross(x_c), z_c;
    s.T_world_cam = Eigen::Isometry3d::Identity();
    s.T_world_cam.linear() = R;
    s.T_world_cam.translation() = tip - s.z_f * z_c + offset(rng) * R.col(0) + offset(rng) * R.col(1);

    const Eigen::Isometry3d T_ch = s.T_world_cam.inverse() * T_wh;
    const ImageErrors at_goal = errors(s.K, T_ch, s.tip_hand, Eigen::Vector3d::Zero(), ImageTarget{});
    const Eigen::Vector2d d = at_goal.tip_px - at_goal.palm_px;
    s.target = {at_goal.tip_px.x(), at_goal.tip_px.y(), std::atan2(d.y(), d.x())};
    return s;
}

StepInput input_at(const ArmModel& arm, const Scenario& s, const Eigen::VectorXd& q) {
    StepInput in;
    in.q = q;
    in.T_world_hand = arm.fk(q);
    in.J_world = arm.jacobian_world(q);
    in.T_world_cam = s.T_world_cam;
    in.K = s.K;
    in.tip_hand = s.tip_hand;
    in.target = s.target;
    in.z_f = s.z_f;
    return in;
}

}  // namespace tipflow::controller::testing
