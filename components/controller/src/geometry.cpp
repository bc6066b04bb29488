#include "tipflow/controller/controller.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace tipflow::controller {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& x) {
    Eigen::Matrix3d P;
    P << 0.0, -x.z(), x.y(),
         x.z(), 0.0, -x.x(),
         -x.y(), x.x(), 0.0;
    return P;
}

Eigen::Vector2d project(const Eigen::Matrix3d& K, const Eigen::Vector3d& p_cam, const char* what) {
    if (!(p_cam.z() > 0.0)) {
        throw ControllerError(std::string("errors: the ") + what + " is not in front of the camera");
    }
    const Eigen::Vector3d h = K * p_cam;
    return {h.x() / h.z(), h.y() / h.z()};
}

}  // namespace

// eq 10 as typeset has P = [0 -c b; c 0 a; -b a 0]; a force f at x = (a, b, c)
// gives the torque x × f about the hand origin, whose matrix is the skew
// [0 -c b; c 0 -a; -b a 0] — the (2,3) entry is -a (a sign slip in the paper).
Eigen::Matrix<double, 6, 3> force_jacobian_transpose(const Eigen::Vector3d& x) {
    Eigen::Matrix<double, 6, 3> JT;
    JT.topRows<3>().setIdentity();
    JT.bottomRows<3>() = skew(x);
    return JT;
}

// Figure 7: x_d back-projects (u, v) to depth z_f; x_o lies in the same z = z_f
// plane at distance l from x_d, on the palm's side: the image direction from x_o
// to x_d is theta, so x_o = x_d - l * dir, dir the unit 3D direction imaged at theta.
TargetGeometry target_geometry(const StepInput& in) {
    const double l = in.tool_length >= 0.0 ? in.tool_length : (in.tip_hand - in.palm_hand).norm();
    const Eigen::Matrix3d K_inv = in.K.inverse();
    TargetGeometry g;
    g.x_d_cam = in.z_f * K_inv * Eigen::Vector3d(in.target.u, in.target.v, 1.0);
    Eigen::Vector3d dir = K_inv * Eigen::Vector3d(std::cos(in.target.theta), std::sin(in.target.theta), 0.0);
    dir.normalize();
    g.x_o_cam = g.x_d_cam - l * dir;
    const Eigen::Isometry3d T_hand_cam = in.T_world_hand.inverse() * in.T_world_cam;
    g.x_d_hand = T_hand_cam * g.x_d_cam;
    g.x_o_hand = T_hand_cam * g.x_o_cam;
    g.x_d_world = in.T_world_cam * g.x_d_cam;
    g.x_o_world = in.T_world_cam * g.x_o_cam;
    return g;
}

ImageErrors errors(const Eigen::Matrix3d& K, const Eigen::Isometry3d& T_cam_hand,
                   const Eigen::Vector3d& tip_hand, const Eigen::Vector3d& palm_hand,
                   const ImageTarget& target) {
    ImageErrors e;
    e.tip_px = project(K, T_cam_hand * tip_hand, "tool tip");
    e.palm_px = project(K, T_cam_hand * palm_hand, "palm point");
    e.position_px = (e.tip_px - Eigen::Vector2d(target.u, target.v)).norm();
    const Eigen::Vector2d d = e.tip_px - e.palm_px;
    if (d.norm() < 1e-9) {
        e.orientation_deg = std::numeric_limits<double>::quiet_NaN();
        return e;
    }
    const double diff = std::remainder(std::atan2(d.y(), d.x()) - target.theta, 2.0 * std::numbers::pi);
    e.orientation_deg = std::abs(diff) * 180.0 / std::numbers::pi;
    return e;
}

}  // namespace tipflow::controller
