#include "tipflow/behaviour/tool_use.hpp"

#include <cmath>

namespace tipflow::behaviour {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::wait_for_tool: return "wait_for_tool";
    case Phase::explore: return "explore";
    case Phase::estimate: return "estimate";
    case Phase::servo: return "servo";
    case Phase::done: return "done";
  }
  return "?";
}

ImageGoal target_at(double t, const TargetSchedule& s) {
  ImageGoal g = s.goal;
  if (s.circle_radius_px <= 0 || t <= s.hold_s) return g;
  const double a = 2 * M_PI * (t - s.hold_s) / s.circle_period_s;
  // Start on the circle's rightmost point, eased in so the target does not jump.
  const double ease = std::min(1.0, (t - s.hold_s) / (0.25 * s.circle_period_s));
  g.u += ease * s.circle_radius_px * std::cos(a);
  g.v += ease * s.circle_radius_px * std::sin(a);
  return g;
}

ToolUse::Step ToolUse::step(double now, int estimates) {
  Step out;
  switch (phase_) {
    case Phase::wait_for_tool:
      out.command = home_;
      if (now >= p_.tool_placed_at_s) enter(Phase::explore, now);
      break;
    case Phase::explore: {
      const double t = now - phase_start_;
      out.command = exploration_pose(home_, t, p_.explore);
      if (t >= p_.explore.duration_s) enter(Phase::estimate, now);
      break;
    }
    case Phase::estimate:
      out.command = home_;
      // The estimate of this sweep (it may arrive before the sweep ends: the
      // estimator counts frames, not the motion).
      if (estimates >= sweep_) {
        if (sweep_ < p_.sweeps) {
          ++sweep_;
          enter(Phase::explore, now);
        } else {
          enter(Phase::servo, now);
        }
      } else if (now - phase_start_ > p_.estimate_timeout_s) {
        failure_ = "no tip estimate arrived within " + std::to_string(p_.estimate_timeout_s) + " s of exploring" +
                   (p_.sweeps > 1 ? " (sweep " + std::to_string(sweep_) + " of " + std::to_string(p_.sweeps) + ")" : "");
        enter(Phase::done, now);
      }
      break;
    case Phase::servo:
      out.target = target_at(now - phase_start_, p_.target);
      out.forward_controller = true;
      if (now - phase_start_ >= p_.servo_duration_s) enter(Phase::done, now);
      break;
    case Phase::done:
      break;
  }
  return out;
}

}  // namespace tipflow::behaviour
