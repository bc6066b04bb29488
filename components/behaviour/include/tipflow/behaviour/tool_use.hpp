#pragma once

// The tool-use experiment of paper §6 as a state machine, free of the
// framework: wait for the tool, explore (~200 samples over ~15 s), wait for
// the batch estimate, servo the tip to a (possibly moving) image target.
// With `sweeps` > 1 (tipflow, beyond the paper) the exploration is repeated
// once each estimate has arrived, so that the detectors, given that
// estimate, look again near the tip it predicts (estimate-guided
// re-detection, as `tipflow detect`'s later passes do on a recording); it
// servos after the last sweep's estimate.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "tipflow/behaviour/exploration.hpp"

namespace tipflow::behaviour {

enum class Phase { wait_for_tool, explore, estimate, servo, done };
const char* to_string(Phase p);

struct ImageGoal {
  double u = 320, v = 240;  // pixels
  double theta = 0;         // radians, image direction of the tool (palm -> tip)
};

// The servo target: held at `goal` for hold_s, then (if circle_radius_px > 0)
// moving around a circle centred on it, one turn per circle_period_s.
struct TargetSchedule {
  ImageGoal goal;
  double hold_s = 4.0;
  double circle_radius_px = 0.0;
  double circle_period_s = 8.0;
};
ImageGoal target_at(double t_since_servo, const TargetSchedule& s);

struct BehaviourParams {
  double tool_placed_at_s = 0.5;     // the sim's "a tool is placed in the hand"
  ExplorationParams explore;
  double estimate_timeout_s = 20.0;  // after exploration, waiting for the estimate
  int sweeps = 1;                    // explorations, each followed by an estimate (the paper: 1)
  double servo_duration_s = 10.0;
  TargetSchedule target;
};

class ToolUse {
 public:
  ToolUse(BehaviourParams p, Eigen::VectorXd home) : p_(std::move(p)), home_(std::move(home)) {}

  struct Step {
    std::optional<Eigen::VectorXd> command;  // joint angles to command (explore, hold)
    std::optional<ImageGoal> target;         // servo target for the controller
    bool forward_controller = false;         // servo: the controller commands the arm
  };
  // `estimates`: how many distinct valid estimates have arrived so far.
  Step step(double now, int estimates);

  Phase phase() const { return phase_; }
  int sweep() const { return sweep_; }  // the exploration under way or last done, from 1
  double phase_start() const { return phase_start_; }
  // Why the experiment ended early, or "" when it completed.
  const std::string& failure() const { return failure_; }

 private:
  void enter(Phase p, double now) {
    phase_ = p;
    phase_start_ = now;
  }

  BehaviourParams p_;
  Eigen::VectorXd home_;
  Phase phase_ = Phase::wait_for_tool;
  int sweep_ = 1;
  double phase_start_ = 0;
  std::string failure_;
};

}  // namespace tipflow::behaviour
