#pragma once

// An estimate as the shared format's estimate file (sequence-format.md):
// the one conversion that `tipflow estimate` and the estimator component use.
#include "tipflow/estimator/types.hpp"
#include "tipflow/sequence_io/estimate.hpp"

namespace tipflow::estimator {

// tip_hand, covariance, the detection counts and the rms; every warning as a
// "warning: ..." note, and a note when the optimum lies on the prior's
// boundary that no warning mentions.
sequence_io::EstimateFile to_estimate_file(const Estimate& e);

}  // namespace tipflow::estimator
