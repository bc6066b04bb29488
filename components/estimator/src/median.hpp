#pragma once
// The estimator's one median: robust summaries of per-frame measurements
// (radii, widths, moves, ratios), where the upper of the two middle values
// of an even count is as good as their mean and costs no second selection.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace tipflow::estimator::detail {

// The element at index size/2 of `v` sorted (the upper median); `v` is
// reordered. `v` must not be empty.
inline double upper_median(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace tipflow::estimator::detail
