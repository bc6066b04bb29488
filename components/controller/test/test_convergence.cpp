#include "arm_model.hpp"
#include "tipflow/controller/controller.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <numbers>

using namespace tipflow::controller;
using namespace tipflow::controller::testing;

TEST_CASE("from starts near the goal the tool reaches 1 px and 1 degree", "[controller][convergence]") {
    const ArmModel arm;
    std::mt19937 rng(2006);
    std::normal_distribution<double> noise(0.0, 3.0 * std::numbers::pi / 180.0);
    constexpr int kTrials = 200, kSteps = 600;
    int reached = 0, fell = 0;
    std::vector<double> at_start, at_20, at_end;
    for (int trial = 0; trial < kTrials; ++trial) {
        const Scenario s = make_scenario(arm, rng);
        Config cfg;
        cfg.q_min = s.q_goal.array() - 0.15;  // tight limits, so the transient may hit them
        cfg.q_max = s.q_goal.array() + 0.15;
        const ToolController ctl(cfg);
        Eigen::VectorXd q = s.q_goal;
        for (int j = 0; j < 6; ++j) q[j] = std::clamp(q[j] + noise(rng), cfg.q_min[j], cfg.q_max[j]);
        std::vector<double> err;
        ImageErrors e;
        for (int k = 0; k <= kSteps; ++k) {
            const StepInput in = input_at(arm, s, q);
            e = ctl.errors(in);
            err.push_back(e.position_px + e.orientation_deg);
            if (k == kSteps) break;
            q = ctl.step(in).q_command;
            REQUIRE((q.array() >= cfg.q_min.array()).all());
            REQUIRE((q.array() <= cfg.q_max.array()).all());
        }
        if (e.position_px < 1.0 && e.orientation_deg < 1.0) ++reached;
        // After the transient the error stays below where it was at step 20.
        const double late_max = *std::max_element(err.begin() + 40, err.end());
        if (late_max <= err[20] + 1e-9 && err.back() < err.front()) ++fell;
        at_start.push_back(err.front());
        at_20.push_back(err[20]);
        at_end.push_back(err.back());
    }
    const auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };
    INFO("median error (px + deg) at start " << median(at_start) << ", step 20 " << median(at_20)
                                             << ", end " << median(at_end));
    INFO("reached " << reached << ", error fell in " << fell);
    CHECK(reached >= 190);
    CHECK(fell >= 190);
    CHECK(median(at_end) < 0.1 * median(at_start));
}
