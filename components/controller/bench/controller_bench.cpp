// Median wall time of one controller step (6 joints), input prepared beforehand.
#include "arm_model.hpp"
#include "tipflow/controller/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using namespace tipflow::controller;
using namespace tipflow::controller::testing;

int main() {
    const ArmModel arm;
    std::mt19937 rng(1);
    const Scenario s = make_scenario(arm, rng);
    Config cfg;
    cfg.q_min = s.q_goal.array() - 1.0;
    cfg.q_max = s.q_goal.array() + 1.0;
    const ToolController ctl(cfg);
    const StepInput in = input_at(arm, s, s.q_goal.array() + 0.05);
    constexpr int kBatch = 1000;
    std::vector<double> us;
    double sink = 0.0;
    for (int r = 0; r < 201; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < kBatch; ++i) sink += ctl.step(in).delta[0];
        const auto t1 = std::chrono::steady_clock::now();
        us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / kBatch);
    }
    std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
    std::printf("controller step (6 joints): median %.3f us (checksum %.3g)\n", us[us.size() / 2], sink);
    return 0;
}
