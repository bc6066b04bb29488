#include "test_support.hpp"
#include "tipflow/hal/error.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace tipflow::hal;

namespace {

Eigen::Isometry3d trans(double x, double y, double z) {
    return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}
Eigen::Isometry3d rot(const Eigen::Vector3d& axis, double a) {
    return Eigen::Isometry3d(Eigen::AngleAxisd(a, axis));
}

// The arm written out by hand from domo.urdf: shoulder at (0,-0.2,0.45), pitch(y)
// roll(x) yaw(z), upper arm 0.28, elbow(y), forearm 0.25, wrist pitch(y) yaw(x),
// palm 0.06 past the wrist, {H} turned +90 deg about y.
Eigen::Isometry3d hand_by_hand(const Eigen::VectorXd& q) {
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    return trans(0, -0.20, 0.45) * rot(Y, q[0]) * rot(X, q[1]) * rot(Z, q[2]) * trans(0, 0, -0.28) * rot(Y, q[3]) *
           trans(0, 0, -0.25) * rot(Y, q[4]) * rot(X, q[5]) * trans(0, 0, -0.06) * rot(Y, M_PI / 2);
}

Eigen::VectorXd random_q(const RobotModel& m, std::mt19937& rng) {
    Eigen::VectorXd q(m.dof());
    for (int i = 0; i < m.dof(); ++i)
        q[i] = std::uniform_real_distribution<double>(m.joint_limits()[i].lower, m.joint_limits()[i].upper)(rng);
    return q;
}

// Rotation vector of R (axis * angle).
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.axis() * aa.angle();
}

std::string write_temp(const std::string& name, const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() / ("tipflow_hal_test_" + name);
    std::ofstream(path) << text;
    return path.string();
}

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("the Domo model has a 4 DOF arm and a 2 DOF wrist with limits", "[robot_model]") {
    const RobotModel& m = test::domo();
    REQUIRE(m.dof() == 6);
    CHECK(m.joint_names() == std::vector<std::string>{"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
                                                      "r_wrist_pitch", "r_wrist_yaw"});
    CHECK(m.arm_joints() == std::vector<int>{0, 1, 2, 3});
    CHECK(m.wrist_joints() == std::vector<int>{4, 5});
    CHECK(m.joint_index("r_elbow") == 3);
    CHECK_THROWS_AS(m.joint_index("r_knee"), HalError);
    for (const auto& l : m.joint_limits()) {
        CHECK(l.lower < l.upper);
        CHECK(l.velocity > 0.0);
        CHECK(l.effort > 0.0);
    }
    CHECK(m.watchdog_timeout() == Approx(0.050));
    CHECK(m.image_width() == 640);
    CHECK(m.image_height() == 480);
    CHECK(m.camera_K()(0, 0) == 525.0);
    CHECK(m.camera_K()(1, 2) == 239.5);
    for (const auto& s : m.sea()) {
        CHECK(s.gear_ratio == 120.0);
        CHECK(s.stiffness >= 100.0);
        CHECK(s.reflected_inertia() == Approx(120.0 * 120.0 * s.rotor_inertia));
    }
}

TEST_CASE("forward kinematics matches a chain of Eigen transforms", "[robot_model]") {
    const RobotModel& m = test::domo();
    std::mt19937 rng(7);
    std::vector<Eigen::VectorXd> qs{Eigen::VectorXd::Zero(6), m.home()};
    for (int k = 0; k < 5; ++k) qs.push_back(random_q(m, rng));
    for (const auto& q : qs) {
        const Eigen::Isometry3d expected = hand_by_hand(q);
        const Eigen::Isometry3d got = m.T_world_hand(q);
        CHECK((got.matrix() - expected.matrix()).cwiseAbs().maxCoeff() < 1e-12);
        CHECK((m.T_cam_hand(q).matrix() - (m.T_world_cam().inverse() * expected).matrix()).cwiseAbs().maxCoeff() <
              1e-12);
    }
}

