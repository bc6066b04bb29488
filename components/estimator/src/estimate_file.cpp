#include "tipflow/estimator/estimate_file.hpp"

#include <algorithm>

namespace tipflow::estimator {

sequence_io::EstimateFile to_estimate_file(const Estimate& e) {
  sequence_io::EstimateFile f;
  f.tip_hand = e.tip_hand;
  f.covariance = e.covariance;
  f.detections_used = e.detections_used;
  f.detections_total = e.detections_total;
  f.reprojection_rms_px = e.reprojection_rms_px;
  const bool said = std::any_of(e.warnings.begin(), e.warnings.end(),
                                [](const std::string& w) { return w.find("boundary") != std::string::npos; });
  if (e.on_prior_boundary && !said)
    f.notes.push_back("warning: the optimum lies on the prior's boundary (a body volume or max distance); "
                      "the tip may be outside the prior's support");
  for (const auto& w : e.warnings) f.notes.push_back("warning: " + w);
  return f;
}

}  // namespace tipflow::estimator
