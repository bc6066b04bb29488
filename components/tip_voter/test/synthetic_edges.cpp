#include "synthetic_edges.hpp"

#include <cmath>
#include <numbers>

namespace tipflow::tip_voter::testing {

std::vector<VotingEdge> disc_edges(double cx, double cy, double radius, float weight) {
  std::vector<VotingEdge> edges;
  const int n = static_cast<int>(std::ceil(2.0 * std::numbers::pi * radius));
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / n;
    const double theta = std::remainder(phi + std::numbers::pi / 2, std::numbers::pi);
    edges.push_back(VotingEdge{static_cast<float>(std::round(cx + radius * std::cos(phi))),
                               static_cast<float>(std::round(cy + radius * std::sin(phi))),
                               static_cast<float>(theta), weight});
  }
  return edges;
}

std::vector<VotingEdge> rectangle_edges(int x0, int y0, int x1, int y1, float weight) {
  std::vector<VotingEdge> edges;
  const float horizontal = 0.0f, vertical = static_cast<float>(std::numbers::pi / 2);
  for (int x = x0; x <= x1; ++x) {
    edges.push_back(VotingEdge{static_cast<float>(x), static_cast<float>(y0), horizontal, weight});
    edges.push_back(VotingEdge{static_cast<float>(x), static_cast<float>(y1), horizontal, weight});
  }
  for (int y = y0 + 1; y < y1; ++y) {
    edges.push_back(VotingEdge{static_cast<float>(x0), static_cast<float>(y), vertical, weight});
    edges.push_back(VotingEdge{static_cast<float>(x1), static_cast<float>(y), vertical, weight});
  }
  return edges;
}

std::vector<VotingEdge> random_edges(std::mt19937& rng, int count, int width, int height) {
  std::uniform_real_distribution<float> x(0.0f, static_cast<float>(width - 1));
  std::uniform_real_distribution<float> y(0.0f, static_cast<float>(height - 1));
  std::uniform_real_distribution<float> theta(-static_cast<float>(std::numbers::pi / 2),
                                              static_cast<float>(std::numbers::pi / 2));
  std::uniform_real_distribution<float> w(0.0f, 1.0f);
  std::vector<VotingEdge> edges(count);
  for (VotingEdge& e : edges) e = VotingEdge{std::round(x(rng)), std::round(y(rng)), theta(rng), w(rng)};
  return edges;
}

}  // namespace tipflow::tip_voter::testing