TEST_CASE("at zero angles the arm hangs down with the tool axis forward", "[robot_model]") {
    const Eigen::Isometry3d T = test::domo().T_world_hand(Eigen::VectorXd::Zero(6));
    CHECK((T.translation() - Eigen::Vector3d(0, -0.20, 0.45 - 0.28 - 0.25 - 0.06)).norm() < 1e-12);
    CHECK((T.linear().col(0) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);  // x_H: along the forearm, away from it
    CHECK((T.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);   // z_H: tool axis
}

TEST_CASE("the camera frame follows the OpenCV convention", "[robot_model]") {
    const RobotModel& m = test::domo();
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
    const Eigen::Isometry3d cam_link = trans(0, 0, 0.62) * trans(0.08, -0.03, 0.04) * rot(Z, -0.2) * rot(Y, 0.6);
    const Eigen::Matrix3d R = m.T_world_cam().linear();
    CHECK((m.T_world_cam().translation() - cam_link.translation()).norm() < 1e-12);
    CHECK((R.col(2) - cam_link.linear() * X).norm() < 1e-9);   // z forward = the link's x
    CHECK((R.col(0) + cam_link.linear() * Y).norm() < 1e-9);   // x right = - the link's y (left)
    CHECK((R.col(1) + cam_link.linear() * Z).norm() < 1e-9);   // y down = - the link's z (up)
}

TEST_CASE("at home the tool tip is near the image centre about 0.5 m away", "[robot_model]") {
    const RobotModel& m = test::domo();
    const Eigen::Isometry3d T = m.T_cam_hand(m.home());
    const Eigen::Vector3d tip = T * Eigen::Vector3d(0, 0, m.home_tool_length());
    const Eigen::Matrix3d& K = m.camera_K();
    const double u = K(0, 0) * tip.x() / tip.z() + K(0, 2), v = K(1, 1) * tip.y() / tip.z() + K(1, 2);
    CHECK(std::abs(u - 319.5) < 10.0);
    CHECK(std::abs(v - 239.5) < 10.0);
    CHECK(tip.z() == Approx(0.5).margin(0.03));
    CHECK(T.translation().z() == Approx(0.5).margin(0.05));
    // The tool points up in the image (-y of the camera), as when held upright.
    CHECK(T.linear().col(2).y() < -0.9);
}

TEST_CASE("Jacobians match finite differences of forward kinematics", "[robot_model]") {
    const RobotModel& m = test::domo();
    std::mt19937 rng(11);
    const double h = 1e-6;
    for (int k = 0; k < 4; ++k) {
        const Eigen::VectorXd q = k == 0 ? m.home() : random_q(m, rng);
        const Jacobian Jw = m.jacobian_world(q), Jh = m.jacobian_hand(q);
        const Eigen::Matrix3d R = m.T_world_hand(q).linear();
        for (int i = 0; i < m.dof(); ++i) {
            Eigen::VectorXd qp = q, qm = q;
            qp[i] += h;
            qm[i] -= h;
            const Eigen::Isometry3d Tp = m.T_world_hand(qp), Tm = m.T_world_hand(qm);
            const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
            const Eigen::Vector3d w = log_so3(Tp.linear() * Tm.linear().transpose()) / (2 * h);
            CHECK((Jw.col(i).head<3>() - v).norm() < 1e-6);
            CHECK((Jw.col(i).tail<3>() - w).norm() < 1e-6);
            CHECK((Jh.col(i).head<3>() - R.transpose() * v).norm() < 1e-6);
            CHECK((Jh.col(i).tail<3>() - R.transpose() * w).norm() < 1e-6);
        }
    }
}

TEST_CASE("the mass matrix is symmetric positive definite and gravity is a potential gradient", "[robot_model]") {
    const RobotModel& m = test::domo();
    std::mt19937 rng(3);
    const Eigen::VectorXd q = random_q(m, rng);
    const Eigen::MatrixXd M = m.mass_matrix(q);
    CHECK((M - M.transpose()).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff() > 0.0);
    // Gravity on the last joint alone: the hand (0.5 kg, COM at z_H = 0.01) plus nothing else outboard.
    const Eigen::Vector3d g = m.gravity();
    auto potential_hand = [&](const Eigen::VectorXd& qq) {
        return -0.5 * g.dot(m.T_world_hand(qq) * Eigen::Vector3d(0, 0, 0.01));
    };
    Eigen::VectorXd qp = q, qm = q;
    qp[5] += 1e-6;
    qm[5] -= 1e-6;
    CHECK(m.gravity_torques(q)[5] == Approx((potential_hand(qp) - potential_hand(qm)) / 2e-6).margin(1e-6));
}

TEST_CASE("body volumes are given in the hand and world frames", "[robot_model]") {
    const RobotModel& m = test::domo();
    const auto hand = m.body_volumes(BodyVolume::Frame::hand);
    const auto world = m.body_volumes(BodyVolume::Frame::world);
    REQUIRE(hand.size() == 2);
    REQUIRE(world.size() == 2);
    CHECK(hand[0].name == "fist");
    CHECK(hand[1].name == "forearm");
    CHECK(hand[1].shape == BodyVolume::Shape::capsule);
    CHECK(hand[1].b.x() < hand[1].a.x());  // the forearm runs along -x_H
    CHECK(world[1].name == "head");
}

TEST_CASE("bad robot files give errors naming the file and the problem", "[robot_model]") {
    const std::string urdf = read_text(test::domo_urdf()), yaml = read_text(test::domo_yaml());
    auto error_of = [](const std::string& u, const std::string& y) {
        try {
            RobotModel::load(u, y);
        } catch (const HalError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    using Catch::Matchers::Contains;
    CHECK_THAT(error_of("/nonexistent/domo.urdf", test::domo_yaml()), Contains("/nonexistent/domo.urdf") && Contains("cannot open"));
    CHECK_THAT(error_of(test::domo_urdf(), "/nonexistent/domo.yaml"), Contains("/nonexistent/domo.yaml"));
    const std::string broken_xml = write_temp("broken.urdf", "<robot name='x'><link name='a'></robot>");
    CHECK_THAT(error_of(broken_xml, test::domo_yaml()), Contains(broken_xml) && Contains("invalid URDF"));
    const std::string no_limit =
        write_temp("nolimit.urdf", replaced(urdf, "<limit lower=\"-2.4\" upper=\"0.05\" velocity=\"2.5\" effort=\"20\"/>", ""));
    CHECK_THAT(error_of(no_limit, test::domo_yaml()), Contains(no_limit));
    const std::string missing_key = write_temp("nokey.yaml", replaced(yaml, "watchdog_timeout: 0.050", ""));
    CHECK_THAT(error_of(test::domo_urdf(), missing_key), Contains(missing_key) && Contains("watchdog_timeout") && Contains("missing"));
    const std::string bad_number = write_temp("badnum.yaml", replaced(yaml, "r_elbow: -1.54", "r_elbow: elbow"));
    CHECK_THAT(error_of(test::domo_urdf(), bad_number), Contains("home.joints.r_elbow") && Contains("not a number"));
    const std::string bad_chain = write_temp("badchain.yaml", replaced(yaml, "hand: hand ", "hand: paw "));
    CHECK_THAT(error_of(test::domo_urdf(), bad_chain), Contains("paw"));
    const std::string bad_k = write_temp("badk.yaml", replaced(yaml, "K: [525, 0, 319.5,  0, 525, 239.5,  0, 0, 1]", "K: [525, 0, 319.5]"));
    CHECK_THAT(error_of(test::domo_urdf(), bad_k), Contains("camera.K") && Contains("9 numbers"));
    const std::string out_of_range = write_temp("range.yaml", replaced(yaml, "r_elbow: -1.54", "r_elbow: 1.0"));
    CHECK_THAT(error_of(test::domo_urdf(), out_of_range), Contains("home.joints.r_elbow") && Contains("limits"));
    const std::string broken_yaml = write_temp("broken.yaml", "chain: [unclosed");
    CHECK_THAT(error_of(test::domo_urdf(), broken_yaml), Contains(broken_yaml) && Contains("invalid YAML"));
}

TEST_CASE("joint vectors of the wrong size or with NaN are refused", "[robot_model]") {
    const RobotModel& m = test::domo();
    CHECK_THROWS_AS(m.T_world_hand(Eigen::VectorXd::Zero(5)), HalError);
    Eigen::VectorXd q = m.home();
    q[2] = std::nan("");
    CHECK_THROWS_AS(m.jacobian_world(q), HalError);
}

TEST_CASE("a copied model is independent and equal", "[robot_model]") {
    RobotModel copy = test::domo();
    const RobotModel moved = std::move(copy);
    CHECK((moved.T_world_hand(moved.home()).matrix() - test::domo().T_world_hand(test::domo().home()).matrix()).norm() ==
          0.0);
}
