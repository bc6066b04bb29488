// Speed of the simulated SEA arm at 1 kHz control (10 kHz mechanics), and of the
// model queries the controller makes. Prints figures; asserts nothing.
#include "tipflow/hal/sim_sea_arm.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

using namespace tipflow::hal;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double run_arm(const RobotModel& model, double sim_seconds) {
    SimSeaArm arm(model);
    const double dt = 0.001;
    const long ticks = std::lround(sim_seconds / dt);
    Eigen::VectorXd target = model.home();
    const auto t0 = Clock::now();
    for (long t = 0; t < ticks; ++t) {
        // A slow sweep of every joint, commanded each tick as a controller would.
        const double s = std::sin(2.0 * M_PI * 0.5 * t * dt);
        for (int i = 0; i < model.dof(); ++i) target[i] = model.home()[i] + 0.2 * s;
        arm.command({target, Eigen::VectorXd()});
        arm.step(dt);
    }
    const double wall = seconds_since(t0);
    std::printf("sim arm: %ld control steps (%.1f s simulated) in %.3f s wall: %.0f steps/s, %.1fx real time\n", ticks,
                sim_seconds, wall, ticks / wall, sim_seconds / wall);
    return wall;
}

template <class F>
void time_query(const char* name, int n, F&& f) {
    const auto t0 = Clock::now();
    double sink = 0.0;
    for (int i = 0; i < n; ++i) sink += f(i);
    std::printf("%-22s %.2f us/call (checksum %.3g)\n", name, 1e6 * seconds_since(t0) / n, sink);
}

}  // namespace

int main(int argc, char** argv) {
    const std::string dir = TIPFLOW_HAL_ROBOTS_DIR;
    const RobotModel model = RobotModel::load(dir + "/domo.urdf", dir + "/domo.yaml");
    const double sim_seconds = argc > 1 ? std::stod(argv[1]) : 20.0;
    run_arm(model, sim_seconds);
    Eigen::VectorXd q = model.home();
    const int n = 20000;
    time_query("T_cam_hand", n, [&](int i) { q[0] = 0.1 * std::sin(i); return model.T_cam_hand(q).translation().x(); });
    time_query("jacobian_world", n, [&](int i) { q[1] = 0.1 * std::sin(i); return model.jacobian_world(q)(0, 0); });
    time_query("gravity_torques", n, [&](int i) { q[2] = 0.1 * std::sin(i); return model.gravity_torques(q)[0]; });
    time_query("mass_matrix", n, [&](int i) { q[3] = -1.5 + 0.1 * std::sin(i); return model.mass_matrix(q)(0, 0); });
    return 0;
}
