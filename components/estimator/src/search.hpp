#pragma once

#include "cost_model.hpp"

#include <vector>

namespace tipflow::estimator::detail {

struct Optimum {
    Eigen::Vector3d x;
    double cost;  // negative log posterior
};

// Nelder-Mead (NLopt LN_NELDERMEAD) on eq 2 from each start; optima that
// coincide (in the images or within merge_radius) are merged, best first.
std::vector<Optimum> optimise_from(const CostModel& model, const Config& config,
                                   const std::vector<Eigen::Vector3d>& starts);

// Numerical Hessian of the negative log posterior (central differences).
Eigen::Matrix3d hessian(const CostModel& model, const Eigen::Vector3d& x, double h);

}  // namespace tipflow::estimator::detail
