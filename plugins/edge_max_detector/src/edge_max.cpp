#include <tipflow/edge_max/edge_max.hpp>

#include <algorithm>
#include <cmath>

namespace tipflow::edge_max {

void validate(const Params& p) {
  if (p.top_k < 1) throw EdgeMaxError("invalid Params: top_k must be at least 1");
  if (!std::isfinite(p.nms_radius) || p.nms_radius < 0.0)
    throw EdgeMaxError("invalid Params: nms_radius must be >= 0 pixels");
  if (!std::isfinite(p.min_score)) throw EdgeMaxError("invalid Params: min_score must be finite");
}

EdgeMaxDetector::EdgeMaxDetector(const Params& params) : params_(params) {
  validate(params_);
  candidates_.reserve(params_.top_k);
}

const std::vector<Candidate>& EdgeMaxDetector::detect(std::span<const VotingEdge> edges,
                                                      const SpatialPrior* prior) {
  if (prior) {
    try {
      tip_voter::validate(*prior, prior->weight.empty() ? cv::Size() : prior->weight.size());
    } catch (const tip_voter::TipVoterError& e) {
      throw EdgeMaxError(e.what());
    }
  }
  const double floor_score = std::max(0.0, params_.min_score);
  scored_.clear();
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const VotingEdge& e = edges[i];
    if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.theta) || !std::isfinite(e.weight))
      throw EdgeMaxError("edge " + std::to_string(i) + " has a non-finite x, y, theta or weight");
    if (e.weight < 0.0f) throw EdgeMaxError("edge " + std::to_string(i) + " has a negative weight");
    const double score = prior ? e.weight * tip_voter::prior_weight(*prior, e.x, e.y) : e.weight;
    if (score > floor_score) scored_.emplace_back(score, -static_cast<int>(i));
  }
  candidates_.clear();
  // A heap yields the best edges first without sorting all of them.
  std::make_heap(scored_.begin(), scored_.end());
  const double r2 = params_.nms_radius * params_.nms_radius;
  for (auto end = scored_.end(); end != scored_.begin() && static_cast<int>(candidates_.size()) < params_.top_k;) {
    std::pop_heap(scored_.begin(), end);
    --end;
    const VotingEdge& e = edges[-end->second];
    const bool near = std::any_of(candidates_.begin(), candidates_.end(), [&](const Candidate& c) {
      return (c.u - e.x) * (c.u - e.x) + (c.v - e.y) * (c.v - e.y) < r2;
    });
    if (!near) candidates_.push_back(Candidate{e.x, e.y, -1.0, end->first, -1});
  }
  return candidates_;
}

}  // namespace tipflow::edge_max
