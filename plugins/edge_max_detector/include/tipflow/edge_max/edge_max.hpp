#pragma once

#include <tipflow/tip_voter/types.hpp>

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace tipflow::edge_max {

using tip_voter::Candidate;
using tip_voter::SpatialPrior;
using tip_voter::VotingEdge;

class EdgeMaxError : public std::runtime_error {
 public:
  explicit EdgeMaxError(const std::string& what) : std::runtime_error("edge_max: " + what) {}
};

struct Params {
  int top_k = 1;             // candidates reported, best first
  double nms_radius = 10.0;  // candidates closer than this to a better one are dropped, pixels
  double min_score = 0.0;    // candidates must score strictly above this (and above 0)
};

// Throws EdgeMaxError naming the first invalid field.
void validate(const Params& p);

// Kemp & Edsinger 2005: the tip is the edge pixel with the most significant motion.
// Each edge scores weight x the optional prior's weight at its position; the result
// holds the top_k best edges after non-maximum suppression, best first, with
// scale = -1 and plane = -1 (this detector has no scale). Equal scores keep input order.
class EdgeMaxDetector {
 public:
  explicit EdgeMaxDetector(const Params& params = {});

  // Edges with a non-finite field or negative weight throw EdgeMaxError.
  const std::vector<Candidate>& detect(std::span<const VotingEdge> edges, const SpatialPrior* prior = nullptr);

  const Params& params() const { return params_; }

 private:
  Params params_;
  std::vector<std::pair<double, int>> scored_;  // (score, -index): a max-heap ranks earlier edges first on ties
  std::vector<Candidate> candidates_;
};

}  // namespace tipflow::edge_max
