#include "prior.hpp"

#include <algorithm>
#include <cmath>

namespace tipflow::estimator {

BodyVolume BodyVolume::sphere(const Eigen::Vector3d& centre, double radius) {
    BodyVolume v;
    v.shape = Shape::Sphere;
    v.a = centre;
    v.radius = radius;
    return v;
}

BodyVolume BodyVolume::capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
    BodyVolume v;
    v.shape = Shape::Capsule;
    v.a = a;
    v.b = b;
    v.radius = radius;
    return v;
}

BodyVolume BodyVolume::box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extents,
                           const Eigen::Matrix3d& rotation) {
    BodyVolume v;
    v.shape = Shape::Box;
    v.a = centre;
    v.half_extents = half_extents;
    v.rotation = rotation;
    return v;
}

namespace detail {

double signed_distance(const BodyVolume& volume, const Eigen::Vector3d& x) {
    switch (volume.shape) {
    case BodyVolume::Shape::Sphere:
        return (x - volume.a).norm() - volume.radius;
    case BodyVolume::Shape::Capsule: {
        const Eigen::Vector3d ab = volume.b - volume.a;
        const double len2 = ab.squaredNorm();
        const double s = len2 > 0.0 ? std::clamp((x - volume.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        return (x - (volume.a + s * ab)).norm() - volume.radius;
    }
    case BodyVolume::Shape::Box: {
        const Eigen::Vector3d p = volume.rotation.transpose() * (x - volume.a);
        const Eigen::Vector3d q = p.cwiseAbs() - volume.half_extents;
        return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    }
    return 0.0;
}

double PriorRegion::penetration(const Eigen::Vector3d& x) const {
    double depth = std::max(0.0, x.norm() - max_distance);
    if (body != nullptr) {
        for (const BodyVolume& v : *body) depth = std::max(depth, -signed_distance(v, x));
    }
    return depth;
}

double PriorRegion::distance_to_boundary(const Eigen::Vector3d& x) const {
    double d = std::abs(max_distance - x.norm());
    if (body != nullptr) {
        for (const BodyVolume& v : *body) d = std::min(d, std::abs(signed_distance(v, x)));
    }
    return d;
}

}  // namespace detail
}  // namespace tipflow::estimator
