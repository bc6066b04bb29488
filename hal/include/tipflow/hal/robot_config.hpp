#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace tipflow::hal {

// Limits of one actuated joint, read from the URDF <limit> tag.
struct JointLimits {
    double lower = 0.0;     // rad
    double upper = 0.0;     // rad
    double velocity = 0.0;  // rad/s
    double effort = 0.0;    // N m
};

// A PID gain set; units depend on the loop (see SeaJointParams).
struct PidGains {
    double kp = 0.0;
    double ki = 0.0;
    double kd = 0.0;
};

// The Series Elastic Actuator of one joint: motor -> gearbox -> spring -> link.
struct SeaJointParams {
    double gear_ratio = 120.0;        // motor turns per joint turn
    double rotor_inertia = 2.0e-5;    // kg m^2 at the motor shaft
    double stiffness = 300.0;         // series spring, N m/rad (joint side)
    double motor_damping = 0.5;       // viscous friction of motor+gearbox, N m s/rad (joint side)
    double link_damping = 0.05;       // viscous friction of the joint bearing, N m s/rad
    double motor_torque_limit = 0.0;  // peak motor torque referred to the joint, N m
    PidGains force;     // inner loop: motor torque (N m, joint side) per N m of torque error
    PidGains position;  // outer loop: torque setpoint (N m) per rad of angle error
    // Motor inertia seen at the joint: rotor inertia reflected through the gearbox (N^2 J).
    double reflected_inertia() const { return gear_ratio * gear_ratio * rotor_inertia; }
};

struct CameraIntrinsics {
    int width = 640;
    int height = 480;
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
};

// A simple volume of the robot's body, for the estimator's prior.
struct BodyVolume {
    enum class Shape { sphere, capsule, box };
    enum class Frame { hand, world };
    std::string name;
    Shape shape = Shape::sphere;
    Frame frame = Frame::hand;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();        // sphere, box
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // box, axis-aligned in its frame
    Eigen::Vector3d a = Eigen::Vector3d::Zero();             // capsule segment end
    Eigen::Vector3d b = Eigen::Vector3d::Zero();             // capsule segment end
    double radius = 0.0;                                     // sphere, capsule
};

}  // namespace tipflow::hal
