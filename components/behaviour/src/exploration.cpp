#include "tipflow/behaviour/exploration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tipflow::behaviour {

double exploration_window(double t, const ExplorationParams& p) {
  if (t <= 0 || t >= p.duration_s) return 0.0;
  const double r = std::max(1e-6, std::min(p.ramp_s, p.duration_s / 2));
  const double edge = std::min(t, p.duration_s - t);
  if (edge >= r) return 1.0;
  // Raised cosine: zero value and zero slope at the ends.
  return 0.5 - 0.5 * std::cos(M_PI * edge / r);
}

Eigen::VectorXd exploration_pose(const Eigen::VectorXd& home, double t, const ExplorationParams& p) {
  const auto n = static_cast<std::size_t>(home.size());
  if (p.amplitude.size() < n || p.frequency.size() < n || p.phase.size() < n || p.offset.size() < n)
    throw std::invalid_argument("exploration: offset, amplitude, frequency and phase need one value per joint (" +
                                std::to_string(n) + ")");
  Eigen::VectorXd q = home;
  const double w = exploration_window(t, p);
  for (std::size_t j = 0; j < n; ++j)
    q[j] += w * (p.offset[j] + p.amplitude[j] * std::sin(2 * M_PI * p.frequency[j] * t + p.phase[j]));
  return q;
}

}  // namespace tipflow::behaviour
