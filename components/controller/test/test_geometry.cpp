#include "tipflow/controller/controller.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace tipflow::controller;

namespace {

StepInput simple_input() {
    StepInput in;
    in.q = Eigen::VectorXd::Zero(6);
    in.J_world = Jacobian::Identity(6, 6);
    in.K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
    in.T_world_cam.translation() = Eigen::Vector3d(0.1, 0.2, -0.3);
    in.T_world_cam.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    in.T_world_hand.translation() = Eigen::Vector3d(0.2, 0.1, 0.3);
    in.T_world_hand.linear() = Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
    in.tip_hand = Eigen::Vector3d(0.01, -0.005, 0.25);
    in.target = {400.0, 200.0, 0.6};
    in.z_f = 0.55;
    return in;
}

Eigen::Vector2d pixel(const Eigen::Matrix3d& K, const Eigen::Vector3d& p) {
    const Eigen::Vector3d h = K * p;
    return {h.x() / h.z(), h.y() / h.z()};
}

}  // namespace

TEST_CASE("eq 10 maps a force at x to the force and the moment x cross f", "[controller]") {
    const Eigen::Vector3d x(0.3, -0.2, 0.5), f(1.0, 2.0, -0.5);
    const Vector6d w = force_jacobian_transpose(x) * f;
    CHECK((w.head<3>() - f).norm() < 1e-15);
    CHECK((w.tail<3>() - x.cross(f)).norm() < 1e-15);
    // Virtual work: a small hand twist (v, omega) moves x by v + omega x x.
    const Eigen::Vector3d v(0.01, -0.02, 0.03), omega(0.02, 0.01, -0.03);
    CHECK(w.dot((Vector6d() << v, omega).finished()) == Approx(f.dot(v + omega.cross(x))));
}

TEST_CASE("target geometry follows Figure 7", "[controller]") {
    const StepInput in = simple_input();
    const TargetGeometry g = target_geometry(in);
    const double l = in.tip_hand.norm();
    CHECK(g.x_d_cam.z() == Approx(in.z_f));
    CHECK(g.x_o_cam.z() == Approx(in.z_f));
    CHECK((pixel(in.K, g.x_d_cam) - Eigen::Vector2d(in.target.u, in.target.v)).norm() < 1e-9);
    CHECK((g.x_d_cam - g.x_o_cam).norm() == Approx(l));
    const Eigen::Vector2d d = pixel(in.K, g.x_d_cam) - pixel(in.K, g.x_o_cam);
    CHECK(std::atan2(d.y(), d.x()) == Approx(in.target.theta));
    CHECK((in.T_world_hand * g.x_d_hand - g.x_d_world).norm() < 1e-12);
    CHECK((in.T_world_cam * g.x_o_cam - g.x_o_world).norm() < 1e-12);

    StepInput anisotropic = in;
    anisotropic.K(1, 1) = 700.0;
    anisotropic.tool_length = 0.1;
    const TargetGeometry a = target_geometry(anisotropic);
    const Eigen::Vector2d da = pixel(anisotropic.K, a.x_d_cam) - pixel(anisotropic.K, a.x_o_cam);
    CHECK(std::atan2(da.y(), da.x()) == Approx(in.target.theta));
    CHECK((a.x_d_cam - a.x_o_cam).norm() == Approx(0.1));
}

TEST_CASE("image errors measure position in px and orientation in degrees", "[controller]") {
    Eigen::Matrix3d K;
    K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, 0.5);
    // Tool along +x_H: tip to the right of the palm, theta 0.
    const Eigen::Vector3d tip(0.2, 0.0, 0.0);
    ImageErrors e = errors(K, T, tip, Eigen::Vector3d::Zero(), {520.0 + 3.0, 240.0 - 4.0, 0.0});
    CHECK(e.position_px == Approx(5.0));
    CHECK(e.orientation_deg == Approx(0.0).margin(1e-9));
    e = errors(K, T, tip, Eigen::Vector3d::Zero(), {520.0, 240.0, std::numbers::pi / 2});
    CHECK(e.orientation_deg == Approx(90.0));
    e = errors(K, T, tip, Eigen::Vector3d::Zero(), {520.0, 240.0, -3.0});  // wraps through +-pi
    CHECK(e.orientation_deg == Approx(3.0 * 180.0 / std::numbers::pi));
    e = errors(K, T, Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d::Zero(), {320.0, 240.0, 0.0});
    CHECK(std::isnan(e.orientation_deg));
    CHECK_THROWS_AS(errors(K, T, Eigen::Vector3d(0, 0, -0.6), Eigen::Vector3d::Zero(), {}), ControllerError);
}
