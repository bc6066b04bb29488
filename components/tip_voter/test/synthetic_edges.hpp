#pragma once

#include <tipflow/tip_voter/types.hpp>

#include <random>
#include <vector>

namespace tipflow::tip_voter::testing {

// Unit-weight edges tangent to a circle, one per pixel of circumference, at integer pixels.
std::vector<VotingEdge> disc_edges(double cx, double cy, double radius, float weight = 1.0f);

// Unit-weight edges of an axis-aligned rectangle's outline, one per boundary pixel.
std::vector<VotingEdge> rectangle_edges(int x0, int y0, int x1, int y1, float weight = 1.0f);

// Uniformly scattered edges with random directions and weights in [0, 1].
std::vector<VotingEdge> random_edges(std::mt19937& rng, int count, int width, int height);

}  // namespace tipflow::tip_voter::testing
