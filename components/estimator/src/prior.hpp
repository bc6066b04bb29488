#pragma once

#include "tipflow/estimator/types.hpp"

namespace tipflow::estimator::detail {

// Signed distance [m] from x to the surface of a volume, negative inside.
double signed_distance(const BodyVolume& volume, const Eigen::Vector3d& x);

// The region of {H} where the prior of §3.2 is uniform: outside every body
// volume and within max_distance of the hand origin.
struct PriorRegion {
    const std::vector<BodyVolume>* body = nullptr;
    double max_distance = 1.0;

    // How deep [m] x lies in the ~zero-probability region (0 when allowed).
    double penetration(const Eigen::Vector3d& x) const;
    // Distance [m] from x to the nearest edge of the allowed region.
    double distance_to_boundary(const Eigen::Vector3d& x) const;
};

}  // namespace tipflow::estimator::detail
