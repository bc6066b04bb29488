#pragma once

#include "tipflow/estimator/types.hpp"

#include <vector>

namespace tipflow::estimator {

// Throws EstimatorError naming the first observation with a non-rigid pose or
// a non-finite candidate.
void validate_observations(const std::vector<Observation>& observations);

}  // namespace tipflow::estimator
