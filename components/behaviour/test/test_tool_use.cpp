#include <catch2/catch.hpp>

#include "tipflow/behaviour/tool_use.hpp"

using namespace tipflow::behaviour;

TEST_CASE("the behaviour runs through all its phases") {
  BehaviourParams p;
  p.explore.duration_s = 3;
  p.servo_duration_s = 2;
  ToolUse b(p, Eigen::VectorXd::Zero(6));
  std::vector<Phase> seen{b.phase()};
  bool estimate = false;
  for (double t = 0; t < 20 && b.phase() != Phase::done; t += 0.01) {
    if (t > 4.5) estimate = true;
    const Phase before = b.phase();
    auto s = b.step(t, estimate);
    if (b.phase() != seen.back()) seen.push_back(b.phase());
    if (before == Phase::explore) CHECK(s.command.has_value());
    if (before == Phase::servo) {
      CHECK(s.forward_controller);
      CHECK(s.target.has_value());
    }
  }
  CHECK(seen == std::vector<Phase>{Phase::wait_for_tool, Phase::explore, Phase::estimate, Phase::servo, Phase::done});
  CHECK(b.failure().empty());
}

TEST_CASE("with two sweeps the behaviour explores again after the first estimate and servos after the second") {
  BehaviourParams p;
  p.explore.duration_s = 3;
  p.servo_duration_s = 2;
  p.sweeps = 2;
  ToolUse b(p, Eigen::VectorXd::Zero(6));
  std::vector<std::pair<Phase, int>> seen{{b.phase(), b.sweep()}};
  int estimates = 0;
  for (double t = 0; t < 30 && b.phase() != Phase::done; t += 0.01) {
    // Each estimate arrives a second after its sweep's exploration ended.
    if (b.phase() == Phase::estimate && t - b.phase_start() > 1.0) estimates = b.sweep();
    b.step(t, estimates);
    if (std::make_pair(b.phase(), b.sweep()) != seen.back()) seen.push_back({b.phase(), b.sweep()});
  }
  const std::vector<std::pair<Phase, int>> want{{Phase::wait_for_tool, 1}, {Phase::explore, 1}, {Phase::estimate, 1},
                                                {Phase::explore, 2},       {Phase::estimate, 2}, {Phase::servo, 2},
                                                {Phase::done, 2}};
  CHECK(seen == want);
  CHECK(b.failure().empty());
}

TEST_CASE("an estimate that arrives before its sweep has ended is taken when it ends, and a missing second one fails it") {
  BehaviourParams p;
  p.explore.duration_s = 2;
  p.estimate_timeout_s = 1;
  p.sweeps = 2;
  ToolUse b(p, Eigen::VectorXd::Zero(6));
  // The first estimate is there from the start (the estimator counts frames,
  // and may finish before the motion does); no second one ever comes.
  std::vector<Phase> seen{b.phase()};
  for (double t = 0; t < 20 && b.phase() != Phase::done; t += 0.01) {
    b.step(t, 1);
    if (b.phase() != seen.back()) seen.push_back(b.phase());
  }
  CHECK(seen == std::vector<Phase>{Phase::wait_for_tool, Phase::explore, Phase::estimate, Phase::explore,
                                   Phase::estimate, Phase::done});
  CHECK(b.failure().find("(sweep 2 of 2)") != std::string::npos);
}

TEST_CASE("without an estimate the behaviour gives up with a reason") {
  BehaviourParams p;
  p.explore.duration_s = 1;
  p.estimate_timeout_s = 1;
  ToolUse b(p, Eigen::VectorXd::Zero(6));
  for (double t = 0; t < 10 && b.phase() != Phase::done; t += 0.01) b.step(t, false);
  CHECK(b.phase() == Phase::done);
  CHECK(b.failure().find("no tip estimate") != std::string::npos);
}

TEST_CASE("the target holds, then moves on a circle without jumping") {
  TargetSchedule s;
  s.goal = {300, 200, 0.5};
  s.hold_s = 2;
  s.circle_radius_px = 40;
  s.circle_period_s = 8;
  CHECK(target_at(1.0, s).u == 300);
  CHECK(target_at(2.0, s).u == Approx(300));
  double max_step = 0;
  ImageGoal prev = target_at(2.0, s);
  for (double t = 2.01; t < 20; t += 0.01) {
    ImageGoal g = target_at(t, s);
    max_step = std::max(max_step, std::hypot(g.u - prev.u, g.v - prev.v));
    prev = g;
  }
  CHECK(max_step < 0.5);
  const ImageGoal g = target_at(2 + 8 + 2, s);  // a quarter turn past a full one
  CHECK(std::hypot(g.u - 300, g.v - 200) == Approx(40).epsilon(0.01));
}
