#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "tipflow/camera/mesh.hpp"

namespace tipflow::camera::detail {

// One cross-section of a surface of revolution about z: an ellipse of
// semi-axes rx, ry at height z (ry < 0 means a circle, ry = rx).
struct Ring {
  double z;
  double rx;
  double ry = -1.0;
};

// Surface of revolution through the rings, u around the axis, v along the
// profile's arc length; `place` moves it from its own frame into the body's.
MeshPart lathe(const std::vector<Ring>& profile, int segments, const Material& material,
               const Eigen::Isometry3d& place = Eigen::Isometry3d::Identity());

enum class Facing { up, down };  // which way (+z or -z) a cap's outer side faces

// Flat elliptic cap at height z closing a lathe.
MeshPart disc(double z, double rx, double ry, Facing facing, int segments, const Material& material,
              const Eigen::Isometry3d& place = Eigen::Isometry3d::Identity());

// Rounded box |x/a|^n + |y/b|^n + |z/c|^n = 1 (n = 2 is an ellipsoid).
MeshPart superellipsoid(const Eigen::Vector3d& semi_axes, double n, int segments, int stacks,
                        const Material& material,
                        const Eigen::Isometry3d& place = Eigen::Isometry3d::Identity());

// Area-weighted vertex normals, welded across vertices at the same position
// so that seams and poles shade smoothly.
void compute_normals(MeshPart& part);

}  // namespace tipflow::camera::detail
