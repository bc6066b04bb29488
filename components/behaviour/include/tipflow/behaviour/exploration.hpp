#pragma once

// The exploration motion of paper §6: when a tool is placed in the hand the
// robot turns it through varied orientations, ~200 samples over ~15 s. The
// turns are mostly about axes across the tool (the 2-DOF wrist, and the
// forearm swinging), because a spin about the tool's own axis moves its
// texture but not its tip.
#include <vector>

#include <Eigen/Core>

namespace tipflow::behaviour {

struct ExplorationParams {
  double duration_s = 15.0;
  double ramp_s = 1.5;                 // smooth start and end at the home pose
  // Per joint: amplitude (rad) and frequency (Hz) of a sinusoid about home.
  // Incommensurate frequencies make the wrist visit a spread of orientations.
  // On the Domo model the wrist pitch and the elbow turn the hand about y_H
  // and the shoulder yaw mostly about x_H: across the tool. The wrist yaw
  // spins it about its own axis z_H, so it moves only a little. The wrist
  // pitch of home sits 0.3 rad from its limit: its sweep is centred below
  // home (offset, ramped in with the motion).
  std::vector<double> offset = {0.0, 0.0, 0.0, 0.0, -0.2, 0.0};
  std::vector<double> amplitude = {0.08, 0.04, 0.15, 0.20, 0.40, 0.08};
  std::vector<double> frequency = {0.071, 0.053, 0.113, 0.089, 0.157, 0.211};
  std::vector<double> phase = {0.0, 1.1, 2.3, 0.7, 0.0, 1.9};
};

// Joint angles at time t since the exploration began: home at t = 0 and at
// t >= duration, a smooth sum of sinusoids in between (C1 at both ends).
Eigen::VectorXd exploration_pose(const Eigen::VectorXd& home, double t, const ExplorationParams& p);

// The window that ramps the motion in and out: 0 at the ends, 1 inside.
double exploration_window(double t, const ExplorationParams& p);

}  // namespace tipflow::behaviour
